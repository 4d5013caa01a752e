//! `summary.csv`: one row per case.

use serde_json::Value;

use crate::case_solve::CaseOutcome;
use crate::plan::SweepPlan;

/// CSV field: quoted when it holds a comma, quote or line break.
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

fn number(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// The summary of `outcomes` (rows in the order given): case, one column per override
/// pointer (the value as JSON), status, converged, iterations, total_iterations, objective
/// (problem units), final_time (problem time unit), warm_start, retried, first_status,
/// wall_seconds (s), message.
pub fn summary_csv(plan: &SweepPlan, outcomes: &[CaseOutcome]) -> String {
    let mut pointers: Vec<&String> = plan.cases.iter().flat_map(|c| c.overrides.keys()).collect();
    pointers.sort();
    pointers.dedup();
    let mut header = vec!["case".to_string()];
    header.extend(pointers.iter().map(|p| field(p)));
    header.extend(
        [
            "status",
            "converged",
            "iterations",
            "total_iterations",
            "objective",
            "final_time",
            "warm_start",
            "retried",
            "first_status",
            "wall_seconds",
            "message",
        ]
        .map(String::from),
    );
    let mut out = header.join(",");
    out.push('\n');
    for o in outcomes {
        let case = &plan.cases[o.case];
        let mut row = vec![field(&o.name)];
        row.extend(pointers.iter().map(|p| {
            field(
                &case
                    .overrides
                    .get(*p)
                    .map_or(String::new(), Value::to_string),
            )
        }));
        row.extend([
            field(&o.status),
            o.converged.to_string(),
            o.iterations.to_string(),
            o.total_iterations.to_string(),
            number(o.objective),
            number(o.final_time),
            field(o.warm_start.as_deref().unwrap_or("")),
            o.retried.to_string(),
            field(o.first_status.as_deref().unwrap_or("")),
            format!("{:.3}", o.wall_seconds),
            field(&o.message),
        ]);
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}
