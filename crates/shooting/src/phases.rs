//! Checks of a multi-phase problem's phases ([`Phase`]) against the model's dimensions and
//! the transcription options.

use crate::problem::{FinalTime, Phase, ProblemError, TranscriptionOptions};

/// Checks every phase's intervals, grid, duration and bounds, and the transcription option
/// that phases do not use (`transcription.grid`).
pub(crate) fn validate(
    phases: &[Phase],
    final_time: &FinalTime,
    (nx, nu, npath): (usize, usize, usize),
    options: &TranscriptionOptions,
) -> Result<(), ProblemError> {
    let (lower, upper) = match *final_time {
        FinalTime::Fixed(t) => (t, t),
        FinalTime::Free { lower, upper, .. } => (lower, upper),
    };
    if lower.is_nan() || lower < 0.0 || upper.is_nan() || upper < lower {
        return Err(ProblemError::new(
            "final_time",
            format!(
                "bounds [{lower}, {upper}] of the last phase's end must satisfy 0 <= lower <= upper"
            ),
        ));
    }
    if !options.grid.is_empty() {
        return Err(ProblemError::new(
            "transcription.grid",
            "is not used with phases; give each phase its intervals and grid (phases[j].grid)",
        ));
    }
    for (j, phase) in phases.iter().enumerate() {
        let field = |name: &str| format!("phases[{j}].{name}");
        if phase.intervals == 0 {
            return Err(ProblemError::new(field("intervals"), "must be at least 1"));
        }
        crate::problem::validate_grid(
            &field("grid"),
            &phase.grid,
            phase.intervals,
            &field("intervals"),
        )?;
        match phase.duration {
            FinalTime::Fixed(d) => {
                if !(d.is_finite() && d > 0.0) {
                    return Err(ProblemError::new(
                        field("duration"),
                        format!("fixed duration {d} must be finite and > 0"),
                    ));
                }
            }
            FinalTime::Free {
                lower,
                upper,
                guess,
            } => {
                if lower.is_nan() || lower < 0.0 || upper.is_nan() || upper < lower {
                    return Err(ProblemError::new(
                        field("duration"),
                        format!("bounds [{lower}, {upper}] must satisfy 0 <= lower <= upper"),
                    ));
                }
                if !(guess > 0.0 && guess >= lower && guess <= upper && guess.is_finite()) {
                    return Err(ProblemError::new(
                        field("duration.guess"),
                        format!("= {guess} must be finite, > 0 and within [{lower}, {upper}]"),
                    ));
                }
            }
        }
        for (name, b, n) in [
            ("start_state", &phase.start_state, nx),
            ("end_state", &phase.end_state, nx),
            ("state", &phase.state, nx),
            ("control", &phase.control, nu),
            ("path", &phase.path, npath),
        ] {
            if b.lower.len() != n || b.upper.len() != n {
                return Err(ProblemError::new(
                    field(name),
                    format!(
                        "has {} lower and {} upper bounds, expected {n}",
                        b.lower.len(),
                        b.upper.len()
                    ),
                ));
            }
            if let Some(i) = (0..n)
                .find(|&i| b.lower[i].is_nan() || b.upper[i].is_nan() || b.lower[i] > b.upper[i])
            {
                return Err(ProblemError::new(
                    format!("{}[{i}]", field(name)),
                    format!(
                        "lower bound {} exceeds upper bound {} (or is NaN)",
                        b.lower[i], b.upper[i]
                    ),
                ));
            }
        }
        if let (true, Some(method)) = (options.path_at_substeps, phase.integrator) {
            if method != options.integrator {
                return Err(ProblemError::new(
                    field("integrator"),
                    format!(
                        "is {method:?} but path_at_substeps needs every phase on the \
                         transcription's integrator ({:?}: its step ends are the sub-step \
                         points); remove the phase's integrator or set path_at_substeps to \
                         false",
                        options.integrator
                    ),
                ));
            }
        }
        if phase.linked.len() != nx {
            return Err(ProblemError::new(
                field("linked"),
                format!(
                    "has {} entries, expected one per state ({nx})",
                    phase.linked.len()
                ),
            ));
        }
    }
    Ok(())
}
