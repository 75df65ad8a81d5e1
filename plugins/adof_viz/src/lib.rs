//! adof_viz: what a person sees of the 2D scene in the windowed app: sprites and meshes
//! for the bodies, arrow gizmos for the offered DoFs, the HUD with the DoF set and the run's
//! progress, on-screen notices and a picture of the model's observation. Headless runs
//! leave it out.
#![warn(missing_docs)]

mod arrows;
mod hud;
mod sprites;
mod thumbnail;

use bevy::prelude::*;

pub use arrows::{ARROW_STEPS, DOF_COLORS, dof_arrow_paths, grasp_arrows};
pub use hud::{Hud, HudHelp, HudVisible};
pub use thumbnail::{ObservationThumbnail, THUMBNAIL_PX, observation_picture};

/// Messages the user must see (a broken settings entry, a missing model and the fallback
/// taken); shown in the HUD until the app ends.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct Notices(pub Vec<String>);

/// Ordering of the drawing systems (all in `Update`, outside the simulation).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VizSystems {
    /// Sprites follow the scene (spike visibility).
    Sprites,
    /// Gizmos: DoF arrows and the goal.
    Gizmos,
    /// Text: HUD, help, completion banner.
    Hud,
}

/// Drawing of the scene for the windowed app.
#[derive(Debug, Clone, Default)]
pub struct VizPlugin;

impl Plugin for VizPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Notices>()
            .init_resource::<HudVisible>()
            .init_resource::<HudHelp>()
            .insert_resource(ClearColor(Color::srgb(0.93, 0.93, 0.9)))
            .configure_sets(
                Update,
                (VizSystems::Sprites, VizSystems::Gizmos, VizSystems::Hud).chain(),
            )
            .add_observer(sprites::dress_gripper)
            .add_observer(sprites::dress_finger)
            .add_observer(sprites::dress_box)
            .add_observer(sprites::dress_goal)
            .add_systems(
                Startup,
                (
                    sprites::spawn_camera,
                    hud::spawn_hud,
                    thumbnail::spawn_thumbnail,
                ),
            )
            .add_systems(Update, sprites::show_spikes.in_set(VizSystems::Sprites))
            .add_systems(Update, collect_source_notices.before(VizSystems::Hud))
            .add_systems(Update, arrows::draw_dof_arrows.in_set(VizSystems::Gizmos))
            .add_systems(
                Update,
                (hud::show_hud, hud::update_hud, thumbnail::update_thumbnail)
                    .chain()
                    .in_set(VizSystems::Hud),
            );
    }
}

/// DoF sources' notices (a model that failed and the fallback taken) join the HUD's.
fn collect_source_notices(
    mut messages: MessageReader<adof_control::DofSourceNotice>,
    mut notices: ResMut<Notices>,
) {
    for notice in messages.read() {
        if !notices.0.contains(&notice.message) {
            notices.0.push(notice.message.clone());
        }
    }
}
