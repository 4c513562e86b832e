//! "Open in Rerun": start the viewer on a recording, or as a live target, when the `rerun`
//! command is installed; otherwise say how to install it.
//!
//! Every viewer adaptune starts listens on loopback only (`rerun --bind 127.0.0.1`): the
//! viewer hosts a gRPC server on port 9876, and Rerun's own default is every interface,
//! where anyone on a lab network could stream into it or read its buffer. Exposing it is
//! a deliberate choice: `adaptune --rerun-bind ADDR` or `ADAPTUNE_RERUN_BIND=ADDR`, and
//! the address is then shown.

use std::net::{IpAddr, Ipv4Addr};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;

/// Where a viewer that adaptune starts listens unless told otherwise: this machine only.
pub const DEFAULT_VIEWER_BIND: IpAddr = IpAddr::V4(Ipv4Addr::LOCALHOST);
/// The port a Rerun viewer listens on (Rerun's default).
pub const VIEWER_PORT: u16 = 9876;
/// The environment setting that exposes the viewer (the `--rerun-bind` flag wins).
pub const BIND_ENV: &str = "ADAPTUNE_RERUN_BIND";

static BIND_FLAG: OnceLock<IpAddr> = OnceLock::new();

/// Sets the viewer's bind address for this process (the `--rerun-bind` flag); the first
/// call wins.
pub fn set_viewer_bind(addr: IpAddr) {
    let _ = BIND_FLAG.set(addr);
}

/// The address viewers started by this process listen on: the `--rerun-bind` flag, else
/// `$ADAPTUNE_RERUN_BIND`, else 127.0.0.1. A bad setting is an error naming it.
pub fn viewer_bind() -> Result<IpAddr, String> {
    if let Some(addr) = BIND_FLAG.get() {
        return Ok(*addr);
    }
    match std::env::var(BIND_ENV) {
        Ok(text) if !text.trim().is_empty() => text.trim().parse().map_err(|e| {
            format!("{BIND_ENV}={text} is not an IP address ({e}); use e.g. 127.0.0.1 or 0.0.0.0")
        }),
        _ => Ok(DEFAULT_VIEWER_BIND),
    }
}

/// Where a viewer bound to `bind` can be reached, in words, e.g. `127.0.0.1:9876 (this
/// machine only)` or `0.0.0.0:9876 (every network interface: anyone who can reach this
/// machine can stream into the viewer or read what it holds)`.
pub fn listen_text(bind: IpAddr) -> String {
    if bind.is_loopback() {
        format!("{bind}:{VIEWER_PORT} (this machine only)")
    } else if bind.is_unspecified() {
        format!(
            "{bind}:{VIEWER_PORT} (every network interface: anyone who can reach this machine can stream into the viewer or read what it holds)"
        )
    } else {
        format!(
            "{bind}:{VIEWER_PORT} (reachable from the network at that address: anyone who can reach it can stream into the viewer or read what it holds)"
        )
    }
}

/// The Rerun version the recordings are written for.
pub const RERUN_VERSION: &str = "0.36.3";

/// How to get the viewer when it is missing.
pub fn install_hint() -> String {
    format!(
        "the Rerun viewer (`rerun`) is not on PATH; install it with \
         `pip install rerun-sdk=={RERUN_VERSION}` (in a venv), then try again"
    )
}

/// What to open the viewer on.
#[derive(Debug, Clone, PartialEq)]
pub enum ViewerTarget {
    /// A recording on disk (`rerun FILE`).
    File(PathBuf),
    /// A viewer that listens for live streams on its default port (`rerun`), which a
    /// recorder streaming to the default URL then connects to.
    Listen,
}

/// Why the viewer could not be started.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ViewerError {
    /// `rerun` is not installed; the message says how to install it.
    #[error("{0}")]
    NotInstalled(String),
    #[error("the recording {} does not exist", .0.display())]
    NoSuchFile(PathBuf),
    #[error("cannot start {program}: {reason}")]
    Spawn { program: String, reason: String },
}

