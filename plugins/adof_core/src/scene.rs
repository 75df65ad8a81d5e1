//! The original 2D scene's geometry and speeds, in canvas pixels and seconds.
//!
//! The original scene's constants (reference-notes.md), in canvas pixels and seconds: shared by
//! the Bevy scene (`adof_sim`), the observation rasterizer (`adof_learn`) and the tools.

/// Canvas width in pixels.
pub const ARENA_WIDTH: f32 = 800.0;
/// Canvas height in pixels.
pub const ARENA_HEIGHT: f32 = 600.0;
/// Bodies are clamped back this far inside the canvas edge after every step.
pub const ARENA_MARGIN: f32 = 25.0;
/// Thickness of the four static walls just outside the canvas.
pub const WALL_THICKNESS: f32 = 100.0;
/// Box2D's scale in the original: pixels per metre. Masses and forces are converted with it.
pub const PIXELS_PER_METRE: f32 = 300.0;

/// Gripper body size (x along the fingers, y sideways).
pub const GRIPPER_SIZE: [f32; 2] = [15.0, 90.0];
/// Finger size (x along the fingers, y sideways).
pub const FINGER_SIZE: [f32; 2] = [30.0, 15.0];
/// Prismatic limits of each finger's distance from the gripper's centre line.
pub const FINGER_TRAVEL: [f32; 2] = [
    FINGER_SIZE[1] / 2.0,
    GRIPPER_SIZE[1] / 2.0 - FINGER_SIZE[1] / 2.0,
];
/// Finger centre ahead of the gripper centre (gripper half width + finger half length).
pub const FINGER_OFFSET_X: f32 = GRIPPER_SIZE[0] / 2.0 + FINGER_SIZE[0] / 2.0;
/// Maximum finger motor force in newtons (Box2D units of the original).
pub const FINGER_MOTOR_FORCE_N: f32 = 50.0;

/// Gain of the finger motors' velocity control, 1/s: the speed error is corrected within
/// about 1/gain seconds (limited by the motor force), like Box2D's motor that reaches its
/// speed within a step.
pub const FINGER_MOTOR_GAIN: f32 = 1000.0;

/// Box2D's sleep tolerances: bodies slower than 0.01 m/s (in units of the length scale)
/// and 2 deg/s may fall asleep. Rapier's defaults, scaled to pixels, would put a box
/// sliding at 100 px/s to sleep.
pub const SLEEP_LINEAR_THRESHOLD: f32 = 0.01;
/// Angular sleep tolerance, rad/s.
pub const SLEEP_ANGULAR_THRESHOLD: f32 = 2.0 * std::f32::consts::PI / 180.0;

/// Side lengths of the small and the large box.
pub const BOX_SIZES: [f32; 2] = [20.0, 30.0];
/// Box density (kg per square metre, as in Box2D), friction and restitution.
pub const BOX_DENSITY: f32 = 1.0;
/// Coulomb friction coefficient of the boxes.
pub const BOX_FRICTION: f32 = 0.3;
/// Restitution of the boxes.
pub const BOX_RESTITUTION: f32 = 0.5;
/// Floor friction of the original's friction joint: 10 N per square metre of a 20 px box,
/// used for both boxes.
pub const FLOOR_FRICTION_FORCE_N: f32 =
    10.0 * (20.0 / PIXELS_PER_METRE) * (20.0 / PIXELS_PER_METRE);
/// Spike ("pole") size: length along the box's +x, thickness.
pub const SPIKE_SIZE: [f32; 2] = [30.0, 5.0];
/// Goal marker radius (drawn only, no collider).
pub const GOAL_RADIUS: f32 = 10.0;

/// Speed of forward and sideways motion per unit command, px/s.
pub const TRANSLATION_SPEED: f32 = 50.0;
/// Rotation speed per unit command, rad/s (70 deg/s).
pub const ROTATION_SPEED: f32 = 70.0 * std::f32::consts::PI / 180.0;
/// Finger motor speed per unit grasp command, px/s (0.05 m/s).
pub const FINGER_SPEED: f32 = 0.05 * PIXELS_PER_METRE;

/// Default physics rate: the original stepped once per browser frame, about 30 Hz.
pub const DEFAULT_STEP_HZ: f64 = 30.0;

/// Mass of a body of density `density_kg_per_m2` and area `area_px2`, in kg.
pub fn mass_kg(density_kg_per_m2: f32, area_px2: f32) -> f32 {
    density_kg_per_m2 * area_px2 / (PIXELS_PER_METRE * PIXELS_PER_METRE)
}

/// A force in newtons expressed in the simulation's units (kg px / s^2).
pub fn force_px(newtons: f32) -> f32 {
    newtons * PIXELS_PER_METRE
}
