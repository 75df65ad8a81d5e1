//! The study's screens in the window: instructions, pauses, questions.
//!
//! The study's screens in the window: instructions before each block, a pause between
//! runs, the questionnaire and the closing screen. Enter, Space or the gamepad's A button
//! confirm; 1 to 5 answer.

use adof_gripper::ControlOption;
use bevy::prelude::*;

use crate::plugin::{Question, Study, StudyAnswer, StudyConfirm, StudyStage};

/// The screens of the study mode.
#[derive(Debug, Clone, Default)]
pub struct StudyScreenPlugin;

/// The full-window overlay.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct StudyOverlay;

impl Plugin for StudyScreenPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<StudyOverlay>()
            .add_systems(Startup, spawn_overlay)
            .add_systems(Update, (read_answers, show_stage, close_when_done).chain());
    }
}

fn spawn_overlay(mut commands: Commands) {
    commands.spawn((
        Name::new("Study overlay"),
        StudyOverlay,
        Node {
            position_type: PositionType::Absolute,
            width: Val::Percent(100.0),
            height: Val::Percent(100.0),
            padding: UiRect::all(Val::Px(48.0)),
            justify_content: JustifyContent::Center,
            align_items: AlignItems::Center,
            ..default()
        },
        BackgroundColor(Color::srgba(0.05, 0.05, 0.08, 0.92)),
        GlobalZIndex(10),
        children![(
            Text::new(""),
            TextFont {
                font_size: FontSize::Px(20.0),
                ..default()
            },
            TextColor(Color::WHITE),
        )],
    ));
}

fn method_text(option: u8) -> String {
    let label = ControlOption::from_number(option).map_or("?", |o| o.label());
    let how = match option {
        2 => {
            "Four buttons drive two cardinal DoFs at a time; stop for 5 s to switch to the next pair."
        }
        4 => {
            "Four buttons drive the two DoFs the arrows show; they adapt to the scene. Stop for 5 s to switch."
        }
        _ => "Use the control shown on the arrows.",
    };
    format!("{label}\n{how}")
}

/// What the screen says at `stage`, or `None` while a run is going.
pub fn screen_text(study: &Study, stage: StudyStage) -> Option<String> {
    let total = study.plan.len();
    match stage {
        StudyStage::Running { .. } => None,
        StudyStage::Before { index } => {
            let run = study.plan[index];
            let previous = study.results.last().map(|r| {
                let outcome = if r.success { "done" } else { "time up" };
                format!("Run {} {outcome} after {:.1} s.\n\n", r.run, r.time_s)
            });
            let new_block = index == 0 || study.plan[index - 1].block != run.block;
            let spikes_start = run.spikes && (index == 0 || !study.plan[index - 1].spikes);
            let mut text = previous.unwrap_or_default();
            if new_block {
                let blocks = study.plan.last().map_or(0, |r| r.block);
                text += &format!(
                    "Block {} of {blocks}, option {}\n\nBring both boxes to the green goal, one after the other.\n",
                    run.block,
                    method_text(run.option)
                );
            }
            if spikes_start {
                text += "From now on the boxes have spikes: grasp them from the other side.\n";
            }
            text += &format!("\nPress Enter (or A) to start run {} of {total}.", run.run);
            Some(text)
        }
        StudyStage::Questionnaire { item } => {
            let (option, question) = study.question(item);
            let label = ControlOption::from_number(option).map_or("?", |o| o.label());
            let (ask, low, high) = match question {
                Question::Speed => (
                    "How fast could you solve the task",
                    "very slow",
                    "very fast",
                ),
                Question::Ease => ("How easy was it to control", "very hard", "very easy"),
            };
            Some(format!(
                "Questionnaire ({} of 4)\n\nMethod: {label}\n{ask}?\n\n1 = {low} ... 5 = {high}\n\nPress 1, 2, 3, 4 or 5.",
                item + 1
            ))
        }
        StudyStage::Done => Some(format!(
            "Thank you!\n\nResults saved in {}.",
            study.folder.display()
        )),
    }
}

fn read_answers(
    keys: Res<ButtonInput<KeyCode>>,
    gamepads: Query<&Gamepad>,
    mut confirms: MessageWriter<StudyConfirm>,
    mut answers: MessageWriter<StudyAnswer>,
) {
    let confirm = keys.any_just_pressed([KeyCode::Enter, KeyCode::NumpadEnter, KeyCode::Space])
        || gamepads
            .iter()
            .any(|g| g.just_pressed(GamepadButton::South));
    if confirm {
        confirms.write(StudyConfirm);
    }
    let digits = [
        [KeyCode::Digit1, KeyCode::Numpad1],
        [KeyCode::Digit2, KeyCode::Numpad2],
        [KeyCode::Digit3, KeyCode::Numpad3],
        [KeyCode::Digit4, KeyCode::Numpad4],
        [KeyCode::Digit5, KeyCode::Numpad5],
    ];
    for (value, pair) in (1u8..).zip(digits) {
        if keys.any_just_pressed(pair) {
            answers.write(StudyAnswer(value));
        }
    }
}

fn show_stage(
    study: Res<Study>,
    overlay: Single<(&mut Node, &Children), With<StudyOverlay>>,
    mut texts: Query<&mut Text>,
) {
    let (mut node, children) = overlay.into_inner();
    let text = screen_text(&study, study.stage);
    let display = if text.is_some() {
        Display::Flex
    } else {
        Display::None
    };
    if node.display != display {
        node.display = display;
    }
    if let (Some(wanted), Some(mut shown)) =
        (text, children.first().and_then(|c| texts.get_mut(*c).ok()))
        && shown.0 != wanted
    {
        shown.0 = wanted;
    }
}

/// After the closing screen, a confirmation closes the window.
fn close_when_done(
    study: Res<Study>,
    mut confirms: MessageReader<StudyConfirm>,
    mut exit: MessageWriter<AppExit>,
) {
    if confirms.read().count() > 0 && study.stage == StudyStage::Done {
        exit.write(AppExit::Success);
    }
}
