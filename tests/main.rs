//! The one integration-test binary of adof: each area is a module, sharing `common`.

mod bench;
mod common;
mod core_props;
mod reference_data;
mod replay;
mod scene;
