//! The simulated arm's effects that make it behave as a CAN bus's drives do
//! ([`with_bus_effects`]): one period of transport delay (the drives take a synchronous
//! RPDO's torque at the next SYNC), each drive's torque unit at the joint, its encoder's
//! counts per joint revolution and the master's filtered velocity. A run on the simulated
//! arm with them matches one on the virtual CAN arm in its aggregates
//! (tests/can_end_to_end.rs); the sweeps and the tuner can use them to tune for the bus.

use super::settings::CanSettings;
use crate::scenario::ArmEffects;

/// `effects` (the arm's own: friction, inertia, torque scale, lag) with the bus's delay,
/// torque units, encoders and velocity filter in place of the scenario's. A delay beyond
/// the bus's one period is kept.
pub fn with_bus_effects<const N: usize>(
    effects: &ArmEffects<N>,
    settings: &CanSettings<N>,
) -> ArmEffects<N> {
    let mut out = *effects;
    out.drive.delay_periods = effects.drive.delay_periods.max(1);
    for (i, joint) in settings.joints.iter().enumerate() {
        out.drive.torque_quantum_nm[i] = joint.tau_nm(1).abs();
        // Whole counts per joint revolution (the gear ratio may be fractional).
        out.sensor.counts_per_rev[i] =
            (f64::from(joint.counts_per_rev) * joint.gear_ratio).round() as u32;
    }
    out.sensor.velocity_cutoff_hz = Some(settings.bus.velocity_cutoff_hz);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::can::settings::example_bert2;

    #[test]
    fn the_bert2_example_gives_one_period_its_units_and_its_encoders() {
        let settings = example_bert2("mem").validate::<2>().unwrap();
        let e = with_bus_effects(&ArmEffects::<2>::IDEAL, &settings);
        assert_eq!(e.drive.delay_periods, 1);
        // EPOS2: 1 mA × 0.0302 N·m/A × 160; EPOS4: 1 ‰ of 0.128 N·m × 160.
        assert!((e.drive.torque_quantum_nm[0] - 1e-3 * 0.0302 * 160.0).abs() < 1e-12);
        assert!((e.drive.torque_quantum_nm[1] - 1e-3 * 0.128 * 160.0).abs() < 1e-12);
        assert_eq!(e.sensor.counts_per_rev, [2048 * 160; 2]);
        assert_eq!(e.sensor.velocity_cutoff_hz, Some(100.0));
        let mut two = ArmEffects::<2>::IDEAL;
        two.drive.delay_periods = 2;
        assert_eq!(with_bus_effects(&two, &settings).drive.delay_periods, 2);
    }
}
