//! The arrow reader's eye on its own presses.
//!
//! The arrow reader's eye on its own hands ([`PressWatch`]): a press that does not move
//! the task on as its arrows promised is left alone for a while.

use adof_core::DofMap;

use crate::policy::Phase;
use crate::reader::{DeviceValues, MIN_GAIN_PX};

/// How long a press is given to show the progress its arrows promised, s.
const STUCK_AFTER_S: f64 = 1.0;

/// How long a press that did not work is left alone, s.
const FUTILE_FOR_S: f64 = 3.0;

/// How long pressing may go on without a new best cost-to-go before the reader lets go, s.
const STALLED_AFTER_S: f64 = 3.0;

/// How long the reader waits, hands off, for other DoFs once pressing stalled, s (longer
/// than the cardinal options' idle switch, 5 s).
const WAIT_FOR_DOFS_S: f64 = 6.0;

/// The arrow reader's eye on its own hands, as a person's whose press does not do what
/// the arrows promised:
/// - a press held for [`STUCK_AFTER_S`] that has not lowered the cost-to-go by
///   [`MIN_GAIN_PX`] is futile (a wall, a jammed finger, a box the preview did not see):
///   it is not pressed again for [`FUTILE_FOR_S`], so the reader tries another input;
/// - pressing that has gone on for [`STALLED_AFTER_S`] without a new best cost-to-go (to
///   and fro around a point the offered DoFs cannot get past) stalls: the reader lets go
///   until the offered DoFs change (new adaptive DoFs at zero input, the idle switch of
///   the cardinal options) or [`WAIT_FOR_DOFS_S`] has passed.
///
/// A new task phase starts afresh.
#[derive(Debug, Clone, Default)]
pub(crate) struct PressWatch {
    /// The task phase looked at last.
    phase: Option<Phase>,
    /// The input held, the step it was first seen and the cost-to-go then.
    held: Option<(DeviceValues, u64, f32)>,
    /// Futile inputs with the step until which they are left alone.
    futile: Vec<(DeviceValues, u64)>,
    /// While pressing: the best cost-to-go so far and the step it was reached.
    best: Option<(f32, u64)>,
    /// After a stall: the DoFs it stalled on and the step until which the reader waits.
    waiting: Option<(DofMap, u64)>,
}

/// What the reader's hands may do now.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct HandsFree {
    /// Inputs left alone.
    pub futile: Vec<DeviceValues>,
    /// Whether to let go and wait for other DoFs.
    pub wait: bool,
}

impl PressWatch {
    /// Looks at the hands (`acting`) at `step` with the cost-to-go `cost` in `phase` and
    /// the DoFs `offered` (`steps` turns seconds into steps).
    pub(crate) fn look(
        &mut self,
        acting: DeviceValues,
        (phase, cost): (Phase, f32),
        (step, offered): (u64, &DofMap),
        steps: impl Fn(f64) -> u64,
    ) -> HandsFree {
        self.futile.retain(|(_, until)| *until > step);
        if self.phase != Some(phase) {
            *self = Self {
                phase: Some(phase),
                ..Self::default()
            };
        }
        if self
            .waiting
            .as_ref()
            .is_some_and(|(stalled_on, until)| stalled_on != offered || step >= *until)
        {
            self.waiting = None;
        }
        if acting.is_rest() {
            self.held = None;
            self.best = None;
        } else {
            self.watch_press(acting, cost, step, &steps);
            self.best = match self.best {
                Some((best, _)) if cost < best - MIN_GAIN_PX => Some((cost, step)),
                Some((_, since)) if step >= since + steps(STALLED_AFTER_S) => {
                    self.waiting = Some((offered.clone(), step + steps(WAIT_FOR_DOFS_S)));
                    None
                }
                Some(best) => Some(best),
                None => Some((cost, step)),
            };
        }
        HandsFree {
            futile: self.futile.iter().map(|(input, _)| *input).collect(),
            wait: self.waiting.is_some(),
        }
    }

