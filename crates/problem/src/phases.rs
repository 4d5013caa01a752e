//! Multi-phase problem files: each phase compiled as a one-phase model with its own
//! constants, dynamics and path constraints, joined into one [`CompiledProblem`] whose
//! [`UserModel`] dispatches on the phase and whose problem carries the
//! [`Phase`](ascent_shooting::Phase) list (docs/problem-format.md "Phases").
//!
//! The path-constraint rows are the problem's own (`path_constraints`, enforced in every
//! phase) followed by every phase's own rows in phase order; a phase evaluates the rows of
//! the other phases as 0 and gives them infinite bounds.

use std::collections::BTreeSet;
use std::path::Path;

use ascent_ode::{AdaptiveOptions, Method};
use ascent_shooting::{Bounds, ControlParameterization, FinalTime, Phase};

use crate::compile::{Compiler, Names};
use crate::convert::{
    build_tables, check_bounds, compile_error, compile_one_phase, condition_bounds, parse_at,
    CompiledProblem, PhaseScope, PhaseUses,
};
use crate::error::InputError;
use crate::expression::Expr;
use crate::format::{
    ConstraintSpec, ControlsSpec, FinalTimeSpec, GuessSpec, IntegratorSpec, PhaseSpec, ProblemFile,
};
use crate::tape::TapeBuilder;
use crate::user_model::{VEHICLE_CONTROLS, VEHICLE_STATES};

