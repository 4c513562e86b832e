//! The shipped example `[can]` section: the BERT II bench as the project rehearses it.

use super::settings::{BusFile, CanFile, JointFile, Profile};

/// The BERT II bench as the project rehearses it: node 1 (shoulder) an EPOS2 in current
/// mode, node 2 (elbow) an EPOS4 in CST; 512-cpr encoders, 160:1 gears, EC motors with
/// kt = 30.2 mN·m/A. Gear ratios and torque constants are not in the paper; these are
/// examples to replace with the real ones.
pub fn example_bert2(interface: &str) -> CanFile {
    let joint = |node_id, profile| JointFile {
        node_id,
        profile,
        counts_per_rev: 2048,
        gear_ratio: 160.0,
        direction: 1,
        zero_offset_counts: Some(0),
        zero_offset_deg: None,
        torque_constant_nm_per_a: 0.0302,
        rated_torque_nm: Some(0.128),
        rated_current_a: None,
        max_current_a: 10.0,
    };
    CanFile {
        bus: BusFile {
            interface: interface.to_string(),
            ..BusFile::default()
        },
        joints: vec![joint(1, Profile::Epos2), joint(2, Profile::Epos4)],
        twin_horizon_s: None,
        twin_masses: crate::scenario::twin_settings::TwinMasses::Nominal,
    }
}
