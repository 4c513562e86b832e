//! `identify --plot FILE`: the recorded against the fitted torque per joint, and the
//! validation's q against the recording, drawn as a PNG.

use crate::identify::Identified;
use crate::recorded::Recorded;
use std::path::Path;

pub fn write_png(_path: &Path, _rec: &Recorded<2>, _ident: &Identified) -> anyhow::Result<()> {
    anyhow::bail!("TODO plot")
}
