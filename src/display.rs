//! The display check the windowed commands make before Bevy starts.
//!
//! The display check the windowed commands (`demo`, `replay`, `study`) make before Bevy
//! starts, so that a machine without one (an SSH session, a container) gets a message
//! that names what is missing and what to do, instead of a panic inside winit.

use std::ffi::OsString;

use crate::error::{AppError, AppResult};

/// The environment variables through which a window system is reached on Linux and the
/// other Unix desktops winit supports (X11, then Wayland's two).
pub const DISPLAY_VARIABLES: [&str; 3] = ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"];

/// Ok when `what` (e.g. `the demo`) can open a window: on Unix desktops other than macOS,
/// when one of [`DISPLAY_VARIABLES`] is set (non-empty) as `lookup` reads the environment;
/// elsewhere always. The error names the variables and the ways out.
pub fn check_display(what: &str, lookup: impl Fn(&str) -> Option<OsString>) -> AppResult<()> {
    if !cfg!(all(unix, not(target_os = "macos"))) {
        return Ok(());
    }
    let reachable = DISPLAY_VARIABLES
        .iter()
        .any(|name| lookup(name).is_some_and(|value| !value.is_empty()));
    if reachable {
        return Ok(());
    }
    Err(AppError::NoDisplay(format!(
        "{what} needs a display: none of {} is set in this environment (an SSH session or \
         a container?). Run it on a desktop, forward one (`ssh -X`), or start a virtual one \
         (`xvfb-run -a adof ...`); `adof eval`, `adof study --headless` and `adof replay \
         --headless` need no display",
        DISPLAY_VARIABLES.join(", ")
    )))
}

/// [`check_display`] on this process's environment.
pub fn require_display(what: &str) -> AppResult<()> {
    check_display(what, |name| std::env::var_os(name))
}