/// Compiles a problem file with `phases`.
pub(crate) fn compile_phases(
    file: &ProblemFile,
    base: &Path,
) -> Result<CompiledProblem, InputError> {
    check_phase_list(file)?;
    let own = file.path_constraints.len();
    // the first path row of each phase's own constraints
    let mut offsets = Vec::with_capacity(file.phases.len());
    let mut rows = own;
    for phase in &file.phases {
        offsets.push(rows);
        rows += phase.path_constraints.len();
    }
    let all_rows: Vec<ConstraintSpec> = file
        .path_constraints
        .iter()
        .chain(file.phases.iter().flat_map(|p| &p.path_constraints))
        .cloned()
        .collect();
    let durations: Vec<FinalTime> = file
        .phases
        .iter()
        .enumerate()
        .map(|(j, p)| duration(&format!("phases[{j}].duration"), p.duration))
        .collect::<Result<_, _>>()?;
    let total_guess: f64 = durations.iter().map(|d| d.guess()).sum();

    // the whole problem: its endpoint functions, bounds, guess and options, with every path
    // row (labels and units)
    // (its `phases` stay: the endpoint expressions see every phase's end states and times)
    let uses = phase_uses(file)?;
    let mut whole = file.clone();
    whole.final_time = Some(FinalTimeSpec::Fixed(total_guess));
    whole.path_constraints = all_rows.clone();
    if whole.model.builtin.is_none() {
        // a state whose rate every phase that has it gives (or the vehicle) needs none in
        // model.dynamics (`phase_uses` checked that)
        for s in &file.model.states {
            whole
                .model
                .dynamics
                .entry(s.name.clone())
                .or_insert_with(|| "0".into());
        }
    }
    let mut compiled =
        compile_one_phase(&whole, base, None).map_err(|e| rename(e, file, &offsets))?;

    let nx = compiled.states.len();
    let nu = compiled.controls.len();
    let state_names: Vec<String> = compiled.states.iter().map(|s| s.name.clone()).collect();
    let control_names: Vec<String> = compiled.controls.iter().map(|s| s.name.clone()).collect();
    let model_state_bounds = compiled.problem.bounds.state.clone();
    let mut models = Vec::with_capacity(file.phases.len());
    let mut phases = Vec::with_capacity(file.phases.len());
    let mut jumps = Vec::new();
    let mut any_vehicle = false;
    for (j, spec) in file.phases.iter().enumerate() {
        let at = |key: &str| format!("phases[{j}].{key}");
        // the phase as a one-phase file: its constants and dynamics, and the path rows of
        // the other phases as placeholders
        let mut one = whole.clone();
        one.guess = GuessSpec::default();
        one.final_time = Some(FinalTimeSpec::Fixed(durations[j].guess()));
        for (name, value) in &spec.constants {
            if !one.model.constants.contains_key(name) {
                return Err(InputError::new(
                    at(&format!("constants.{name}")),
                    format!(
                        "'{name}' is not a model constant; a phase gives new values to model.constants ({})",
                        list(one.model.constants.keys())
                    ),
                ));
            }
            one.model.constants.insert(name.clone(), value.clone());
        }
        let on_vehicle = phase_model(&mut one, spec, j)?;
        for (name, text) in &spec.dynamics {
            one.model.dynamics.insert(name.clone(), text.clone());
        }
        if !on_vehicle {
            // a state the phase does not have keeps its value
            for (name, used) in state_names.iter().zip(&uses[j].states) {
                if !used {
                    one.model.dynamics.insert(name.clone(), "0".into());
                }
            }
        }
        let absent: Vec<String> = (state_names.iter().zip(&uses[j].states))
            .chain(control_names.iter().zip(&uses[j].controls))
            .filter(|(_, used)| !**used)
            .map(|(name, _)| name.clone())
            .collect();
        let scope = PhaseScope { index: j, absent };
        one.path_constraints = all_rows
            .iter()
            .enumerate()
            .map(|(r, c)| {
                let mine =
                    r < own || (r >= offsets[j] && r < offsets[j] + spec.path_constraints.len());
                if mine {
                    c.clone()
                } else {
                    ConstraintSpec {
                        expr: "0".into(),
                        lower: Some(0.0),
                        upper: Some(0.0),
                        ..c.clone()
                    }
                }
            })
            .collect();
        let phase_problem = compile_one_phase(&one, base, Some(&scope)).map_err(|e| {
            let e = rename(e, file, &offsets);
            let vehicle_check = [
                "model.builtin",
                "model.parameters",
                "model.states",
                "model.controls",
                "model.static_parameters",
            ];
            if on_vehicle
                && file.model.builtin.is_none()
                && vehicle_check.contains(&e.path.as_str())
            {
                // the vehicle's checks of a user model's states, controls and parameters
                let field = if e.path == "model.parameters" && spec.parameters.is_some() {
                    "parameters"
                } else {
                    "builtin"
                };
                InputError::new(at(field), format!("{}: {}", e.path, e.message))
            } else if on_vehicle && e.path == "model.parameters" && spec.parameters.is_some() {
                InputError::new(at("parameters"), e.message)
            } else if e.path.starts_with("model.dynamics.")
                && spec
                    .dynamics
                    .contains_key(&e.path["model.dynamics.".len()..])
            {
                InputError::new(at(&e.path["model.".len()..]), e.message)
            } else {
                e
            }
        })?;
        any_vehicle |= on_vehicle;
        let mut model = phase_problem.problem.model;
        // the problem's names of variables and rows; the phase's own expressions under
        // their own field paths (a user-model phase on a vehicle problem, or the vehicle in
        // a user-model problem)
        model.labels.model = compiled.problem.model.labels.model.clone();
        for (label, name) in model.labels.dynamics.iter_mut().zip(&state_names) {
            if spec.dynamics.contains_key(name) {
                *label = at(&format!("dynamics.{name}"));
            }
        }
        models.push(model);

        // bounds in the phase
        let mut state = Bounds::free(nx);
        for (name, b) in &spec.states {
            let path = at(&format!("states.{name}"));
            let Some(i) = state_names.iter().position(|s| s == name) else {
                return Err(InputError::new(
                    path,
                    format!(
                        "'{name}' is not a state; states are {}",
                        state_names.join(", ")
                    ),
                ));
            };
            if !uses[j].states[i] {
                return Err(not_in_phase(path, name, "state", spec));
            }
            let (lo, hi) = check_bounds(&path, b.lower, b.upper)?;
            (state.lower[i], state.upper[i]) = (lo, hi);
        }
        let mut control = Bounds::free(nu);
        for (name, b) in &spec.controls {
            let path = at(&format!("controls.{name}"));
            let Some(i) = control_names.iter().position(|s| s == name) else {
                return Err(InputError::new(
                    path,
                    format!(
                        "'{name}' is not a control; controls are {}",
                        control_names.join(", ")
                    ),
                ));
            };
            if !uses[j].controls[i] {
                return Err(not_in_phase(path, name, "control", spec));
            }
            let (lo, hi) = check_bounds(&path, b.lower, b.upper)?;
            let (mlo, mhi) = (
                compiled.problem.bounds.control.lower[i],
                compiled.problem.bounds.control.upper[i],
            );
            if lo > mhi || hi < mlo {
                return Err(InputError::new(
                    path,
                    format!("[{lo}, {hi}] lies outside the bounds [{mlo}, {mhi}] of control '{name}' in model.controls; correct one of them"),
                ));
            }
            (control.lower[i], control.upper[i]) = (lo, hi);
        }
        // a control the phase does not have is fixed: at 0, or the model's bound nearest 0
        for (i, used) in uses[j].controls.iter().enumerate() {
            if !used {
                let b = &compiled.problem.bounds.control;
                let fixed = 0.0_f64.clamp(b.lower[i], b.upper[i]);
                (control.lower[i], control.upper[i]) = (fixed, fixed);
            }
        }
        let start_state = condition_bounds(
            &at("initial"),
            &spec.initial,
            &state_names,
            &model_state_bounds,
        )?;
        let end_state = condition_bounds(
            &at("final"),
            &spec.final_conditions,
            &state_names,
            &model_state_bounds,
        )?;
        let mut path = Bounds::free(all_rows.len());
        let own_rows = offsets[j]..offsets[j] + spec.path_constraints.len();
        for r in own_rows {
            path.lower[r] = compiled.problem.bounds.path.lower[r];
            path.upper[r] = compiled.problem.bounds.path.upper[r];
        }

        // the link to the next phase
        let last = j + 1 == file.phases.len();
        if last && (!spec.link.jump.is_empty() || !spec.link.free.is_empty()) {
            return Err(InputError::new(
                at("link"),
                "the last phase has no next phase to link to; remove its link",
            ));
        }
        let mut linked = vec![true; nx];
        for (i, name) in spec.link.free.iter().enumerate() {
            let Some(s) = state_names.iter().position(|s| s == name) else {
                return Err(InputError::new(
                    at(&format!("link.free[{i}]")),
                    format!(
                        "'{name}' is not a state; states are {}",
                        state_names.join(", ")
                    ),
                ));
            };
            linked[s] = false;
        }
        if !last {
            jumps.push(jump_tape(file, &one, j, &state_names)?);
        }
        phases.push(Phase {
            name: spec.name.clone(),
            intervals: spec.intervals.unwrap_or(file.transcription.intervals),
            grid: spec.grid.clone(),
            duration: durations[j],
            controls: phase_controls(spec),
            integrator: phase_integrator(file, spec, j)?,
            start_state,
            end_state,
            state,
            control,
            path,
            linked,
        });
    }

    // the problem's own path rows hold in every phase; the phases' rows only in their phase
    let problem = &mut compiled.problem;
    for r in own..all_rows.len() {
        problem.bounds.path.lower[r] = f64::NEG_INFINITY;
        problem.bounds.path.upper[r] = f64::INFINITY;
    }
    problem.final_time = match file.final_time {
        Some(spec) => {
            let t = duration("final_time", spec)?;
            if let FinalTime::Free { lower, upper, .. } = t {
                FinalTime::Free {
                    lower,
                    upper,
                    guess: total_guess.clamp(lower, upper),
                }
            } else {
                t
            }
        }
        None => FinalTime::Free {
            lower: 0.0,
            upper: f64::INFINITY,
            guess: total_guess,
        },
    };
    problem.scaling.time = total_guess;
    if any_vehicle && file.time_unit.is_none() {
        compiled.time_unit = "s".to_string();
    }
    problem.model.phases = models;
    problem.model.jumps = jumps;
    problem.phases = phases;
    compiled.phase_uses = (uses.iter())
        .map(|u| PhaseUses {
            states: picked(&state_names, &u.states),
            controls: picked(&control_names, &u.controls),
        })
        .collect();
    for (j, spec) in file.phases.iter().enumerate() {
        for (i, c) in spec.path_constraints.iter().enumerate() {
            let what = if c.name.is_empty() { &c.expr } else { &c.name };
            let label = format!("phases[{j}].path_constraints[{i}] '{what}'");
            let r = offsets[j] + i;
            problem.model.labels.model.path[r] = label.clone();
            for m in &mut problem.model.phases {
                m.labels.model.path[r] = label.clone();
            }
        }
    }
    Ok(compiled)
}

