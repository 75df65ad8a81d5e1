//! The one integration-test binary of adof: each area is a module, sharing `common`.

mod arm;
mod arrow_user;
mod batch;
mod bench;
mod common;
mod control;
mod core_props;
mod crossval;
#[cfg(feature = "window")]
mod demo;
mod devices;
mod encodings;
mod eval;
mod fuzz;
mod host;
mod infer;
mod infer_fallback;
mod install;
mod jaco;
mod layout;
mod learn;
mod learned_intent;
#[cfg(feature = "window")]
mod model_assets;
mod model_cards;
mod motion;
mod people;
mod people_habits;
mod policy;
mod recording;
mod reference_data;
mod replay;
mod report;
mod resume;
mod scene;
mod settings;
mod shipped_models;
mod stats;
mod study;
mod symmetry;
mod tables;
#[cfg(feature = "window")]
mod vision;
