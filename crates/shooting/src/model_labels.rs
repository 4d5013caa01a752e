//! Names of a model's variables and functions for messages: an evaluation that fails says
//! which expression, where and at which values.

/// What a model calls its variables and constraint outputs ([`OcpModel::labels`]); a model
/// without labels is described by indices (`x[0]`, `u[1]`, `path constraint 2`).
///
/// [`OcpModel::labels`]: crate::OcpModel::labels
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelLabels {
    /// State names, in order.
    pub states: Vec<String>,
    /// Control names, in order.
    pub controls: Vec<String>,
    /// Static parameter names, in order.
    pub parameters: Vec<String>,
    /// One label per path constraint output (e.g. `path_constraints[0] 'q'`).
    pub path: Vec<String>,
    /// One label per boundary constraint output.
    pub boundary: Vec<String>,
    /// The objective's endpoint (Mayer) part (e.g. `objective.maximize`).
    pub objective: String,
}

fn named(labels: Option<&[String]>, prefix: &str, values: &[f64]) -> String {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| match labels.and_then(|l| l.get(i)) {
            Some(name) => format!("{name} = {v}"),
            None => format!("{prefix}[{i}] = {v}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// `t = 0.5, h = 1, v = 0; controls u = 2; parameters c = 3`: a point of the model in its
/// own units, by name (by index without labels). States beyond the model's (the running
/// cost's quadrature) are called `integral`.
pub fn describe_point(
    labels: Option<&ModelLabels>,
    t: f64,
    x: &[f64],
    u: &[f64],
    p: &[f64],
) -> String {
    let states = labels.map(|l| l.states.as_slice());
    let nx = states.map_or(x.len(), |s| s.len().min(x.len()));
    let mut text = format!("t = {t}");
    if !x.is_empty() {
        text += &format!(", {}", named(states, "x", &x[..nx]));
        for v in &x[nx..] {
            text += &format!(", integral = {v}");
        }
    }
    if !u.is_empty() {
        text += &format!(
            "; controls {}",
            named(labels.map(|l| l.controls.as_slice()), "u", u)
        );
    }
    if !p.is_empty() {
        text += &format!(
            "; parameters {}",
            named(labels.map(|l| l.parameters.as_slice()), "p", p)
        );
    }
    text
}

/// The label of output `i` of a list (`path` or `boundary`), or `{kind} {i}` without one.
pub(crate) fn output_label(labels: Option<&[String]>, kind: &str, i: usize) -> String {
    labels
        .and_then(|l| l.get(i))
        .cloned()
        .unwrap_or_else(|| format!("{kind} {i}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_described_by_name_or_by_index() {
        let labels = ModelLabels {
            states: vec!["h".into(), "v".into()],
            controls: vec!["u".into()],
            ..Default::default()
        };
        assert_eq!(
            describe_point(Some(&labels), 0.5, &[1.0, 0.0, 3.0], &[2.0], &[]),
            "t = 0.5, h = 1, v = 0, integral = 3; controls u = 2"
        );
        assert_eq!(
            describe_point(None, 0.0, &[1.5], &[], &[4.0]),
            "t = 0, x[0] = 1.5; parameters p[0] = 4"
        );
        assert_eq!(
            output_label(None, "path constraint", 2),
            "path constraint 2"
        );
    }
}