/// Sets the model phase j runs on in its one-phase file `one`: the built-in vehicle
/// (`phases[j].builtin`, or the problem's model without phase dynamics; `phases[j].parameters`
/// replacing `model.parameters`) or a user model (the model's dynamics with the phase's, or
/// in a problem on the vehicle the phase's dynamics of every state it has, which
/// `phase_uses` checked). Returns true for the vehicle.
fn phase_model(one: &mut ProblemFile, spec: &PhaseSpec, j: usize) -> Result<bool, InputError> {
    let at = |key: &str| format!("phases[{j}].{key}");
    let problem_on_vehicle = one.model.builtin.is_some();
    if spec.builtin.is_some() && !spec.dynamics.is_empty() {
        return Err(InputError::new(
            at("dynamics"),
            "a phase on the built-in vehicle runs on the vehicle's equations of motion; remove phases[j].dynamics, or phases[j].builtin to make it a user-model phase",
        ));
    }
    let on_vehicle = runs_on_vehicle(problem_on_vehicle, spec);
    if let (true, Some(unit)) = (on_vehicle, &one.time_unit) {
        if unit != "s" {
            return Err(InputError::new(
                "time_unit",
                format!("is '{unit}', but phases[{j}] runs on the built-in vehicle, whose equations are in seconds; set \"time_unit\": \"s\" and give the durations in s"),
            ));
        }
    }
    if !on_vehicle {
        if spec.parameters.is_some() {
            return Err(InputError::new(
                at("parameters"),
                "parameters belong to a phase on the built-in vehicle; remove them, or give phases[j].builtin",
            ));
        }
        if problem_on_vehicle {
            one.model.builtin = None;
            one.model.parameters = None;
        }
        return Ok(false);
    }
    if let Some(builtin) = &spec.builtin {
        if !problem_on_vehicle {
            one.model.parameters = None;
        }
        one.model.builtin = Some(builtin.clone());
    }
    if let Some(parameters) = &spec.parameters {
        one.model.parameters = Some(parameters.clone());
    }
    one.model.dynamics.clear();
    Ok(true)
}

