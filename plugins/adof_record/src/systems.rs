//! The recorder's systems: sessions, a row and a log line per step, events.
//!
//! The recorder's systems: requests start and stop sessions, each physics step gives a CSV
//! row and a log line, the task's messages give event lines, failed writes are retried.

use adof_data::reference_data::csv_line;
use adof_gripper::{ControlSettings, Controller, DeviceInput, DofControl};
use adof_sim::frames::Pose2;
use adof_sim::{
    BoxDelivered, BoxGrasped, BoxReleased, EpisodeComplete, GripperCommand, GripperState, InScene,
    SceneClock, SceneEntities, SimScene, Spikes, StepRate, respawn_scene,
};
use bevy::prelude::*;

use crate::log::{
    EventKind, EventLine, InputRecord, LayoutRecord, LogLine, RunLine, StepLine, WorldPose,
};
use crate::recorder::{HostSettings, Recorder, RecordingRequest};

fn world_pose(pose: Pose2) -> WorldPose {
    [pose.position.x, pose.position.y, pose.angle]
}

/// `PreUpdate`: starts and stops sessions; a new session starts a new run in a fresh
/// scene (when so set), keeping the control option in use.
pub(crate) fn handle_requests(
    mut requests: MessageReader<RecordingRequest>,
    mut recorder: ResMut<Recorder>,
    (mut settings, host): (ResMut<ControlSettings>, Res<HostSettings>),
    step_rate: Res<StepRate>,
    scenes: Query<(Entity, &SimScene, &Spikes)>,
    controllers: Query<&Controller>,
    mut commands: Commands,
) {
    for request in requests.read() {
        let start = match request {
            RecordingRequest::Start { name } => Some(name.clone()),
            RecordingRequest::Stop => None,
            RecordingRequest::Toggle if recorder.is_recording() => None,
            RecordingRequest::Toggle => Some(None),
        };
        match start {
            Some(name) if !recorder.is_recording() => {
                if recorder.restart_on_start
                    && let Ok((scene, sim_scene, spikes)) = scenes.single()
                {
                    if let Some(controller) = controllers.iter().next() {
                        settings.option = controller.option();
                    }
                    respawn_scene(
                        &mut commands,
                        scene,
                        sim_scene.seed.wrapping_add(1),
                        spikes.0,
                    );
                }
                recorder.start(name, &settings, &host, step_rate.0);
            }
            Some(_) => {}
            None => recorder.stop(),
        }
    }
}

/// The scene of the recorded gripper.
type SceneView<'a> = (&'a SimScene, &'a SceneEntities, &'a SceneClock, &'a Spikes);

/// `FixedUpdate`, after the command is decided: a CSV row (the state before the step and
/// the command applied during it) and a step line; a run line when the scene was reset.
pub(crate) fn record_step(
    mut recorder: ResMut<Recorder>,
    fixed: Res<Time<Fixed>>,
    gripper: Single<(
        &GripperCommand,
        &Controller,
        &DofControl,
        &DeviceInput,
        &InScene,
    )>,
    scenes: Query<SceneView>,
    transforms: Query<&Transform>,
) -> Result {
    let Some(session) = recorder.session.as_mut() else {
        return Ok(());
    };
    let (command, controller, control, input, in_scene) = *gripper;
    let (scene, parts, clock, spikes) = scenes.get(in_scene.0)?;
    let pose = |entity: Entity| transforms.get(entity).map(Pose2::from_transform);
    let poses = [
        pose(parts.gripper)?,
        pose(parts.fingers[0])?,
        pose(parts.fingers[1])?,
        pose(parts.boxes[0])?,
        pose(parts.boxes[1])?,
    ];
    let goal = pose(parts.goal)?.position;
    let option = controller.option().number();
    if clock.steps == 0 {
        if session.run > 0 {
            session.csv.push(&["0"; 12].join(","));
        }
        session.run += 1;
        session.in_run = true;
        session.switches = control.mode_switches();
        session.option = option;
        let line = LogLine::Run(RunLine {
            run: session.run,
            seed: scene.seed,
            spikes: spikes.0,
            option,
            layout: LayoutRecord {
                gripper: world_pose(poses[0]),
                boxes: [world_pose(poses[3]), world_pose(poses[4])],
                goal: [goal.x, goal.y],
            },
        });
        session.write(&line);
    }
    if !session.in_run {
        // Recording started mid-run: wait for the reset.
        return Ok(());
    }
    let state = GripperState::from_world(command.0, poses[0], goal, [poses[3], poses[4]]);
    session.csv.push(&csv_line(&state.to_row()));
    let step_s = fixed.timestep().as_secs_f64();
    let offered = control.offered();
    let dofs = (0..offered.input_dofs())
        .filter_map(|i| offered.column(i))
        .map(|c| c.iter().copied().collect())
        .collect();
    let line = LogLine::Step(StepLine {
        run: session.run,
        step: clock.steps,
        t: clock.steps as f64 * step_s,
        wall_s: session.started.elapsed().as_secs_f64(),
        option,
        spikes: spikes.0,
        input: InputRecord {
            cardinal_buttons: input.cardinal_buttons,
            dof_buttons: input.dof_buttons,
            axes: input.axes,
        },
        command: command.0,
        poses: poses.map(world_pose),
        dofs,
        eigenvalues: controller
            .adaptive_set()
            .weights()
            .iter()
            .copied()
            .collect(),
    });
    session.write(&line);
    session.steps += 1;
    Ok(())
}