    /// Whether the input held now works: futile after [`STUCK_AFTER_S`] without
    /// [`MIN_GAIN_PX`] of progress.
    fn watch_press(
        &mut self,
        acting: DeviceValues,
        cost: f32,
        step: u64,
        steps: impl Fn(f64) -> u64,
    ) {
        self.held = match self.held {
            Some((input, since, then)) if input.same_input(&acting) => {
                if step < since + steps(STUCK_AFTER_S) {
                    Some((input, since, then))
                } else if then - cost < MIN_GAIN_PX {
                    self.futile.push((input, step + steps(FUTILE_FOR_S)));
                    None
                } else {
                    Some((input, step, cost))
                }
            }
            _ => Some((acting, step, cost)),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn button(u: [f32; 2]) -> DeviceValues {
        DeviceValues {
            dof_buttons: u,
            ..DeviceValues::default()
        }
    }

    /// Steps of 0.1 s.
    fn steps(s: f64) -> u64 {
        (s * 10.0).round() as u64
    }

    fn dofs(first: [f64; 4]) -> DofMap {
        DofMap::new(adof_core::DMatrix::from_column_slice(4, 1, &first)).unwrap()
    }

    #[test]
    fn a_press_that_gets_nowhere_is_left_alone_and_one_that_works_is_not() {
        let phase = Phase::Approach(0);
        let offered = dofs([1.0, 0.0, 0.0, 0.0]);
        let mut watch = PressWatch::default();
        let look = |watch: &mut PressWatch, input, phase, cost, step| {
            watch.look(input, (phase, cost), (step, &offered), steps)
        };
        let stuck = button([1.0, 0.0]);
        for step in 0..10 {
            assert_eq!(
                look(&mut watch, stuck, phase, 100.0, step),
                HandsFree::default()
            );
        }
        assert_eq!(look(&mut watch, stuck, phase, 99.5, 10).futile, vec![stuck]);
        // Another input is free to try; the futile one stays out for 3 s.
        let other = button([0.0, 1.0]);
        for step in 11..40 {
            let free = look(&mut watch, other, phase, 100.0 - step as f32, step);
            assert_eq!(free.futile, vec![stuck], "step {step}");
            assert!(!free.wait);
        }
        assert!(look(&mut watch, other, phase, 50.0, 40).futile.is_empty());
        // A new phase starts afresh.
        let mut watch = PressWatch::default();
        for step in 0..=10 {
            look(&mut watch, stuck, phase, 100.0, step);
        }
        let next = Phase::Enter(0);
        assert!(look(&mut watch, stuck, next, 100.0, 11).futile.is_empty());
    }

    #[test]
    fn pressing_to_and_fro_without_a_new_best_lets_go_until_the_dofs_change() {
        let phase = Phase::Approach(0);
        let offered = dofs([1.0, 0.0, 0.0, 0.0]);
        let mut watch = PressWatch::default();
        // Forward and back, each a little progress that the other undoes: the last new best
        // (97, 2 px below the first) comes at step 3, and 3 s later the reader lets go.
        for step in 0..=33 {
            let input = button(if (step / 5) % 2 == 0 {
                [1.0, 0.0]
            } else {
                [-1.0, 0.0]
            });
            let cost = 100.0 - (step % 5) as f32;
            let free = watch.look(input, (phase, cost), (step, &offered), steps);
            assert_eq!(free.wait, step == 33, "step {step}");
        }
        // Hands off: still waiting on the same DoFs, free again once they change.
        let rest = DeviceValues::default();
        assert!(watch.look(rest, (phase, 100.0), (40, &offered), steps).wait);
        let other = dofs([0.0, 1.0, 0.0, 0.0]);
        assert!(!watch.look(rest, (phase, 100.0), (41, &other), steps).wait);
        // Steady progress never stalls.
        let mut watch = PressWatch::default();
        for step in 0..100 {
            let cost = 200.0 - step as f32;
            let free = watch.look(button([1.0, 0.0]), (phase, cost), (step, &offered), steps);
            assert_eq!(free, HandsFree::default(), "step {step}");
        }
    }
}