/// True when a phase runs on the built-in vehicle: it says so (`builtin`), or the problem
/// is on the vehicle and the phase gives no dynamics of its own.
fn runs_on_vehicle(problem_on_vehicle: bool, spec: &PhaseSpec) -> bool {
    spec.builtin.is_some() || (problem_on_vehicle && spec.dynamics.is_empty())
}

/// Which of the model's states and controls a phase has (in model order).
struct Used {
    states: Vec<bool>,
    controls: Vec<bool>,
}

/// Every phase's states and controls (`phases[j].uses`; a phase on the built-in vehicle has
/// the vehicle's), checked: known names, once each, and a rate for every state a user-model
/// phase has, from `phases[j].dynamics` or `model.dynamics`.
fn phase_uses(file: &ProblemFile) -> Result<Vec<Used>, InputError> {
    let states: Vec<&str> = file.model.states.iter().map(|s| s.name.as_str()).collect();
    let controls: Vec<&str> = (file.model.controls.iter())
        .map(|s| s.name.as_str())
        .collect();
    let problem_on_vehicle = file.model.builtin.is_some();
    let mut out = Vec::with_capacity(file.phases.len());
    for (j, spec) in file.phases.iter().enumerate() {
        let at = |key: &str| format!("phases[{j}].{key}");
        let on_vehicle = runs_on_vehicle(problem_on_vehicle, spec);
        let pick = |key: &str, all: &[&str], list: &Option<Vec<String>>| {
            let Some(list) = list else {
                return Ok(vec![true; all.len()]);
            };
            let mut used = vec![false; all.len()];
            for (i, name) in list.iter().enumerate() {
                let path = at(&format!("uses.{key}[{i}]"));
                let Some(k) = all.iter().position(|s| s == name) else {
                    return Err(InputError::new(
                        path,
                        format!(
                            "'{name}' is not one of the model's {key} ({}); a phase uses the model's",
                            all.join(", ")
                        ),
                    ));
                };
                if used[k] {
                    return Err(InputError::new(
                        path,
                        format!("'{name}' is listed twice; list it once"),
                    ));
                }
                used[k] = true;
            }
            Ok(used)
        };
        let used = if on_vehicle {
            if spec.uses.is_some() {
                return Err(InputError::new(
                    at("uses"),
                    format!(
                        "a phase on the built-in vehicle has the vehicle's states ({}) and controls ({}); remove uses",
                        VEHICLE_STATES.join(", "),
                        VEHICLE_CONTROLS.join(", ")
                    ),
                ));
            }
            Used {
                states: states.iter().map(|s| VEHICLE_STATES.contains(s)).collect(),
                controls: controls
                    .iter()
                    .map(|c| VEHICLE_CONTROLS.contains(c))
                    .collect(),
            }
        } else {
            let uses = spec.uses.clone().unwrap_or_default();
            Used {
                states: pick("states", &states, &uses.states)?,
                controls: pick("controls", &controls, &uses.controls)?,
            }
        };
        for name in spec.dynamics.keys() {
            let path = at(&format!("dynamics.{name}"));
            match states.iter().position(|s| s == name) {
                None => {
                    return Err(InputError::new(
                        path,
                        format!("'{name}' is not a state; states are {}", states.join(", ")),
                    ))
                }
                Some(i) if !used.states[i] => return Err(not_in_phase(path, name, "state", spec)),
                Some(_) => {}
            }
        }
        if !on_vehicle {
            let missing: Vec<&str> = (states.iter().zip(&used.states))
                .filter(|(s, used)| {
                    **used
                        && !spec.dynamics.contains_key(**s)
                        && (problem_on_vehicle || !file.model.dynamics.contains_key(**s))
                })
                .map(|(s, _)| *s)
                .collect();
            if !missing.is_empty() {
                let whose = if problem_on_vehicle {
                    "in a problem on the built-in vehicle, a phase's dynamics replace the vehicle's equations of motion and need every state the phase has"
                } else {
                    "neither model.dynamics nor the phase's dynamics give the rate of every state the phase has"
                };
                return Err(InputError::new(
                    at("dynamics"),
                    format!(
                        "{whose}: add {} (or leave the state out of phases[{j}].uses.states, to hold it)",
                        missing.join(", ")
                    ),
                ));
            }
        }
        out.push(used);
    }
    Ok(out)
}