/// The task's messages read by [`record_events`].
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct TaskEvents<'w, 's> {
    grasped: MessageReader<'w, 's, BoxGrasped>,
    released: MessageReader<'w, 's, BoxReleased>,
    delivered: MessageReader<'w, 's, BoxDelivered>,
    complete: MessageReader<'w, 's, EpisodeComplete>,
}

/// `FixedUpdate`, after the scene is observed: grasp, release, delivery, completion, mode
/// switches and option changes as event lines.
pub(crate) fn record_events(
    mut recorder: ResMut<Recorder>,
    fixed: Res<Time<Fixed>>,
    mut task: TaskEvents,
    gripper: Single<(&Controller, &DofControl, &InScene)>,
    clocks: Query<&SceneClock>,
) -> Result {
    let mut events: Vec<(EventKind, Option<usize>)> = Vec::new();
    events.extend(
        task.grasped
            .read()
            .map(|m| (EventKind::Grasp, Some(m.box_index))),
    );
    events.extend(
        task.released
            .read()
            .map(|m| (EventKind::Release, Some(m.box_index))),
    );
    events.extend(
        task.delivered
            .read()
            .map(|m| (EventKind::Delivered, Some(m.box_index))),
    );
    events.extend(task.complete.read().map(|_| (EventKind::Complete, None)));
    let Some(session) = recorder.session.as_mut().filter(|s| s.in_run) else {
        return Ok(());
    };
    let (controller, control, in_scene) = *gripper;
    let clock = clocks.get(in_scene.0)?;
    let switches = control.mode_switches();
    for _ in session.switches..switches {
        events.push((EventKind::ModeSwitch, None));
    }
    session.switches = switches;
    let option = controller.option().number();
    let changed = option != session.option;
    session.option = option;
    let step = clock.steps.saturating_sub(1);
    let t = clock.steps as f64 * fixed.timestep().as_secs_f64();
    for (event, box_index) in events {
        session.write(&LogLine::Event(EventLine {
            run: session.run,
            step,
            t,
            event,
            box_index,
            option: None,
        }));
    }
    if changed {
        session.write(&LogLine::Event(EventLine {
            run: session.run,
            step,
            t,
            event: EventKind::Option,
            box_index: None,
            option: Some(option),
        }));
    }
    Ok(())
}

/// `Update`: retries what could not be written.
pub(crate) fn retry_writes(mut recorder: ResMut<Recorder>) {
    recorder.retry();
}

/// `Last`: an app that exits finishes its session, so its files move into place.
pub(crate) fn finish_on_exit(mut exits: MessageReader<AppExit>, mut recorder: ResMut<Recorder>) {
    if exits.read().next().is_some() {
        recorder.stop();
    }
}
