//! The paper's reported values (validation/reference/paper-reported-results.json, embedded at
//! compile time so results do not depend on the working directory).

use serde::Deserialize;

/// The JSON text of validation/reference/paper-reported-results.json.
pub const PAPER_RESULTS_JSON: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../validation/reference/paper-reported-results.json"
));

#[derive(Deserialize)]
struct Root {
    results: Results,
    table1_state_ranges: Table1,
    table2_characteristic_times: Table,
    table3_minimum_characteristic_times: Table,
}
#[derive(Deserialize)]
struct Results {
    min_fuel: Methods,
    min_time: Methods,
}
#[derive(Deserialize)]
struct Methods {
    energy_state: Outcome,
    nlp: Outcome,
}
#[derive(Deserialize)]
struct Outcome {
    fuel_burned: f64,
    time: f64,
}
#[derive(Deserialize)]
struct Range {
    min: f64,
    max: f64,
}
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct Table1 {
    E: Range,
    h: Range,
    gamma: Range,
    W: Range,
}
#[derive(Deserialize)]
struct Table {
    rows: Vec<Vec<f64>>,
}

/// One row of the paper's Table 2 (times in s, alpha in rad).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PaperTimeRow {
    pub point: usize,
    pub altitude_ft: f64,
    pub velocity_ft_per_s: f64,
    pub t_energy_s: f64,
    pub t_altitude_s: f64,
    pub t_flight_path_angle_s: f64,
    pub t_weight_s: f64,
    /// The row's angle of attack (rad); `NaN` for Table 3 (minima).
    pub alpha_rad: f64,
}

/// The paper's values used by this crate.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperData {
    /// Table 1: (min, max) of E (ft), h (ft), gamma (rad), W (lb).
    pub ranges: [(f64, f64); 4],
    pub table2: Vec<PaperTimeRow>,
    pub table3: Vec<PaperTimeRow>,
    /// Energy-state (fuel lb, time s) for minimum fuel and minimum time.
    pub energy_state_min_fuel: (f64, f64),
    pub energy_state_min_time: (f64, f64),
    /// Full-dynamic (NLP) (fuel lb, time s).
    pub nlp_min_fuel: (f64, f64),
    pub nlp_min_time: (f64, f64),
}

fn rows(t: &Table, with_alpha: bool) -> Vec<PaperTimeRow> {
    t.rows
        .iter()
        .map(|r| PaperTimeRow {
            point: r[0] as usize,
            altitude_ft: r[1],
            velocity_ft_per_s: r[2],
            t_energy_s: r[3],
            t_altitude_s: r[4],
            t_flight_path_angle_s: r[5],
            t_weight_s: r[6],
            alpha_rad: if with_alpha { r[7] } else { f64::NAN },
        })
        .collect()
}

/// Parses the embedded paper data (the file is part of the repository; a parse failure is a
/// build-time data error, reported with the file name).
pub fn paper_data() -> PaperData {
    let root: Root = serde_json::from_str(PAPER_RESULTS_JSON)
        .expect("validation/reference/paper-reported-results.json is valid");
    let r = &root.table1_state_ranges;
    let pair = |o: &Outcome| (o.fuel_burned, o.time);
    PaperData {
        ranges: [
            (r.E.min, r.E.max),
            (r.h.min, r.h.max),
            (r.gamma.min, r.gamma.max),
            (r.W.min, r.W.max),
        ],
        table2: rows(&root.table2_characteristic_times, true),
        table3: rows(&root.table3_minimum_characteristic_times, false),
        energy_state_min_fuel: pair(&root.results.min_fuel.energy_state),
        energy_state_min_time: pair(&root.results.min_time.energy_state),
        nlp_min_fuel: pair(&root.results.min_fuel.nlp),
        nlp_min_time: pair(&root.results.min_time.nlp),
    }
}
