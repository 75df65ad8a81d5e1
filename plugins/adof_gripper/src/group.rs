//! The plugin group of the 2D scene with its control options.
//!
//! [`ControlledScenePlugins`]: the 2D scene with the paper's control options, the set most
//! apps of the scene add (models come on top from `adof_infer`).

use adof_sim::SimPlugin;
use bevy::app::{PluginGroup, PluginGroupBuilder};

use crate::ControlPlugin;

/// [`SimPlugin`] and [`ControlPlugin`], configured together. Inside a host, the host's
/// physics and fixed rate are kept ([`SimPlugin`]'s defaults); devices are read through
/// leafwing unless [`ControlPlugin::headless`] is given.
#[derive(Debug, Clone, Default)]
pub struct ControlledScenePlugins {
    /// The scene.
    pub sim: SimPlugin,
    /// The control options and devices.
    pub control: ControlPlugin,
}

impl PluginGroup for ControlledScenePlugins {
    fn build(self) -> PluginGroupBuilder {
        PluginGroupBuilder::start::<Self>()
            .add(self.sim)
            .add(self.control)
    }
}
