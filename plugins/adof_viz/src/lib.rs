#![doc = include_str!("../README.md")]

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
#[derive(Resource, Debug, Clone, Default, PartialEq, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq)]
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

/// Drawing of the scene for the windowed app. It draws into the host's cameras; a host
/// without one asks for it with `camera: true`.
#[derive(Debug, Clone, Default)]
pub struct VizPlugin {
    /// Spawn a 2D camera framing the arena and set the scene's clear colour (off by
    /// default: a host keeps its own camera and background).
    pub camera: bool,
}

/// The scene's background colour, set as `ClearColor` when [`VizPlugin::camera`] is on.
pub const BACKGROUND: Color = Color::srgb(0.93, 0.93, 0.9);

impl Plugin for VizPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Notices>()
            .register_type::<Notices>()
            .register_type::<HudVisible>()
            .register_type::<HudHelp>()
            .register_type::<Hud>()
            .register_type::<hud::ResultBanner>()
            .register_type::<sprites::SpikeSprite>()
            .register_type::<ObservationThumbnail>()
            .init_resource::<HudVisible>()
            .init_resource::<HudHelp>()
            .configure_sets(
                Update,
                (VizSystems::Sprites, VizSystems::Gizmos, VizSystems::Hud).chain(),
            )
            .add_observer(sprites::dress_gripper)
            .add_observer(sprites::dress_finger)
            .add_observer(sprites::dress_box)
            .add_observer(sprites::dress_goal)
            .add_systems(Startup, (hud::spawn_hud, thumbnail::spawn_thumbnail))
            .add_systems(Update, sprites::show_spikes.in_set(VizSystems::Sprites))
            .add_systems(Update, collect_source_notices.before(VizSystems::Hud))
            .add_systems(Update, arrows::draw_dof_arrows.in_set(VizSystems::Gizmos))
            .add_systems(
                Update,
                (hud::show_hud, hud::update_hud, thumbnail::update_thumbnail)
                    .chain()
                    .in_set(VizSystems::Hud),
            );
        if self.camera {
            app.insert_resource(ClearColor(BACKGROUND))
                .add_systems(Startup, sprites::spawn_camera);
        }
    }
}

/// DoF sources' notices (a model that failed and the fallback taken) join the HUD's.
fn collect_source_notices(
    mut messages: MessageReader<adof_gripper::DofSourceNotice>,
    mut notices: ResMut<Notices>,
) {
    for notice in messages.read() {
        if !notices.0.contains(&notice.message) {
            notices.0.push(notice.message.clone());
        }
    }
}

/// What a host needs to draw the scene.
pub mod prelude {
    #[doc(hidden)]
    pub use crate::{Notices, VizPlugin, VizSystems};
}
