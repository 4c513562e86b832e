//! `adaptune virtual-drive` as a user runs it on a host without the interface: a clear
//! error naming the interface and a non-zero exit; bad flags are refused.

use std::process::Command;

fn adaptune(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn virtual_drive_on_a_missing_interface_names_it() {
    let out = adaptune(&["virtual-drive", "--iface", "nocan7", "--duration-s", "0.1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("CAN interface nocan7: open failed"),
        "{stderr}"
    );
    assert!(stderr.contains("type vcan"), "{stderr}");
}

#[test]
fn virtual_drive_refuses_bad_fault_flags_and_presets_without_can() {
    let out = adaptune(&["virtual-drive", "--drop-tpdo", "1.5"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("--drop-tpdo 1.5 must be in [0, 1]"),
        "{stderr}"
    );
    let out = adaptune(&["virtual-drive", "--preset", "table4"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("table4 has no [can] section"), "{stderr}");
    let out = adaptune(&["virtual-drive", "--reject-sdo-write", "zz"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a hex u16"));
}

/// `adaptune run --plant can` refuses clearly what it cannot do, before touching a bus.
#[test]
fn run_on_the_can_plant_names_what_is_missing() {
    let preset = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/can/bert2-vcan.toml");
    let cases: [(&[&str], &str); 4] = [
        (
            &["run", "--plant", "can", "--scenario", "table4"],
            "has no [can] section",
        ),
        (
            &["run", "--plant", "can", "--preset", preset, "--algo", "all"],
            "one at a time",
        ),
        (
            &[
                "run",
                "--plant",
                "can",
                "--preset",
                preset,
                "--rate-hz",
                "500",
            ],
            "does not match the CAN SYNC rate",
        ),
        // This host's kernel has no CAN: the interface cannot be opened (in the VM it can).
        (
            &[
                "run",
                "--plant",
                "can",
                "--preset",
                preset,
                "--iface",
                "nosuchcan0",
            ],
            "cannot open the CAN interface nosuchcan0",
        ),
    ];
    for (args, needle) in cases {
        let out = adaptune(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
