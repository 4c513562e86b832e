//! The paper's three experiments: the shipped scenario files and the published tables.

/// Rows of a paper table, in order.
pub const ROWS: [&str; 4] = ["M1", "M2", "q1", "q2"];

/// One of the paper's E_IAE tables (SPEC §7): `values[row][algorithm]`, rows as [`ROWS`],
/// algorithms novel / gradient / LS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable {
    pub number: u8,
    pub title: &'static str,
    /// What differs between the paper's experiment and this reproduction.
    pub note: &'static str,
    pub values: [[f64; 3]; 4],
}

pub const TABLE3: PaperTable = PaperTable {
    number: 3,
    title: "Table 3: no disturbance",
    note: "the paper's Table 3 used a non-SR demand it does not give; this run uses the SR demand without disturbance",
    values: [
        [0.1262, 0.7178, 2.0889],
        [0.0132, 0.1270, 0.5800],
        [0.0021, 0.0417, 0.0680],
        [4.7175e-4, 0.0231, 0.0205],
    ],
};

pub const TABLE4: PaperTable = PaperTable {
    number: 4,
    title: "Table 4: SR demand with disturbance",
    note: "noise draw, W(0) and the LS settings are the project's choices (SPEC §7)",
    values: [
        [0.1457, 0.6120, 0.4844],
        [0.0292, 0.2394, 0.4290],
        [9.2315e-4, 0.0271, 0.0378],
        [5.2279e-4, 0.0185, 0.0150],
    ],
};

pub const TABLE5: PaperTable = PaperTable {
    number: 5,
    title: "Table 5: successive filtered steps with disturbance",
    note: "the paper gives no step levels; these are the project's (SPEC §7)",
    values: [
        [0.1417, 0.9398, 6.1916],
        [0.0188, 0.1674, 2.4887],
        [0.0025, 0.0412, 0.0771],
        [8.6191e-4, 0.0242, 0.0563],
    ],
};

/// The published table with this number.
pub fn table(number: u8) -> Option<&'static PaperTable> {
    match number {
        3 => Some(&TABLE3),
        4 => Some(&TABLE4),
        5 => Some(&TABLE5),
        _ => None,
    }
}

/// The shipped scenario files, by the name the CLI accepts.
pub const BUILTIN_SCENARIOS: [(&str, &str); 3] = [
    ("table3", include_str!("../../assets/scenarios/table3.toml")),
    ("table4", include_str!("../../assets/scenarios/table4.toml")),
    ("table5", include_str!("../../assets/scenarios/table5.toml")),
];

/// The text of a shipped scenario, e.g. `builtin("table4")`.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN_SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}
