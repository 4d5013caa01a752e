//! Display units: a state or control shown on the plots in another unit than the one the
//! model, the solver and the result file use (`"unit": "rad", "display_unit": "deg"`).

use crate::error::InputError;

/// The conversions a display unit may ask for: (model unit, display unit, factor), the
/// displayed value being factor x the model value.
pub const DISPLAY_CONVERSIONS: [(&str, &str, f64); 12] = [
    ("rad", "deg", 180.0 / std::f64::consts::PI),
    ("rad/s", "deg/s", 180.0 / std::f64::consts::PI),
    ("deg", "rad", std::f64::consts::PI / 180.0),
    ("ft", "kft", 1e-3),
    ("ft", "nmi", 0.3048 / 1852.0), // international nautical mile, 1852 m; 1 ft = 0.3048 m
    ("ft/s", "kft/s", 1e-3),
    ("m", "km", 1e-3),
    ("m/s", "km/s", 1e-3),
    ("lb", "klb", 1e-3),
    ("kg", "t", 1e-3),
    ("s", "min", 1.0 / 60.0),
    ("s", "h", 1.0 / 3600.0),
];

/// The unit's symbol: `unit` up to its first space ("rad (bank angle)" -> "rad").
fn symbol(unit: &str) -> &str {
    unit.split_whitespace().next().unwrap_or("")
}

/// The factor that turns a value in `unit` into `display_unit` (1 when they are the same
/// symbol), or `None` when the project does not know that conversion.
pub fn display_factor(unit: &str, display_unit: &str) -> Option<f64> {
    let (from, to) = (symbol(unit), symbol(display_unit));
    if from == to {
        return Some(1.0);
    }
    DISPLAY_CONVERSIONS
        .iter()
        .find(|(a, b, _)| *a == from && *b == to)
        .map(|(_, _, f)| *f)
}

/// Checks a `display_unit` of the variable at `field` (e.g. `model.states[2]`).
pub(crate) fn check_display_unit(
    field: &str,
    unit: &str,
    display_unit: Option<&str>,
) -> Result<(), InputError> {
    let Some(display) = display_unit else {
        return Ok(());
    };
    if display_factor(unit, display).is_some() {
        return Ok(());
    }
    let known: Vec<String> = DISPLAY_CONVERSIONS
        .iter()
        .filter(|(a, _, _)| *a == symbol(unit))
        .map(|(_, b, _)| format!("'{b}'"))
        .collect();
    Err(InputError::new(
        format!("{field}.display_unit"),
        if known.is_empty() {
            format!(
                "cannot show '{unit}' in '{display}': no display unit is known for '{}'; remove display_unit (docs/problem-format.md lists the conversions)",
                symbol(unit)
            )
        } else {
            format!(
                "cannot show '{unit}' in '{display}'; '{}' can be shown in {} (docs/problem-format.md)",
                symbol(unit),
                known.join(", ")
            )
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_convert_known_values() {
        // a right angle is 90 deg; one nautical mile is 6076.115 ft
        assert!(
            (display_factor("rad", "deg").unwrap() * std::f64::consts::FRAC_PI_2 - 90.0).abs()
                < 1e-12
        );
        assert!(
            (display_factor("rad (bank angle)", "deg").unwrap() - 57.295_779_513_082_32).abs()
                < 1e-12
        );
        assert!((1.0 / display_factor("ft", "nmi").unwrap() - 6_076.115_485_564_304).abs() < 1e-9);
        assert_eq!(display_factor("ft", "ft"), Some(1.0));
        assert_eq!(display_factor("ft", "deg"), None);
    }

    #[test]
    fn an_unknown_conversion_names_the_field_and_the_choices() {
        let e = check_display_unit("model.states[2]", "rad", Some("grad")).unwrap_err();
        assert_eq!(e.path, "model.states[2].display_unit");
        assert!(
            e.message.contains("'rad' can be shown in 'deg'"),
            "{}",
            e.message
        );
        let e = check_display_unit("model.controls[0]", "N", Some("kN")).unwrap_err();
        assert!(
            e.message.contains("no display unit is known for 'N'"),
            "{}",
            e.message
        );
        assert!(check_display_unit("model.states[0]", "rad", None).is_ok());
    }
}