/// The `rerun` executable: `$ADAPTUNE_RERUN` if set, else the first `rerun` on PATH.
pub fn find_rerun() -> Option<PathBuf> {
    if let Some(explicit) = std::env::var_os("ADAPTUNE_RERUN") {
        let p = PathBuf::from(explicit);
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("rerun"))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        p.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// The command line that opens `target` with the given `rerun` executable, bound to
/// [`viewer_bind`] (loopback unless exposed deliberately; a bad `$ADAPTUNE_RERUN_BIND`
/// falls back to loopback, and [`open_in_rerun`] reports it).
pub fn viewer_command(rerun: &Path, target: &ViewerTarget) -> Command {
    viewer_command_bound(rerun, target, viewer_bind().unwrap_or(DEFAULT_VIEWER_BIND))
}

/// [`viewer_command`] with an explicit bind address: `rerun --bind ADDR [FILE]`.
pub fn viewer_command_bound(rerun: &Path, target: &ViewerTarget, bind: IpAddr) -> Command {
    let mut cmd = Command::new(rerun);
    cmd.arg("--bind").arg(bind.to_string());
    if let ViewerTarget::File(file) = target {
        // After `--`, so a file named like a flag is still a file.
        cmd.arg("--").arg(file);
    }
    cmd.stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    cmd
}

/// Starts the viewer in the background. The caller may keep or drop the child (dropping
/// does not stop the viewer).
pub fn open_in_rerun(target: &ViewerTarget) -> Result<Child, ViewerError> {
    if let ViewerTarget::File(file) = target
        && !file.is_file()
    {
        return Err(ViewerError::NoSuchFile(file.clone()));
    }
    let rerun = find_rerun().ok_or_else(|| ViewerError::NotInstalled(install_hint()))?;
    let bind = viewer_bind().map_err(|reason| ViewerError::Spawn {
        program: rerun.display().to_string(),
        reason,
    })?;
    viewer_command_bound(&rerun, target, bind)
        .spawn()
        .map_err(|e| ViewerError::Spawn {
            program: rerun.display().to_string(),
            reason: e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_viewer_opens_a_file_or_listens_on_loopback_only() {
        let rerun = Path::new("/opt/rerun/bin/rerun");
        let loopback = DEFAULT_VIEWER_BIND;
        let cmd = viewer_command_bound(rerun, &ViewerTarget::File("a b.rrd".into()), loopback);
        assert_eq!(cmd.get_program(), "/opt/rerun/bin/rerun");
        let args: Vec<_> = cmd.get_args().collect();
        assert_eq!(args, ["--bind", "127.0.0.1", "--", "a b.rrd"]);
        let cmd = viewer_command_bound(rerun, &ViewerTarget::Listen, loopback);
        let args: Vec<_> = cmd.get_args().collect();
        assert_eq!(args, ["--bind", "127.0.0.1"]);
        let exposed =
            viewer_command_bound(rerun, &ViewerTarget::Listen, "0.0.0.0".parse().unwrap());
        let args: Vec<_> = exposed.get_args().collect();
        assert_eq!(args, ["--bind", "0.0.0.0"]);
        assert!(listen_text(loopback).contains("this machine only"));
        assert!(listen_text("0.0.0.0".parse().unwrap()).contains("every network interface"));
    }

    #[test]
    fn a_missing_recording_is_named_before_looking_for_the_viewer() {
        let err = open_in_rerun(&ViewerTarget::File("/nonexistent/x.rrd".into()))
            .err()
            .map(|e| e.to_string());
        assert_eq!(
            err.as_deref(),
            Some("the recording /nonexistent/x.rrd does not exist")
        );
    }

    #[test]
    fn the_install_hint_names_the_pinned_version() {
        assert!(install_hint().contains("pip install rerun-sdk==0.36.3"));
    }
}
