//! Physics bodies of a new scene created in a fixed order.
//!
//! Physics bodies of a new scene are created in a fixed order: gripper, fingers, boxes,
//! walls. bevy_rapier creates bodies in query order, which follows the app's archetypes
//! (which plugins added which components, and when), and rapier's results depend on the
//! order of its handles. A fixed order makes a scene's physics the same in every app, so a
//! session recorded in one app replays exactly in another.

use bevy::prelude::*;
use bevy_rapier2d::plugin::systems::{init_colliders, init_rigid_bodies};
use bevy_rapier2d::prelude::RapierContextEntityLink;

use crate::components::{SceneEntities, SceneParts};

/// On a scene whose parts have no physics bodies yet.
#[derive(Component, Debug, Clone, Copy, Default, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct AwaitingPhysics;

/// `FixedUpdate`, just before rapier's sync: links each part of a new scene to the scene's
/// physics context and creates its body and collider, one part after the other.
pub(crate) fn create_bodies_in_order(
    world: &mut World,
    new_scenes: &mut QueryState<(Entity, &SceneEntities, &SceneParts), With<AwaitingPhysics>>,
) -> Result {
    let pending: Vec<(Entity, Vec<Entity>)> = new_scenes
        .iter(world)
        .map(|(scene, parts, all)| {
            let mut order = vec![parts.gripper, parts.fingers[0], parts.fingers[1]];
            order.extend(parts.boxes);
            // The walls (and the goal, which has no body), in spawn order.
            let rest: Vec<Entity> = all.iter().filter(|e| !order.contains(e)).collect();
            order.extend(rest);
            (scene, order)
        })
        .collect();
    for (scene, order) in pending {
        for part in order {
            world
                .entity_mut(part)
                .insert(RapierContextEntityLink(scene));
            world.run_system_cached(init_rigid_bodies)?;
            world.run_system_cached(init_colliders)?;
        }
        world.entity_mut(scene).remove::<AwaitingPhysics>();
    }
    Ok(())
}
