//! Parameter file loading and validation.

use ascent_vehicle::{VehicleError, VehicleParameters};

#[test]
fn parameter_file_equals_the_defaults() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../problems/vehicles/generic-hypersonic.json"
    );
    let p = VehicleParameters::from_json_file(path).unwrap();
    assert_eq!(p, VehicleParameters::default());
    VehicleParameters::default().validate().unwrap();
}

#[test]
fn missing_fields_take_defaults_and_unknown_fields_are_rejected() {
    let p = VehicleParameters::from_json_str(r#"{"width_ft": 50.0}"#).unwrap();
    assert_eq!(p.width_ft, 50.0);
    assert_eq!(p.length_ft, 150.0);
    let err = VehicleParameters::from_json_str(r#"{"wdth_ft": 50.0}"#).unwrap_err();
    assert!(err.to_string().contains("wdth_ft"), "{err}");
}

#[test]
fn invalid_values_name_the_field() {
    for (json, field) in [
        (r#"{"width_ft": -3.0}"#, "width_ft"),
        (r#"{"diffuser_area_ratio": 1.5}"#, "diffuser_area_ratio"),
        (r#"{"alpha_min_rad": -0.5}"#, "alpha_min_rad"),
        (
            r#"{"forebody_length_ft": 100.0, "engine_length_ft": 60.0}"#,
            "forebody_length_ft",
        ),
        (
            r#"{"min_combustor_exit_mach": 1.0}"#,
            "min_combustor_exit_mach",
        ),
    ] {
        match VehicleParameters::from_json_str(json) {
            Err(VehicleError::InvalidParameter { field: f, .. }) => assert_eq!(f, field, "{json}"),
            other => panic!("{json}: expected an error naming {field}, got {other:?}"),
        }
    }
}
