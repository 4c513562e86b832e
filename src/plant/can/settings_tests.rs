//! Tests for `settings.rs`: validation names the field and range; conversions round-trip.

use super::*;

fn joint() -> JointFile {
    example_bert2("vcan0").joints[1].clone()
}

fn field_of(file: &CanFile) -> String {
    file.validate::<2>().unwrap_err().field
}

#[test]
fn the_example_validates() {
    let s = example_bert2("vcan0").validate::<2>().unwrap();
    assert_eq!(s.bus.sync_period_secs, 1e-3);
    assert_eq!(s.bus.watchdog_cycles, 3);
    assert_eq!(s.joints[0].profile, Profile::Epos2);
    assert_eq!(s.bus.heartbeat_timeout_cycles(), 150);
}

#[test]
fn errors_name_the_field_and_range() {
    let mut f = example_bert2("vcan0");
    f.joints[1].gear_ratio = 0.0;
    let e = f.validate::<2>().unwrap_err();
    assert_eq!(e.field, "can.joints[1].gear_ratio");
    assert!(e.to_string().contains("[0.01, 10000]"), "{e}");

    let mut f = example_bert2("vcan0");
    f.joints[0].direction = 0;
    assert_eq!(field_of(&f), "can.joints[0].direction");

    let mut f = example_bert2("vcan0");
    f.joints[1].node_id = 1;
    assert_eq!(field_of(&f), "can.joints[1].node_id");

    let mut f = example_bert2("vcan0");
    f.joints[0].node_id = 127;
    assert_eq!(field_of(&f), "can.joints[0].node_id");

    let mut f = example_bert2("vcan0");
    f.bus.tpdo_deadline_ms = 2.0;
    let e = f.validate::<2>().unwrap_err();
    assert_eq!(e.field, "can.bus.tpdo_deadline_ms");
    assert!(e.message.contains("SYNC period"), "{e}");

    let mut f = example_bert2("vcan0");
    f.bus.heartbeat_timeout_ms = 20;
    assert_eq!(field_of(&f), "can.bus.heartbeat_timeout_ms");

    let mut f = example_bert2("vcan0");
    f.joints[1].rated_torque_nm = None;
    assert_eq!(field_of(&f), "can.joints[1].rated_torque_nm");

    let mut f = example_bert2("vcan0");
    f.joints[0].max_current_a = 40.0;
    assert_eq!(field_of(&f), "can.joints[0].max_current_a");

    let f = CanFile {
        joints: vec![joint()],
        ..example_bert2("vcan0")
    };
    assert_eq!(field_of(&f), "can.joints");
}

#[test]
fn unknown_fields_are_refused() {
    let text = "[bus]\ninterface = \"vcan0\"\nbaud = 1\n[[joints]]\n";
    let e = toml::from_str::<CanFile>(text).unwrap_err();
    assert!(e.to_string().contains("baud"), "{e}");
}

#[test]
fn counts_and_radians_round_trip_within_one_count() {
    for (dir, zero) in [(1, 0), (-1, 12345), (1, -777)] {
        let mut j = joint();
        j.direction = dir;
        j.zero_offset_counts = Some(zero);
        let j = j.validate(0).unwrap();
        for q_deg in [-90.0, -20.0, 0.0, 0.001, 24.0, 135.0] {
            let q: f64 = f64::to_radians(q_deg);
            let c = j.counts(q);
            let back = j.q_rad(c);
            assert!((back - q).abs() <= j.rad_per_count() + 1e-12, "{q} {back}");
        }
    }
    // 2048 counts per motor turn at 160:1 is 327680 counts per joint turn.
    let j = joint().validate(0).unwrap();
    assert_eq!(j.counts(std::f64::consts::TAU), 327_680);
}

#[test]
fn zero_offset_in_degrees_is_the_angle_at_count_zero() {
    let mut j = joint();
    j.zero_offset_counts = None;
    j.zero_offset_deg = Some(30.0);
    let j = j.validate(0).unwrap();
    assert!((j.q_rad(0) - 30f64.to_radians()).abs() < 1e-12);
}

#[test]
fn commands_follow_the_profile_and_never_exceed_the_limit() {
    let file = example_bert2("vcan0");
    let s = file.validate::<2>().unwrap();
    let (epos2, epos4) = (s.joints[0], s.joints[1]);
    // 4.832 N·m at the joint = 0.0302 N·m at the motor = 1 A = 1000 mA.
    assert_eq!(epos2.command(4.832), (1000, false));
    // 0.0302 / 0.128 = 235.9 per mille.
    assert_eq!(epos4.command(4.832), (236, false));
    assert_eq!(epos2.max_command(), 10_000);
    assert_eq!(epos4.max_command(), 2359);
    for j in [epos2, epos4] {
        for tau in [1e3, -1e3, f64::INFINITY, f64::NAN] {
            let (c, clamped) = j.command(tau);
            assert!(clamped);
            assert!(c.unsigned_abs() <= j.max_command().unsigned_abs());
        }
        let (c, _) = j.command(-7.5);
        assert!(
            (j.tau_nm(c) + 7.5).abs() < j.tau_nm(1).abs(),
            "{}",
            j.tau_nm(c)
        );
    }
}

const SCENARIO_WITH_CAN: &str = r#"
[can.bus]
interface = "vcan0"

[[can.joints]]
node_id = 1
profile = "epos2"
gear_ratio = 160.0
torque_constant_nm_per_a = 0.0302
max_current_a = 10.0

[[can.joints]]
node_id = 2
profile = "epos4"
gear_ratio = 160.0
direction = -1
zero_offset_deg = 10.0
torque_constant_nm_per_a = 0.0302
rated_torque_nm = 0.128
max_current_a = 10.0
"#;

#[test]
fn a_scenario_file_carries_a_can_section() {
    let file = crate::config::parse_file(SCENARIO_WITH_CAN, "test").unwrap();
    let can = file.can.as_ref().unwrap().validate::<2>().unwrap();
    assert_eq!(can.bus.interface, "vcan0");
    assert_eq!(can.joints[0].counts_per_rev, 2048);
    assert_eq!(can.joints[1].direction, -1.0);
    // The rest of the scenario is unaffected.
    assert!(file.validate::<2>("test").is_ok());
    let e = crate::config::parse_file("[can.bus]\nbitrate = 5\n", "t").unwrap_err();
    assert_eq!(e.field(), Some("can.bus.bitrate"), "{e}");
    assert!(e.to_string().contains("bitrate"), "{e}");
}

#[test]
fn the_shipped_vcan_preset_is_the_example() {
    let text = include_str!("../../../assets/can/bert2-vcan.toml");
    let file = crate::config::parse_file(text, "bert2-vcan.toml").unwrap();
    let from_file = file.can.unwrap().validate::<2>().unwrap();
    assert_eq!(from_file, example_bert2("vcan0").validate::<2>().unwrap());
}
