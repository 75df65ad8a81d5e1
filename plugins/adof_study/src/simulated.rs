//! The simulated participant of a headless study.
//!
//! The simulated participant of a headless study: it takes each run's new gripper,
//! confirms every screen at once and rates the methods from its own runs.

use adof_sim::Gripper;
use adof_users::SimulatedUser;
use bevy::prelude::*;

use crate::plugin::{Study, StudyAnswer, StudyConfirm, StudyStage, StudySystems};
use crate::results::{Rating, RunResult};

/// The simulated participant of a study whose [`Study`] names one (nothing otherwise):
/// add it beside the study plugin.
#[derive(Debug, Clone, Default)]
pub struct SimulatedParticipantPlugin;

impl Plugin for SimulatedParticipantPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(PreUpdate, answer_for_simulated.in_set(StudySystems::Answer))
            .add_observer(attach_simulated_participant);
    }
}

/// A simulated participant confirms at once and answers from its own runs.
fn answer_for_simulated(
    study: Res<Study>,
    mut confirms: MessageWriter<StudyConfirm>,
    mut answers: MessageWriter<StudyAnswer>,
) {
    if study.simulated.is_none() {
        return;
    }
    match study.stage {
        StudyStage::Before { .. } => {
            confirms.write(StudyConfirm);
        }
        StudyStage::Questionnaire { item } => {
            let (option, question) = study.question(item);
            let rating = simulated_rating(&study.results, study.protocol().methods, option);
            answers.write(StudyAnswer(question.answer(&rating)));
        }
        _ => {}
    }
}

/// The ratings a simulated participant gives `option` after `results`: 3 for a tie, up to
/// 5 (down to 1) the faster (slower) its mean time was than the other method's (speed),
/// and the fewer (more) mode switches per run it needed (ease).
pub fn simulated_rating(results: &[RunResult], methods: [u8; 2], option: u8) -> Rating {
    let mean = |option: u8, value: fn(&RunResult) -> f64| {
        let values: Vec<f64> = results
            .iter()
            .filter(|r| r.option == option)
            .map(value)
            .collect();
        adof_eval::stats::mean(&values)
    };
    let other = if methods[0] == option {
        methods[1]
    } else {
        methods[0]
    };
    let score = |own: f64, theirs: f64| {
        let relative = (theirs - own) / (theirs + own).max(1e-9);
        (3.0 + 4.0 * relative).round().clamp(1.0, 5.0) as u8
    };
    Rating {
        option,
        speed: score(mean(option, |r| r.time_s), mean(other, |r| r.time_s)),
        ease: score(
            mean(option, |r| r.mode_switches as f64) + 1.0,
            mean(other, |r| r.mode_switches as f64) + 1.0,
        ),
    }
}

/// A simulated participant takes the new gripper of each run (its noise seeded by the
/// run's layout seed).
fn attach_simulated_participant(add: On<Add, Gripper>, study: Res<Study>, mut commands: Commands) {
    if let (Some(profile), StudyStage::Running { index }) = (&study.simulated, study.stage) {
        let seed = study.plan[index].seed;
        commands
            .entity(add.entity)
            .insert(SimulatedUser::new(profile.clone(), seed));
    }
}
