//! The study plugin: runs the protocol's runs, screens and results in the app.
//!
//! [`StudyPlugin`]: runs the study protocol in the app. Before each run a screen (or the
//! simulated participant) confirms; a run ends on completion or at the time limit and its
//! row is written at once; the questionnaire follows the last run.

use std::path::PathBuf;

use adof_gripper::{ControlOption, ControlSettings, ControlSystems, DeviceInput, DofControl};
use adof_record::sink::LineFile;
use adof_record::{HostSettings, RecordSystems, Recorder};
use adof_sim::{Gripper, InScene, SceneClock, SimSystems, StepRate, TaskProgress, respawn_scene};
use adof_users::{SimulatedUser, SimulatedUserSystems, UserProfile};
use bevy::prelude::*;

use crate::protocol::{PlannedRun, StudyProtocol};
use crate::results::{
    ParticipantRecord, RUN_COLUMNS, RUNS_FILE, Rating, RunResult, write_participant,
};

/// Where the study stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyStage {
    /// Before run `index` (0-based): its block's instructions or a pause; waits for a
    /// [`StudyConfirm`].
    Before {
        /// The run next.
        index: usize,
    },
    /// Run `index` is going.
    Running {
        /// The run.
        index: usize,
    },
    /// Question `item`: speed, then ease, of each method in turn; waits for a
    /// [`StudyAnswer`].
    Questionnaire {
        /// The question.
        item: usize,
    },
    /// Everything is written.
    Done,
}

/// The questionnaire's two questions per method (the paper's 5-point ratings).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Question {
    /// "How fast could you solve the task?"
    Speed,
    /// "How easy was it to control?"
    Ease,
}

impl Question {
    /// `rating`'s answer to this question.
    pub fn answer(self, rating: &Rating) -> u8 {
        match self {
            Self::Speed => rating.speed,
            Self::Ease => rating.ease,
        }
    }
}

/// The participant is ready for what the screen says.
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct StudyConfirm;

/// An answer of 1 to 5 to the current question.
#[derive(Message, Debug, Clone, Copy, PartialEq, Eq)]
pub struct StudyAnswer(pub u8);

/// The study of one participant.
#[derive(Resource, Debug, Reflect)]
#[reflect(Debug, from_reflect = false)]
pub struct Study {
    /// What is written to `participant.json`.
    #[reflect(ignore)]
    pub record: ParticipantRecord,
    /// The runs, in order.
    #[reflect(ignore)]
    pub plan: Vec<PlannedRun>,
    /// The runs done.
    #[reflect(ignore)]
    pub results: Vec<RunResult>,
    /// Where the study stands.
    #[reflect(ignore)]
    pub stage: StudyStage,
    /// The simulated participant, if not a person.
    #[reflect(ignore)]
    pub simulated: Option<UserProfile>,
    /// The participant's folder.
    pub folder: PathBuf,
    /// The last error writing results (shown on screen; the study goes on).
    pub error: Option<String>,
    #[reflect(ignore)]
    runs_file: LineFile,
}

impl Study {
    /// A study of `record.participant` following `plan`, writing into `folder`.
    pub fn new(
        record: ParticipantRecord,
        plan: Vec<PlannedRun>,
        simulated: Option<UserProfile>,
        folder: PathBuf,
    ) -> Self {
        let mut runs_file =
            LineFile::new(folder.join(RUNS_FILE), std::time::Duration::from_secs(1));
        runs_file.push(&RUN_COLUMNS.join(","));
        let mut study = Self {
            record,
            plan,
            results: Vec::new(),
            stage: StudyStage::Before { index: 0 },
            simulated,
            folder,
            error: None,
            runs_file,
        };
        study.save_record();
        study
    }

    /// The protocol.
    pub fn protocol(&self) -> &StudyProtocol {
        &self.record.protocol
    }

    /// The question `item` asks: which method (a control option), and what about it.
    pub fn question(&self, item: usize) -> (u8, Question) {
        let option = self.protocol().methods[item / 2];
        let question = if item.is_multiple_of(2) {
            Question::Speed
        } else {
            Question::Ease
        };
        (option, question)
    }

