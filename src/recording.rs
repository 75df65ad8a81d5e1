//! Recording in the demo: the button, the key and the status line.
//!
//! Recording in the demo: F3 or the "Record" button (lower left) starts and stops a
//! session (`adof_record`), and the line beside the button shows its state, including
//! any write error, while the run goes on.

use std::path::PathBuf;

use adof_record::{RecordPlugin, Recorder, RecordingRequest};
use bevy::prelude::*;

/// The key that starts and stops recording.
pub const RECORD_KEY: KeyCode = KeyCode::F3;

/// The recorder, its button and status line.
#[derive(Debug, Clone)]
pub struct DemoRecordingPlugin {
    /// Where sessions are written.
    pub folder: PathBuf,
    /// Start recording at once.
    pub start: bool,
    /// Draw the button and status line.
    pub ui: bool,
}

/// The button that starts and stops recording.
#[derive(Component, Debug, Clone, Copy)]
pub struct RecordButton;

/// The recording status line.
#[derive(Component, Debug, Clone, Copy)]
pub struct RecordStatus;

impl Plugin for DemoRecordingPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(RecordPlugin {
            folder: self.folder.clone(),
            ..default()
        });
        if self.start {
            app.add_systems(Startup, |mut requests: MessageWriter<RecordingRequest>| {
                requests.write(RecordingRequest::Start { name: None });
            });
        }
        if self.ui {
            app.add_systems(Startup, spawn_controls)
                .add_systems(Update, (toggle_recording, show_status).chain());
        }
    }
}

fn spawn_controls(mut commands: Commands) {
    let font = TextFont {
        font_size: FontSize::Px(13.0),
        ..default()
    };
    commands.spawn((
        Name::new("Recording controls"),
        Node {
            position_type: PositionType::Absolute,
            // Above the key help at the bottom.
            bottom: Val::Px(60.0),
            left: Val::Px(8.0),
            column_gap: Val::Px(8.0),
            align_items: AlignItems::Center,
            ..default()
        },
        children![
            (
                Button,
                RecordButton,
                Node {
                    padding: UiRect::axes(Val::Px(6.0), Val::Px(2.0)),
                    ..default()
                },
                BackgroundColor(Color::srgba(0.15, 0.15, 0.2, 0.85)),
                children![(
                    Text::new("Record (F3)"),
                    font.clone(),
                    TextColor(Color::WHITE)
                )],
            ),
            (
                Text::new(""),
                RecordStatus,
                font,
                TextColor(Color::srgb(1.0, 0.85, 0.4))
            ),
        ],
    ));
}

fn toggle_recording(
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Query<&Interaction, (Changed<Interaction>, With<RecordButton>)>,
    mut requests: MessageWriter<RecordingRequest>,
) {
    let pressed = buttons.iter().any(|i| *i == Interaction::Pressed);
    if pressed || keys.just_pressed(RECORD_KEY) {
        requests.write(RecordingRequest::Toggle);
    }
}

fn show_status(
    recorder: Res<Recorder>,
    button: Single<&Children, With<RecordButton>>,
    mut status: Single<&mut Text, With<RecordStatus>>,
    mut texts: Query<&mut Text, Without<RecordStatus>>,
) {
    let line = recorder.status_line().unwrap_or_default();
    if status.0 != line {
        status.0 = line;
    }
    let label = if recorder.is_recording() {
        "Stop recording (F3)"
    } else {
        "Record (F3)"
    };
    if let Some(mut text) = button.first().and_then(|c| texts.get_mut(*c).ok())
        && text.0 != label
    {
        text.0 = label.into();
    }
}
