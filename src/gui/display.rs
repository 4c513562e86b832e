//! Whether the window can open here, and what to tell an engineer (often over SSH) when it
//! cannot: which variables were looked at, what to set, and that the headless commands
//! need no display at all.

/// What runs without a display.
pub const HEADLESS_HINT: &str = "the headless commands need no display: `adaptune run --scenario table4`, `adaptune sweep`, `adaptune replay FILE`, `adaptune tune` and `adaptune identify FILE`";

/// The variables a window on Linux needs one of, in the order they are reported.
const DISPLAY_VARS: [&str; 3] = ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"];

/// Why no window can open, when none of the display variables is set (Linux and the BSDs;
/// elsewhere the OS always has a display); `var` reads the environment.
pub fn missing_display(var: impl Fn(&str) -> Option<String>) -> Option<String> {
    if !cfg!(all(unix, not(target_os = "macos"))) {
        return None;
    }
    let set = DISPLAY_VARS
        .iter()
        .any(|name| var(name).is_some_and(|v| !v.is_empty()));
    (!set).then(|| {
        format!(
            "no display found: none of DISPLAY (X11), WAYLAND_DISPLAY or WAYLAND_SOCKET (Wayland) is set. On the bench PC's own screen, set DISPLAY=:0 (X11) or WAYLAND_DISPLAY=wayland-0; over SSH, connect with `ssh -X` (X11 forwarding). {HEADLESS_HINT}"
        )
    })
}

/// The window's start-up error in a user's words: winit's text without its source path
/// (`os error at ~/.cargo/registry/…/mod.rs:788: Failed to open connection to X server`),
/// with the display variables that were set, and the headless hint.
pub fn window_error(error: &str, var: impl Fn(&str) -> Option<String>) -> String {
    let reason = strip_source_location(error);
    let set: Vec<String> = DISPLAY_VARS
        .iter()
        .filter_map(|name| var(name).map(|v| format!("{name}={v}")))
        .collect();
    let on = if set.is_empty() {
        String::new()
    } else {
        format!(" on {}", set.join(", "))
    };
    format!(
        "cannot open the window{on}: {reason}. Check that the X server or Wayland compositor is running and that this user may use it (XAUTHORITY, xhost); {HEADLESS_HINT}"
    )
}

/// `… at /path/file.rs:123: message` → `…: message`.
fn strip_source_location(error: &str) -> String {
    let Some(rs) = error.find(".rs:") else {
        return error.to_string();
    };
    let after = &error[rs + 4..];
    let digits = after.chars().take_while(char::is_ascii_digit).count();
    let message = after[digits..].trim_start_matches(':').trim();
    let head = error[..rs].rfind(" at ").map_or("", |at| &error[..at]);
    if head.is_empty() {
        message.to_string()
    } else {
        format!("{head}: {message}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
        }
    }

    #[test]
    fn no_display_variable_says_what_to_set_and_what_runs_without() {
        let text = missing_display(env(&[])).expect("no display");
        for needle in ["no display found", "DISPLAY=:0", "ssh -X", "adaptune run"] {
            assert!(text.contains(needle), "{needle}: {text}");
        }
        assert!(missing_display(env(&[("DISPLAY", "")])).is_some());
        assert!(missing_display(env(&[("DISPLAY", ":0")])).is_none());
        assert!(missing_display(env(&[("WAYLAND_DISPLAY", "wayland-0")])).is_none());
    }

    #[test]
    fn a_winit_error_loses_its_source_path_and_names_the_display() {
        let winit = "winit EventLoopError: os error at /root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/winit-0.30.13/src/platform_impl/linux/mod.rs:788: Failed to open connection to X server";
        let text = window_error(winit, env(&[("DISPLAY", ":987")]));
        assert!(!text.contains(".cargo"), "{text}");
        assert!(
            text.starts_with("cannot open the window on DISPLAY=:987: winit EventLoopError: os error: Failed to open connection to X server."),
            "{text}"
        );
        assert!(text.contains("adaptune run"), "{text}");
        assert_eq!(strip_source_location("plain"), "plain");
    }
}
