//! `adaptune` with no display (over SSH, in a container) says so in a user's words, with
//! what to set and the headless commands, and exits non-zero; never a winit source path.

use std::process::Command;

fn window_without(vars: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_adaptune"));
    for name in ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"] {
        cmd.env_remove(name);
    }
    cmd.envs(vars.iter().copied());
    let out = cmd.output().expect("runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn no_display_variable_is_named_with_what_to_do() {
    let (code, stderr) = window_without(&[]);
    assert_eq!(code, Some(1), "{stderr}");
    for needle in ["no display found", "DISPLAY", "ssh -X", "adaptune run"] {
        assert!(stderr.contains(needle), "{needle}: {stderr}");
    }
    assert!(!stderr.contains(".cargo"), "{stderr}");
}

#[test]
fn a_display_nobody_serves_is_named_without_a_source_path() {
    let (code, stderr) = window_without(&[("DISPLAY", ":987")]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot open the window on DISPLAY=:987"),
        "{stderr}"
    );
    assert!(stderr.contains("adaptune run"), "{stderr}");
    assert!(!stderr.contains(".cargo"), "{stderr}");
}
