//! "Open in Rerun": start the viewer on a recording, or as a live target, when the `rerun`
//! command is installed; otherwise say how to install it.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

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

/// The command line that opens `target` with the given `rerun` executable.
pub fn viewer_command(rerun: &Path, target: &ViewerTarget) -> Command {
    let mut cmd = Command::new(rerun);
    if let ViewerTarget::File(file) = target {
        cmd.arg(file);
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
    viewer_command(&rerun, target)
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
    fn the_viewer_opens_a_file_or_listens() {
        let rerun = Path::new("/opt/rerun/bin/rerun");
        let cmd = viewer_command(rerun, &ViewerTarget::File("a b.rrd".into()));
        assert_eq!(cmd.get_program(), "/opt/rerun/bin/rerun");
        let args: Vec<_> = cmd.get_args().collect();
        assert_eq!(args, ["a b.rrd"]);
        let cmd = viewer_command(rerun, &ViewerTarget::Listen);
        assert_eq!(cmd.get_args().count(), 0);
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