/// The error of a phase's field on a state or control the phase does not have.
fn not_in_phase(path: String, name: &str, what: &str, spec: &PhaseSpec) -> InputError {
    InputError::new(
        path,
        format!(
            "{what} '{name}' is not in phase '{}': its uses leaves it out; add it there, or remove this entry",
            spec.name
        ),
    )
}

/// The names whose flags are set.
fn picked(names: &[String], used: &[bool]) -> Vec<String> {
    (names.iter().zip(used))
        .filter(|(_, u)| **u)
        .map(|(n, _)| n.clone())
        .collect()
}

/// Phase j's control parameterization (`None` without its own `transcription.controls`).
fn phase_controls(spec: &PhaseSpec) -> Option<ControlParameterization> {
    spec.transcription
        .and_then(|t| t.controls)
        .map(|c| match c {
            ControlsSpec::Constant => ControlParameterization::PiecewiseConstant,
            ControlsSpec::Linear => ControlParameterization::PiecewiseLinear,
        })
}

/// Phase j's integrator from its `transcription` keys over the problem's (`None` without a
/// `transcription` of its own).
fn phase_integrator(
    file: &ProblemFile,
    spec: &PhaseSpec,
    j: usize,
) -> Result<Option<Method>, InputError> {
    let Some(own) = spec.transcription else {
        return Ok(None);
    };
    let at = |key: &str| format!("phases[{j}].transcription.{key}");
    let t = &file.transcription;
    let steps = own.steps.unwrap_or(t.steps);
    if steps == 0 {
        return Err(InputError::new(
            at("steps"),
            "= 0; RK4 needs at least 1 step per interval",
        ));
    }
    let mut adaptive = AdaptiveOptions::default();
    for (name, own, all, value) in [
        ("rtol", own.rtol, t.rtol, &mut adaptive.rtol),
        ("atol", own.atol, t.atol, &mut adaptive.atol),
    ] {
        let v = own.unwrap_or(all);
        if !(v.is_finite() && v > 0.0) {
            return Err(InputError::new(
                at(name),
                format!("= {v}; a tolerance must be > 0"),
            ));
        }
        *value = v;
    }
    let integrator = own.integrator.unwrap_or(t.integrator);
    if t.path_at_substeps && (integrator != IntegratorSpec::Rk4 || steps != t.steps) {
        return Err(InputError::new(
            format!("phases[{j}].transcription"),
            format!(
                "gives the phase another integrator, but transcription.path_at_substeps needs every phase on the same RK4 steps (the sub-step points are their ends): use \"integrator\": \"rk4\" with {} steps, or set path_at_substeps to false",
                t.steps
            ),
        ));
    }
    Ok(Some(match integrator {
        IntegratorSpec::Rk4 => Method::Rk4 { steps },
        IntegratorSpec::Dopri5 => Method::Dopri5(adaptive),
        IntegratorSpec::Dop853 => Method::Dop853(adaptive),
    }))
}

