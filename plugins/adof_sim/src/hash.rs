//! A stable hash of a scene's body poses, for determinism checks.
//!
//! A stable hash of a scene's body poses, for determinism checks (same seed and commands
//! must give the same hash, run after run).

use bevy::prelude::*;

use crate::components::SceneEntities;
use crate::frames::Pose2;

/// FNV-1a over the bit patterns of the given numbers: stable across runs and platforms
/// with the same float results.
pub fn hash_floats(values: impl IntoIterator<Item = f32>) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut hash = OFFSET;
    for value in values {
        for byte in value.to_bits().to_le_bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(PRIME);
        }
    }
    hash
}

/// The poses of a scene's moving bodies: gripper, both fingers, both boxes.
pub fn scene_poses(world: &World, scene: Entity) -> Option<[Pose2; 5]> {
    let parts = world.get::<SceneEntities>(scene)?;
    let pose = |e: Entity| world.get::<Transform>(e).map(Pose2::from_transform);
    Some([
        pose(parts.gripper)?,
        pose(parts.fingers[0])?,
        pose(parts.fingers[1])?,
        pose(parts.boxes[0])?,
        pose(parts.boxes[1])?,
    ])
}

/// Hash of [`scene_poses`]; `None` if the scene is not populated yet.
pub fn scene_hash(world: &World, scene: Entity) -> Option<u64> {
    let poses = scene_poses(world, scene)?;
    Some(hash_floats(
        poses
            .iter()
            .flat_map(|p| [p.position.x, p.position.y, p.angle]),
    ))
}
