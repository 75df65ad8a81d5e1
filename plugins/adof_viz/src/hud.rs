//! The HUD: option, offered DoFs, the DoF set and the run's progress.
//!
//! The HUD (shown while [`HudVisible`]; the demo toggles it with H): control option, offered DoF indices, the complete DoF set with
//! its weights, time to the next idle switch, FPS, the run's progress and notices; the
//! keyboard help; and the result of a finished run.

use std::fmt::Write;

use adof_core::DofSelector;
use adof_gripper::{Controller, DofControl, DofSourceSlot};
use adof_sim::{GripperObservation, InScene, SceneClock, Spikes, TaskProgress};
use bevy::diagnostic::{DiagnosticsStore, FrameTimeDiagnosticsPlugin};
use bevy::prelude::*;

use crate::Notices;

/// Whether the HUD is shown (the host toggles it).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq)]
pub struct HudVisible(pub bool);

impl Default for HudVisible {
    fn default() -> Self {
        Self(true)
    }
}

/// The HUD text (top left).
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct Hud;

/// The result banner of a finished run (centre).
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct ResultBanner;

/// The keyboard help at the bottom left; the default names the control's default keys,
/// a host adds its own.
#[derive(Resource, Debug, Clone, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq)]
pub struct HudHelp(pub String);

impl Default for HudHelp {
    fn default() -> Self {
        Self(
            "Option 1: arrows move, J/L turn, I/K close/open.   \
Options 2 and 4: W/S first DoF, D/A second DoF.\n\
E next DoFs, Q first DoFs.   Options 3 and 5: gamepad sticks and triggers (or the keys)."
                .into(),
        )
    }
}

/// A line of overlay text at an absolute place on the screen.
fn overlay_text(name: &'static str, size: f32, color: Color, node: Node) -> impl Bundle {
    (
        Name::new(name),
        Text::new(""),
        TextFont {
            font_size: FontSize::Px(size),
            ..default()
        },
        TextColor(color),
        Node {
            position_type: PositionType::Absolute,
            ..node
        },
    )
}

pub(crate) fn spawn_hud(help: Res<HudHelp>, mut commands: Commands) {
    let at = |top: Val, bottom: Val, left: Val| Node {
        top,
        bottom,
        left,
        ..default()
    };
    commands.spawn((
        Hud,
        overlay_text(
            "HUD",
            13.0,
            Color::srgb(0.1, 0.1, 0.15),
            at(Val::Px(6.0), Val::Auto, Val::Px(8.0)),
        ),
    ));
    commands
        .spawn(overlay_text(
            "Help",
            11.0,
            Color::srgb(0.25, 0.25, 0.3),
            at(Val::Auto, Val::Px(6.0), Val::Px(8.0)),
        ))
        .insert(Text::new(help.0.clone()));
    commands.spawn((
        ResultBanner,
        overlay_text(
            "Result",
            20.0,
            Color::srgb(0.05, 0.4, 0.1),
            at(Val::Percent(42.0), Val::Auto, Val::Percent(18.0)),
        ),
    ));
}

pub(crate) fn show_hud(visible: Res<HudVisible>, mut huds: Query<&mut Visibility, With<Hud>>) {
    if visible.is_changed() {
        for mut visibility in &mut huds {
            *visibility = if visible.0 {
                Visibility::Inherited
            } else {
                Visibility::Hidden
            };
        }
    }
}

fn describe(
    (controller, control): (&Controller, &DofControl),
    source: &DofSourceSlot,
    observation: Option<&GripperObservation>,
    spikes: bool,
    run_s: f64,
    progress: &TaskProgress,
    fps: Option<f64>,
) -> String {
    let mut text = String::new();
    let _ = writeln!(text, "Option {}", controller.option().label());
    match control.selector() {
        Some(selector) => describe_dofs(&mut text, selector),
        None => {
            let _ = writeln!(
                text,
                "Mode {}   switches {}",
                control.mode() + 1,
                control.mode_switches()
            );
        }
    }
    let _ = writeln!(
        text,
        "DoF source: {}   spikes: {}   FPS: {}",
        source.0.name(),
        if spikes { "on" } else { "off" },
        fps.map_or("-".into(), |f| format!("{f:.0}"))
    );
    if let Some(observation) = observation.filter(|o| o.revision > 0) {
        let _ = writeln!(
            text,
            "Observation: {} {} x {} px, image {}",
            observation.source.name(),
            observation.image.size,
            observation.image.size,
            observation.revision
        );
    }
    let delivered = progress.done.iter().filter(|&&d| d).count();
    let _ = write!(text, "Run: {run_s:.1} s   boxes delivered: {delivered}/2");
    if progress.completed_at.is_some() {
        let _ = write!(text, "   complete");
    }
    text
}

/// The offered DoF indices, the time to the next idle switch and the complete set with
/// its weights (the chosen DoFs marked).
fn describe_dofs(text: &mut String, selector: &DofSelector) {
    let chosen: Vec<String> = selector
        .chosen()
        .iter()
        .map(|i| (i + 1).to_string())
        .collect();
    let _ = write!(text, "Offered DoFs: {}", chosen.join(", "));
    if let Some(left) = selector.time_to_switch_s() {
        let _ = write!(text, "   next switch in {left:.1} s");
    }
    let _ = writeln!(text, "   switches {}", selector.mode_switches());
    let _ = writeln!(text, "DoF   forward sideways rotation   grasp   weight");
    let set = selector.dof_set();
    for (index, column) in set.matrix().column_iter().enumerate() {
        let marker = if selector.chosen().contains(&index) {
            '>'
        } else {
            ' '
        };
        let _ = write!(text, "{marker}{:<3}", index + 1);
        for value in column.iter() {
            let _ = write!(text, " {value:>8.3}");
        }
        let _ = writeln!(text, " {:>8.3}", set.weights()[index]);
    }
}

pub(crate) fn update_hud(
    grippers: Query<(
        &Controller,
        &DofControl,
        &DofSourceSlot,
        Option<&GripperObservation>,
        &InScene,
    )>,
    scenes: Query<(&Spikes, &SceneClock, &TaskProgress)>,
    fixed: Res<Time<Fixed>>,
    diagnostics: Option<Res<DiagnosticsStore>>,
    notices: Res<Notices>,
    mut hud: Single<&mut Text, (With<Hud>, Without<ResultBanner>)>,
    mut banner: Single<&mut Text, With<ResultBanner>>,
) {
    let Some((controller, control, source, observation, in_scene)) = grippers.iter().next() else {
        return;
    };
    let Ok((spikes, clock, progress)) = scenes.get(in_scene.0) else {
        return;
    };
    let step_s = fixed.timestep().as_secs_f64();
    let fps = diagnostics
        .as_ref()
        .and_then(|d| d.get(&FrameTimeDiagnosticsPlugin::FPS))
        .and_then(|fps| fps.smoothed());
    let run_s = clock.steps as f64 * step_s;
    let mut text = describe(
        (controller, control),
        source,
        observation,
        spikes.0,
        run_s,
        progress,
        fps,
    );
    for notice in &notices.0 {
        let _ = write!(text, "\n! {notice}");
    }
    if hud.0 != text {
        hud.0 = text;
    }
    let result = match progress.completed_at {
        Some(steps) => format!(
            "Both boxes delivered in {:.1} s with {} mode switches.\nPress R for the next run.",
            steps as f64 * step_s,
            control.mode_switches()
        ),
        None => String::new(),
    };
    if banner.0 != result {
        banner.0 = result;
    }
}