/// Checks the phase list: names unique and non-empty, no options phases do not support.
fn check_phase_list(file: &ProblemFile) -> Result<(), InputError> {
    let mut names = BTreeSet::new();
    for (j, p) in file.phases.iter().enumerate() {
        if p.name.trim().is_empty() {
            return Err(InputError::new(
                format!("phases[{j}].name"),
                "is empty; give each phase a name",
            ));
        }
        if !names.insert(p.name.as_str()) {
            return Err(InputError::new(
                format!("phases[{j}].name"),
                format!(
                    "'{}' names an earlier phase too; phase names must be unique",
                    p.name
                ),
            ));
        }
        if p.intervals == Some(0) {
            return Err(InputError::new(
                format!("phases[{j}].intervals"),
                "must be at least 1",
            ));
        }
        let intervals = p.intervals.unwrap_or(file.transcription.intervals);
        let intervals_field = if p.intervals.is_some() {
            format!("phases[{j}].intervals")
        } else {
            format!("transcription.intervals (phases[{j}] gives no intervals)")
        };
        crate::convert::check_grid(
            &format!("phases[{j}].grid"),
            &p.grid,
            intervals,
            &intervals_field,
        )?;
    }
    if !file.transcription.grid.is_empty() {
        return Err(InputError::new(
            "transcription.grid",
            "is not used with phases; give each phase its intervals and its grid (phases[j].grid)",
        ));
    }
    Ok(())
}

/// A phase duration (or the whole problem's final time) from the file.
fn duration(path: &str, spec: FinalTimeSpec) -> Result<FinalTime, InputError> {
    match spec {
        FinalTimeSpec::Fixed(d) => {
            if !(d.is_finite() && d > 0.0) {
                return Err(InputError::new(
                    path,
                    format!("= {d}; a fixed duration must be finite and > 0"),
                ));
            }
            Ok(FinalTime::Fixed(d))
        }
        FinalTimeSpec::Free {
            lower,
            upper,
            guess,
        } => {
            if lower.is_nan() || lower < 0.0 {
                return Err(InputError::new(
                    format!("{path}.lower"),
                    format!("= {lower}; durations are >= 0"),
                ));
            }
            if upper.is_nan() || upper < lower {
                return Err(InputError::new(
                    format!("{path}.upper"),
                    format!("= {upper} is below {path}.lower = {lower}; swap or correct them"),
                ));
            }
            if !(guess > 0.0 && guess >= lower && guess <= upper && guess.is_finite()) {
                return Err(InputError::new(
                    format!("{path}.guess"),
                    format!("= {guess}; give a finite guess > 0 within [{lower}, {upper}]"),
                ));
            }
            Ok(FinalTime::Free {
                lower,
                upper,
                guess,
            })
        }
    }
}

