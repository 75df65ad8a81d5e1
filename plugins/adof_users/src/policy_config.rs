//! The policy's gains, tolerances and which of the users' habits it has.
//!
//! [`PolicyConfig`]: the gains and tolerances of a simulated user's task policy (bounded
//! by the user's delay, [`PolicyConfig::for_delay`]) and the switches that the people
//! users turn on and the presets keep off, so that the presets' rows stay as published.

use adof_core::scene::{ROTATION_SPEED, TRANSLATION_SPEED};
use serde::{Deserialize, Serialize};

/// The largest gain x speed x delay of a person's control loop that does not overshoot.
pub const LOOP_GAIN: f32 = 0.8;

/// Gains and tolerances of the policy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PolicyConfig {
    /// Command per pixel of position error (saturates at 1).
    pub position_gain: f32,
    /// Command per radian of heading error.
    pub heading_gain: f32,
    /// Distance behind the grasp point where the approach lines up, px (outside the
    /// reach of the fingers, so the gripper can turn there).
    pub standoff_px: f32,
    /// Position tolerance to move on from the standoff, px.
    pub line_up_px: f32,
    /// Heading tolerance to move on, rad.
    pub line_up_rad: f32,
    /// Box-to-goal distance at which the box is let go, px.
    pub release_px: f32,
    /// Attention to the boxes, as the arrow readers have it (`expert` and `novice` keep
    /// the original policy without it): take the box cheapest to line up behind rather
    /// than the nearest, line up again when the box being entered goes off ahead, and
    /// settle after a while of moving in (see `choice.rs` and
    /// [`Phase::Enter`](crate::Phase::Enter)).
    #[serde(default)]
    pub attentive: bool,
    /// Moving in is straight, as [`TaskPolicy::intend`](crate::TaskPolicy::intend) drives
    /// it (the standoff was chosen clear of the other box): the arrow-reading cost-to-go
    /// of [`Phase::Enter`](crate::Phase::Enter) leaves out the other box's clearances,
    /// whose edge otherwise draws the reader
    /// sideways off the line until it lines up again, over and over (the people users
    /// have it; the presets keep the cost they were published with).
    #[serde(default)]
    pub straight_way_in: bool,
    /// Moving in keeps to the line the policy keeps ([`crate::way_in::WayIn`]): the
    /// arrows' preview of a press counts only up to where the gripper would leave it, so
    /// a DoF that moves in while turning is not pressed past the point where the policy
    /// lines up again (the people users have it; the presets keep the cost they were
    /// published with).
    #[serde(default)]
    pub stays_on_the_line: bool,
    /// The fingers close on a box, hold it with no command, and open to let it go, as
    /// the people recorded on the gamepad did (they gave the fingers a command in 0.3-14 %
    /// of the frames that moved a held box): the carry gives the fingers 0 unless it
    /// pulls the box back or turns it ([`crate::drags_the_box`]), and the arrows count
    /// squeezing as worth something only for an input that does (`adof eval
    /// --hold-without-squeezing`; the primary people user and the presets squeeze all
    /// through the carry, as published).
    #[serde(default)]
    pub holds_without_squeezing: bool,
    /// A way in on the person's way that ends in lining up again (the box pushed off,
    /// not getting in, drifting off the way) is tried again from the person's standoff,
    /// up to [`PERSONS_WAY_TRIES`](crate::PERSONS_WAY_TRIES) times in all, before the
    /// policy takes its own (`adof eval --keep-the-persons-way`; the primary people user
    /// gives the person's way up at the first).
    #[serde(default)]
    pub keeps_the_persons_way: bool,
    /// Moving in on the person's way turns as it goes, as the people recorded did: the
    /// heading aimed at is the person's heading where the way in began (65 px out), turned
    /// towards the grasp's heading by the share of the way already gone
    /// ([`TaskPolicy::moving_in_target`](crate::TaskPolicy::moving_in_target); `adof
    /// eval --turn-on-the-way-in`; the primary people user aims at the grasp's heading
    /// from the first step, so it turns nearly in place as it starts).
    #[serde(default)]
    pub turns_on_the_way_in: bool,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        Self {
            position_gain: 0.08,
            heading_gain: 2.5,
            standoff_px: 65.0,
            line_up_px: 6.0,
            line_up_rad: 0.12,
            release_px: 4.0,
            attentive: false,
            straight_way_in: false,
            stays_on_the_line: false,
            holds_without_squeezing: false,
            keeps_the_persons_way: false,
            turns_on_the_way_in: false,
        }
    }
}

impl PolicyConfig {
    /// Gains for a user who acts `delay_s` after seeing (reaction time plus half the
    /// decision interval): a longer delay makes people slow down near a target, so the
    /// gain times the speed times the delay stays below about 0.8 (higher loops overshoot
    /// and oscillate). The default gains are the upper bounds.
    pub fn for_delay(delay_s: f64) -> Self {
        let base = Self::default();
        let delay = delay_s.max(1e-3) as f32;
        Self {
            position_gain: base
                .position_gain
                .min(LOOP_GAIN / (TRANSLATION_SPEED * delay)),
            heading_gain: base.heading_gain.min(LOOP_GAIN / (ROTATION_SPEED * delay)),
            ..base
        }
    }
}
