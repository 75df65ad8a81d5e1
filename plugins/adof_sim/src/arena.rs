//! Moving bodies kept inside the arena after every step.
//!
//! Keeping bodies inside the arena: after every step each moving body is clamped back to
//! a margin inside the canvas, as the original did.

use bevy::prelude::*;

use crate::components::KeptInArena;
use crate::constants::{ARENA_HEIGHT, ARENA_MARGIN, ARENA_WIDTH};

/// The largest |x| and |y| a body centre may have.
pub const ARENA_LIMIT: Vec2 = Vec2::new(
    ARENA_WIDTH / 2.0 - ARENA_MARGIN,
    ARENA_HEIGHT / 2.0 - ARENA_MARGIN,
);

pub(crate) fn keep_inside_arena(mut bodies: Query<&mut Transform, With<KeptInArena>>) {
    for mut transform in &mut bodies {
        let position = transform.translation.truncate();
        let clamped = position.clamp(-ARENA_LIMIT, ARENA_LIMIT);
        if clamped != position {
            transform.translation.x = clamped.x;
            transform.translation.y = clamped.y;
        }
    }
}