/// The tape of phase j's link jumps (one output per state; 0 for states without a jump),
/// compiled with the phase's constants, the states (the phase's end values), the static
/// parameters and no controls.
fn jump_tape(
    file: &ProblemFile,
    phase_file: &ProblemFile,
    j: usize,
    states: &[String],
) -> Result<crate::tape::Tape, InputError> {
    let spec = &file.phases[j];
    let model = &phase_file.model;
    for name in spec.link.jump.keys() {
        if !states.contains(name) {
            return Err(InputError::new(
                format!("phases[{j}].link.jump.{name}"),
                format!("'{name}' is not a state; states are {}", states.join(", ")),
            ));
        }
        if spec.link.free.contains(name) {
            return Err(InputError::new(
                format!("phases[{j}].link.jump.{name}"),
                format!("'{name}' is also in link.free; a free state has no jump"),
            ));
        }
    }
    let (tables, table_refs) = build_tables(model)?;
    let mut names = Names {
        constants: model
            .constants
            .iter()
            .map(|(k, c)| (k.clone(), c.value))
            .collect(),
        states: states.to_vec(),
        controls: Vec::new(),
        parameters: model
            .static_parameters
            .iter()
            .map(|s| s.name.clone())
            .collect(),
        definitions: Vec::new(),
        tables: table_refs,
        phases: Vec::new(),
        absent: Vec::new(),
        absent_in: String::new(),
    };
    for (i, d) in model.definitions.iter().enumerate() {
        let e = parse_at(&format!("model.definitions[{i}].expr"), &d.expr)?;
        names.definitions.push((d.name.clone(), e));
    }
    let mut c = Compiler::new(&names, TapeBuilder::new(&tables));
    let mut outputs = Vec::with_capacity(states.len());
    for s in states {
        let path = format!("phases[{j}].link.jump.{s}");
        let text = spec.link.jump.get(s).map_or("0", String::as_str);
        let e = parse_at(&path, text)?;
        if let Some(column) = time_column(&e, &names.definitions, 0) {
            return Err(InputError::new(
                path,
                format!(
                    "uses the time t at column {column} (directly or through a definition); a jump sees the phase's end state, the constants and the static parameters"
                ),
            ));
        }
        let r = c.point(&e, names.definitions.len()).map_err(|e| {
            let mut e = compile_error(&path, e);
            e.message.push_str(
                " (a jump sees the phase's end state, the constants and the static parameters)",
            );
            e
        })?;
        outputs.push(r);
    }
    Ok(c.builder.finish(outputs))
}

/// The column of the first use of the time `t` in `e`, following the definitions it names
/// (the column of the definition's name then); `None` when it does not depend on `t`.
fn time_column(e: &Expr, definitions: &[(String, Expr)], depth: usize) -> Option<usize> {
    match e {
        Expr::Number(_) => None,
        Expr::Name { name, column } => {
            if name == "t" {
                return Some(*column);
            }
            let (_, body) = definitions.iter().find(|(n, _)| n == name)?;
            // definitions use only earlier ones, so the chain is at most their number
            (depth < definitions.len())
                .then(|| time_column(body, definitions, depth + 1))
                .flatten()
                .map(|_| *column)
        }
        Expr::Call { args, .. } => args.iter().find_map(|a| time_column(a, definitions, depth)),
        Expr::Neg(a) => time_column(a, definitions, depth),
        Expr::Binary(_, a, b) => {
            time_column(a, definitions, depth).or_else(|| time_column(b, definitions, depth))
        }
    }
}

/// An error of the concatenated path rows renamed to the phase's own list.
fn rename(e: InputError, file: &ProblemFile, offsets: &[usize]) -> InputError {
    let Some(rest) = e.path.strip_prefix("path_constraints[") else {
        return e;
    };
    let Some((index, tail)) = rest.split_once(']') else {
        return e;
    };
    let Ok(r) = index.parse::<usize>() else {
        return e;
    };
    for (j, phase) in file.phases.iter().enumerate().rev() {
        if r >= offsets[j] && r < offsets[j] + phase.path_constraints.len() {
            let path = format!("phases[{j}].path_constraints[{}]{tail}", r - offsets[j]);
            return InputError::new(path, e.message);
        }
    }
    e
}

fn list<'a>(names: impl Iterator<Item = &'a String>) -> String {
    let v: Vec<&str> = names.map(String::as_str).collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}
