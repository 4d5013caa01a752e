//! Evaluation errors that name their cause: when a compiled model's dynamics (or the
//! objective's integrand) is not finite at a point, the message names the expression as the
//! file spells its path (`model.dynamics.v`), the first definition that is not finite there
//! (`model.definitions[2] 'q'`); the shooting crate adds the point's time, states and
//! controls by name.

use ascent_shooting::ModelLabels;

use crate::tape::{Tables, Tape};

/// The names a compiled problem gives its expressions, and each definition's own tape (to
/// find the first one that is not finite at a failing point).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExpressionLabels {
    /// Variable and constraint names ([`ModelLabels`]).
    pub model: ModelLabels,
    /// One label per dynamics output, then the integrand's when it shares the tape
    /// (`model.dynamics.v`, `objective.minimize (integrand)`).
    pub dynamics: Vec<String>,
    /// The objective's integrand (`objective.minimize (integrand)`).
    pub integrand: String,
    /// `model.definitions[i] 'name'`, in order.
    pub definitions: Vec<String>,
    /// Definition i alone (one output, point inputs `[t]`, states, controls, parameters).
    pub definition_tapes: Vec<Tape>,
}

/// `{name} = {value}` for the first definition that is not finite at the point, if any.
fn first_non_finite_definition(
    labels: &ExpressionLabels,
    tables: &Tables,
    inputs: [&[f64]; 4],
) -> Option<String> {
    labels
        .definition_tapes
        .iter()
        .zip(&labels.definitions)
        .find_map(|(tape, name)| {
            let mut out = [0.0];
            tape.eval(inputs, tables, &mut out);
            (!out[0].is_finite()).then(|| format!("{name} = {}", out[0]))
        })
}

/// Which dynamics output (or the integrand) is not finite at `(t, x, u, p)` (model units),
/// `outputs` being their values there, and the first definition that is not finite there:
/// `model.dynamics.v = inf (the first definition that is not finite there:
/// model.definitions[0] 'q' = inf)`. `None` when every output is finite.
pub fn explain_non_finite(
    labels: &ExpressionLabels,
    tables: &Tables,
    outputs: &[f64],
    point: (f64, &[f64], &[f64], &[f64]),
) -> Option<String> {
    let (t, x, u, p) = point;
    let i = outputs.iter().position(|v| !v.is_finite())?;
    let name = labels
        .dynamics
        .get(i)
        .map_or_else(|| format!("dynamics output {i}"), Clone::clone);
    let mut message = format!("{name} = {}", outputs[i]);
    if let Some(d) = first_non_finite_definition(labels, tables, [&[t], x, u, p]) {
        message += &format!(" (the first definition that is not finite there: {d})");
    }
    Some(message)
}
