//! One look for every figure of the project (the energy-state plots, the comparison's
//! figures, `ascent solve --plots`): a colour per meaning, the same in every figure, the
//! number format of linear axes' tick labels, and the one way the envelope boundary is
//! drawn.

use plotters::style::RGBColor;

use crate::envelope::{contour_segments, EnvelopeGrid};

/// The energy-state path (with its zooms), and a result's dense re-integration.
pub const PATH_BLUE: RGBColor = RGBColor(31, 119, 180);
/// The full-dynamic (multiple-shooting) solution.
pub const FULL_SOLUTION_BLACK: RGBColor = RGBColor(0, 0, 0);
/// The full-dynamic solution on a refined mesh (mesh refinement to a tolerance).
pub const REFINED_SOLUTION_PINK: RGBColor = RGBColor(227, 119, 194);
/// The flight envelope's boundary.
pub const ENVELOPE_RED: RGBColor = RGBColor(214, 39, 40);
/// Lines of constant energy height E = h + V^2 / (2 g0).
pub const CONSTANT_ENERGY_GREY: RGBColor = RGBColor(150, 150, 150);
/// Initial and final conditions.
pub const CONDITIONS_GREEN: RGBColor = RGBColor(44, 160, 44);
/// A result's node values (the NLP's variables) as dots.
pub const NODES_ORANGE: RGBColor = RGBColor(255, 127, 14);
/// Contour lines of a field (dE/dW_f, E-dot), one shade per level.
pub const CONTOUR_SHADES: [RGBColor; 4] = [
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
];

/// A tick label of a linear axis: up to six significant digits without trailing zeros,
/// thousands separated by commas from 10,000 on (`200,000`, `0.25`, `-3.5`), scientific
/// from 1e7 on and below 1e-3 (`1.5e-4`), and `0` for zero (never `-0.0` or `200000.0`).
/// Values within 1e-12 of zero are zero (the axis' rounding noise at the zero tick).
pub fn tick_label(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let a = v.abs();
    if a < 1e-12 {
        return "0".into();
    }
    if !(1e-3..1e7).contains(&a) {
        let s = format!("{v:.2e}");
        let (mantissa, exponent) = s.split_once('e').expect("scientific format");
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (5 - a.log10().floor() as i32).clamp(0, 8) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        return "0".into();
    }
    if a < 1e4 {
        return s;
    }
    let (sign, digits) = s.strip_prefix('-').map_or(("", s.as_str()), |d| ("-", d));
    let (whole, fraction) = digits.split_once('.').map_or((digits, ""), |(w, f)| (w, f));
    let mut grouped = String::new();
    for (i, c) in whole.chars().enumerate() {
        if i > 0 && (whole.len() - i) % 3 == 0 {
            grouped.push(',');
        }
        grouped.push(c);
    }
    if fraction.is_empty() {
        format!("{sign}{grouped}")
    } else {
        format!("{sign}{grouped}.{fraction}")
    }
}

/// The envelope boundary as line segments in (V ft/s, h ft): the zero contour of the best
/// E-dot (ft/s), with the cells where no equilibrium exists counted as outside (E-dot taken
/// as -1 ft/s there). Every figure draws the envelope with this.
pub fn envelope_boundary(envelope: &EnvelopeGrid) -> Vec<((f64, f64), (f64, f64))> {
    let rate = envelope.field(|c| Some(c.max_energy_rate_ft_per_s.unwrap_or(-1.0)));
    contour_segments(
        &envelope.velocities_ft_per_s,
        &envelope.altitudes_ft,
        &rate,
        0.0,
    )
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_read_as_a_report_prints_numbers() {
        for (v, text) in [
            (200_000.0, "200,000"),
            (25_000.0, "25,000"),
            (1_234_567.5, "1,234,568"),
            (-150_000.0, "-150,000"),
            (5_000.0, "5000"),
            (0.0, "0"),
            (-0.0, "0"),
            (-1e-17, "0"),
            (0.30000000000000004, "0.3"),
            (0.25, "0.25"),
            (-3.5, "-3.5"),
            (1.5e-4, "1.5e-4"),
            (2e7, "2e7"),
            (12.0, "12"),
        ] {
            assert_eq!(tick_label(v), text, "{v}");
        }
    }
}
