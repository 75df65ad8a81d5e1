//! The trait of what proposes complete DoF sets from the host's observation.
//!
//! [`DofSource`]: what proposes complete DoF sets for a robot of n DoFs from what the host
//! lets it observe (a state, an image, a target), polled by the host each step, whose sets
//! go to the robot's [`crate::ProposedDofs`].

use adof_core::CompleteDofSet;

/// Proposes complete DoF sets (of the robot's n DoFs) from the host's observation `I`: a
/// learned model, a static PCA of recorded commands, an oracle of the task. The 2D gripper's
/// sources are `DofSource<SourceInput<'_>>` (`adof_gripper`), the Jaco example's oracle a
/// `DofSource` of its effector and target.
pub trait DofSource<I: ?Sized>: Send + Sync + 'static {
    /// A short name for the HUD and logs.
    fn name(&self) -> String;
    /// Called every step; returns a new set when one is ready. Must not block: a slow
    /// source hands work off and returns its result later.
    fn poll(&mut self, input: &I) -> Option<CompleteDofSet>;
    /// Something the user must be told (a failure and the fallback taken), handed out once.
    fn take_notice(&mut self) -> Option<String> {
        None
    }
}