    fn save_record(&mut self) {
        if let Err(error) = write_participant(&self.folder, &self.record) {
            warn!("study: {error}");
            self.error = Some(error.to_string());
        }
    }

    /// Closes the runs file (moved into place) when the app quits before the end; the
    /// record stays `finished: false`.
    fn close_early(&mut self) {
        if self.stage != StudyStage::Done {
            self.save_record();
            if let Err(error) = self.runs_file.finish() {
                warn!("study: {error}");
            }
        }
    }

    fn finish(&mut self) {
        self.record.finished = true;
        self.save_record();
        if let Err(error) = self.runs_file.finish() {
            warn!("study: {error}");
            self.error = Some(error.to_string());
        }
        self.stage = StudyStage::Done;
        info!(
            "study of {} done: {}",
            self.record.participant,
            self.folder.display()
        );
    }
}

/// The study protocol in the app: needs the scene and control plugins (and a
/// [`Recorder`] when the protocol records); insert a [`Study`] resource to start.
#[derive(Debug, Clone, Default)]
pub struct StudyPlugin;

/// Ordering of the study's systems.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StudySystems {
    /// `PreUpdate`: a simulated participant confirms and answers.
    Answer,
    /// `PreUpdate`: confirmations and answers move the study on.
    Advance,
    /// `FixedUpdate`, inside `ControlSystems::DeviceInput` after the simulated users:
    /// what the participant asks of the app (another option, a new run) is held while the
    /// study runs. An app with requests of its own clears them here too.
    HoldRequests,
    /// `FixedUpdate`, after the scene is observed: the run's end.
    Watch,
}

impl Plugin for StudyPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<Study>()
            .add_message::<StudyConfirm>()
            .add_message::<StudyAnswer>()
            // In `PreUpdate`, as the recorder's: a scene spawned there is stepped in the
            // same frame, as in a fresh app (a replay), before the frame's transform
            // propagation marks its bodies changed.
            .configure_sets(
                PreUpdate,
                (StudySystems::Answer, StudySystems::Advance)
                    .chain()
                    .before(RecordSystems::Requests),
            )
            .add_systems(PreUpdate, advance.in_set(StudySystems::Advance))
            .configure_sets(
                FixedUpdate,
                StudySystems::HoldRequests
                    .in_set(ControlSystems::DeviceInput)
                    .after(SimulatedUserSystems),
            )
            // What the participant asks is held after the (simulated) participant pressed;
            // the run's last events are logged before its end finishes the recording.
            .add_systems(
                FixedUpdate,
                (
                    hold_option_requests.in_set(StudySystems::HoldRequests),
                    watch_run
                        .in_set(StudySystems::Watch)
                        .after(SimSystems::Observe)
                        .after(RecordSystems::Events),
                ),
            )
            .add_systems(Startup, |mut time: ResMut<Time<Virtual>>| time.pause())
            .add_systems(Last, keep_results_on_exit);
    }
}

/// The app's state a run's start and end touch.
#[derive(bevy::ecs::system::SystemParam)]
struct RunWorld<'w, 's> {
    settings: ResMut<'w, ControlSettings>,
    host: Res<'w, HostSettings>,
    fixed: Res<'w, Time<Fixed>>,
    step_rate: Res<'w, StepRate>,
    time: ResMut<'w, Time<Virtual>>,
    recorder: Option<ResMut<'w, Recorder>>,
    grippers: Query<
        'w,
        's,
        (
            Entity,
            &'static DofControl,
            &'static mut DeviceInput,
            &'static InScene,
        ),
        With<Gripper>,
    >,
    commands: Commands<'w, 's>,
}

