//! Seeded random commands for smoke tests and benchmarks.
//!
//! Seeded random commands for smoke tests and benchmarks: each gripper with a
//! [`RandomCommander`] gets a random command held for a random number of steps.

use bevy::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{GripperCommand, SimSystems};

/// A deterministic source of random commands: each of the four values is zero with
/// probability 1/2, otherwise uniform in [-1, 1]; a command is held for 1 to 30 steps.
#[derive(Component, Debug, Clone, Reflect)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct RandomCommander {
    rng: ChaCha8Rng,
    command: [f32; 4],
    hold: u32,
}

impl RandomCommander {
    /// A commander whose sequence is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            command: [0.0; 4],
            hold: 0,
        }
    }

    /// The command for the next step.
    pub fn next_command(&mut self) -> [f32; 4] {
        if self.hold == 0 {
            self.hold = self.rng.random_range(1..=30);
            let rng = &mut self.rng;
            self.command = std::array::from_fn(|_| {
                if rng.random_bool(0.5) {
                    0.0
                } else {
                    rng.random_range(-1.0..=1.0)
                }
            });
        }
        self.hold -= 1;
        self.command
    }
}

/// Adds the system that writes each [`RandomCommander`]'s next command into its entity's
/// [`GripperCommand`] in [`SimSystems::Input`].
#[derive(Debug, Default, Clone, Copy)]
pub struct RandomCommandPlugin;

impl Plugin for RandomCommandPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(FixedUpdate, drive_randomly.in_set(SimSystems::Input));
    }
}

fn drive_randomly(mut grippers: Query<(&mut RandomCommander, &mut GripperCommand)>) {
    for (mut commander, mut command) in &mut grippers {
        command.0 = commander.next_command();
    }
}
