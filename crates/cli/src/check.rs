//! `ascent check PROBLEM.json`: validate a problem file and print its dimensions.

use std::path::Path;

/// `println!` that ignores a closed standard output (`ascent check FILE | head` stops
/// reading early; the rest of the report is not needed).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

use ascent_problem::{load_problem, non_smooth_terms, parse_problem_file};
use ascent_shooting::{describe_guess, transcribe, FinalTime, OcpModel};
use ascent_sqp::Globalization;

use crate::exit_code::{BAD_INPUT, EVALUATION_ERROR, SUCCESS};

/// Runs the check; prints the dimensions on stdout, or one error on stderr.
pub fn run(path: &Path) -> u8 {
    let p = match load_problem(path) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return BAD_INPUT;
        }
    };
    let m = &p.problem.model;
    let names = |v: &[ascent_problem::NamedUnit]| {
        v.iter()
            .map(|s| format!("{} [{}]", s.name, s.unit))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let t = &p.options.transcription;
    outln!("{}: valid", p.name);
    // the file parsed when it loaded; its abs/min/max terms are warnings, not errors
    if let Some(file) = std::fs::read_to_string(path)
        .ok()
        .and_then(|text| parse_problem_file(&text).ok())
    {
        for term in non_smooth_terms(&file) {
            eprintln!("warning: {}: {term}", path.display());
        }
    }
    outln!("  states:      {} ({})", m.state_dim(), names(&p.states));
    outln!(
        "  controls:    {} ({})",
        m.control_dim(),
        names(&p.controls)
    );
    outln!(
        "  static parameters: {} ({})",
        m.parameter_dim(),
        names(&p.parameters)
    );
    outln!("  definitions: {}", p.definitions.len());
    outln!("  tables:      {} 1-D, {} 2-D", p.tables.0, p.tables.1);
    outln!("  path constraints:     {}", m.path_dim());
    outln!("  boundary constraints: {}", m.boundary_dim());
    outln!(
        "  objective:   {} ({})",
        p.sense.as_str(),
        if m.has_running_cost() {
            "with integral term"
        } else {
            "endpoint terms only"
        }
    );
    match p.problem.final_time {
        FinalTime::Fixed(tf) => outln!("  final time:  fixed {tf}"),
        FinalTime::Free {
            lower,
            upper,
            guess,
        } => {
            outln!("  final time:  free in [{lower}, {upper}], guess {guess}")
        }
    }
    outln!(
        "  transcription: {}",
        t.describe_with_phases(&p.problem.phases)
    );
    // which model each phase runs on, when they are not all user models
    let on_vehicle: Vec<bool> = (p.problem.model.phases.iter())
        .map(|m| m.vehicle.is_some())
        .collect();
    let models_differ = on_vehicle.contains(&true);
    for (j, phase) in p.problem.phases.iter().enumerate() {
        let model = match on_vehicle.get(j) {
            Some(true) if models_differ => "on the built-in vehicle, ",
            Some(false) if models_differ => "on its user-model dynamics, ",
            _ => "",
        };
        let duration = match phase.duration {
            FinalTime::Fixed(d) => format!("fixed {d}"),
            FinalTime::Free {
                lower,
                upper,
                guess,
            } => format!("free in [{lower}, {upper}], guess {guess}"),
        };
        let free: Vec<&str> = (phase.linked.iter().zip(&p.states))
            .filter(|(linked, _)| !**linked)
            .map(|(_, s)| s.name.as_str())
            .collect();
        let link = if j + 1 == p.problem.phases.len() {
            String::new()
        } else if free.is_empty() {
            "; every state linked to the next phase".into()
        } else {
            format!("; free at the link: {}", free.join(", "))
        };
        outln!(
            "  phase {j} '{}': {model}{} intervals, duration {duration}{link}",
            phase.name,
            phase.intervals
        );
        if let Some(uses) = p.phase_uses.get(j) {
            if uses.states.len() < p.states.len() || uses.controls.len() < p.controls.len() {
                let list = |v: &[String]| {
                    if v.is_empty() {
                        "none".to_string()
                    } else {
                        v.join(", ")
                    }
                };
                let held: Vec<&str> = (p.states.iter())
                    .filter(|s| !uses.states.contains(&s.name))
                    .map(|s| s.name.as_str())
                    .collect();
                let fixed: Vec<String> = (p.controls.iter().enumerate())
                    .filter(|(_, c)| !uses.controls.contains(&c.name))
                    .map(|(i, c)| format!("{} = {}", c.name, phase.control.lower[i]))
                    .collect();
                let mut line = format!("    states {}", list(&uses.states));
                if !held.is_empty() {
                    line += &format!(" (held: {})", held.join(", "));
                }
                line += &format!("; controls {}", list(&uses.controls));
                if !fixed.is_empty() {
                    line += &format!(" (fixed: {})", fixed.join(", "));
                }
                outln!("{line}");
            }
        }
    }
    outln!("  guess:       {}", describe_guess(&p.guess));
    let o = &p.options.sqp;
    outln!(
        "  solver:      {:?} Hessian, {:?}{}, at most {} iterations, tolerance {:e}, QP refinement {}, QP active-set prediction {}, exact-Hessian try on the prediction {}",
        o.hessian_mode,
        o.globalization,
        if o.globalization == Globalization::MeritLineSearch && o.nonmonotone_memory > 1 {
            format!(" (non-monotone, memory {})", o.nonmonotone_memory)
        } else {
            String::new()
        },
        o.max_iterations,
        o.primal_tolerance,
        if o.qp_iterative_refinement { "on" } else { "off" },
        if o.qp_active_set_prediction { "on" } else { "off" },
        if o.exact_hessian_on_prediction && o.qp_active_set_prediction {
            "on"
        } else {
            "off"
        }
    );
    let transcription = transcribe(&p.problem, t);
    match transcription {
        Ok(mut tr) => {
            let st = tr.structure();
            let nonzeros = st.jacobian_pattern.len() + st.hessian_pattern.len();
            outln!(
                "  NLP: {} variables (node states, controls, per-node copies of the static \
                 parameters and a free final time), {} constraints, Jacobian {} and Hessian {} \
                 nonzeros",
                st.variables,
                st.constraints(),
                st.jacobian_pattern.len(),
                st.hessian_pattern.len()
            );
            let estimate = estimated_solve_memory(nonzeros);
            outln!(
                "  memory of a solve: about {} (estimated from the nonzeros, docs/cli.md)",
                bytes_text(estimate)
            );
            if estimate > MEMORY_WARNING_BYTES {
                eprintln!(
                    "warning: {}: a solve needs about {} of memory ({} intervals); fewer \
                     intervals, or mesh refinement from a coarse grid (--refine), need less",
                    path.display(),
                    bytes_text(estimate),
                    t.intervals
                );
            }
            // the model, constraints and objective at the guess, before any solve
            let nodes = match tr.guess_nodes(&p.guess) {
                Ok(nodes) => nodes,
                Err(m) => {
                    eprintln!("error: {}: guess: {m}", path.display());
                    return BAD_INPUT;
                }
            };
            if let Some(m) = tr.evaluate_at(&nodes) {
                eprintln!(
                    "error: {}: at the initial guess: {m}; the solve would stop there \
                     (status EvaluationError, exit code {EVALUATION_ERROR}): change the \
                     expression or the guess",
                    path.display()
                );
                return EVALUATION_ERROR;
            }
            outln!("  at the guess: the model, constraints and objective are finite");
        }
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return BAD_INPUT;
        }
    }
    SUCCESS
}

/// Peak memory of a solve per Jacobian or Hessian nonzero of the NLP (bytes): the largest
/// ratio measured (docs/cli.md, "Memory"), so that the estimate errs high.
const BYTES_PER_NONZERO: f64 = 2500.0;

/// `check` warns when a solve would need more than this (bytes).
const MEMORY_WARNING_BYTES: f64 = 2e9;

/// The peak memory of a solve of an NLP with `nonzeros` Jacobian and Hessian nonzeros
/// (bytes), with 30 MB for the binary, the model and small problems.
fn estimated_solve_memory(nonzeros: usize) -> f64 {
    30e6 + BYTES_PER_NONZERO * nonzeros as f64
}

/// A size in bytes as "12 MB", "3.2 GB".
fn bytes_text(bytes: f64) -> String {
    if bytes >= 1e9 {
        format!("{:.1} GB", bytes / 1e9)
    } else {
        format!("{:.0} MB", bytes / 1e6)
    }
}