/// Confirmations start runs; answers fill the questionnaire.
fn advance(
    mut study: ResMut<Study>,
    mut confirms: MessageReader<StudyConfirm>,
    mut answers: MessageReader<StudyAnswer>,
    mut world: RunWorld,
) -> Result {
    let confirmed = confirms.read().count() > 0;
    let answer = answers.read().last().copied();
    match study.stage {
        StudyStage::Before { index } if confirmed => {
            let planned = study.plan[index];
            let (_, _, _, in_scene) = world.grippers.single()?;
            let scene = in_scene.0;
            // A fresh scene (and physics world) per run: the run's recording replays
            // exactly. The new gripper's controller starts on the run's option.
            world.settings.option = ControlOption::from_number(planned.option).unwrap_or_default();
            respawn_scene(&mut world.commands, scene, planned.seed, planned.spikes);
            if study.protocol().record
                && let Some(recorder) = world.recorder.as_mut()
            {
                let scene_name = if planned.spikes { "spikes" } else { "square" };
                let name = format!(
                    "run{:02}-option{}-{scene_name}",
                    planned.run, planned.option
                );
                recorder.start(Some(name), &world.settings, &world.host, world.step_rate.0);
            }
            world.time.unpause();
            study.stage = StudyStage::Running { index };
        }
        StudyStage::Questionnaire { item } => {
            if let Some(StudyAnswer(value @ 1..=5)) = answer {
                let (option, question) = study.question(item);
                let ratings = &mut study.record.ratings;
                let at = match ratings.iter().position(|r| r.option == option) {
                    Some(at) => at,
                    None => {
                        ratings.push(Rating {
                            option,
                            speed: 0,
                            ease: 0,
                        });
                        ratings.len() - 1
                    }
                };
                match question {
                    Question::Speed => ratings[at].speed = value,
                    Question::Ease => ratings[at].ease = value,
                }
                if item + 1 == 4 {
                    study.finish();
                } else {
                    study.stage = StudyStage::Questionnaire { item: item + 1 };
                }
            }
        }
        _ => {}
    }
    Ok(())
}

/// While the study runs, the participant cannot change the option.
fn hold_option_requests(mut inputs: Query<&mut DeviceInput>) {
    for mut input in &mut inputs {
        if input.select_option.is_some() {
            input.select_option = None;
        }
    }
}

/// The run ends on completion or at the time limit: its row is written at once, the
/// recording finished, the scene paused until the next confirmation.
fn watch_run(
    mut study: ResMut<Study>,
    mut world: RunWorld,
    progress: Query<(&SceneClock, &TaskProgress)>,
) -> Result {
    let StudyStage::Running { index } = study.stage else {
        return Ok(());
    };
    let (gripper, control, mut input, in_scene) = world.grippers.single_mut()?;
    let (clock, task) = progress.get(in_scene.0)?;
    let step_s = world.fixed.timestep().as_secs_f64();
    let limit_steps = (study.protocol().time_limit_s / step_s).ceil() as u64;
    if task.completed_at.is_none() && clock.steps < limit_steps {
        return Ok(());
    }
    let planned = study.plan[index];
    let (idle_s, total_s) = control.idle_and_total_s();
    let result = RunResult {
        run: planned.run,
        block: planned.block,
        option: planned.option,
        spikes: planned.spikes,
        seed: planned.seed,
        success: task.completed_at.is_some(),
        time_s: task.completed_at.unwrap_or(limit_steps) as f64 * step_s,
        mode_switches: control.mode_switches(),
        idle_share: if total_s > 0.0 { idle_s / total_s } else { 0.0 },
    };
    info!(
        "study run {} (option {}): {} in {:.1} s, {} mode switches",
        result.run,
        result.option,
        if result.success { "done" } else { "time up" },
        result.time_s,
        result.mode_switches
    );
    match result.to_csv() {
        Ok(line) => {
            study.runs_file.push(&line);
            study.error = study.runs_file.error().map(str::to_string);
        }
        Err(error) => study.error = Some(error.to_string()),
    }
    study.results.push(result);
    *input = DeviceInput::default();
    if let Some(recorder) = world.recorder.as_mut() {
        recorder.stop();
    }
    world.commands.entity(gripper).remove::<SimulatedUser>();
    world.time.pause();
    if index + 1 < study.plan.len() {
        study.stage = StudyStage::Before { index: index + 1 };
    } else if study.protocol().questionnaire {
        study.stage = StudyStage::Questionnaire { item: 0 };
    } else {
        study.finish();
    }
    Ok(())
}

/// An app that quits mid-study keeps every finished run.
fn keep_results_on_exit(mut exits: MessageReader<AppExit>, mut study: ResMut<Study>) {
    if exits.read().next().is_some() {
        study.close_early();
    }
}
