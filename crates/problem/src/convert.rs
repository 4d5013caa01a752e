//! From a problem file to the shooting crate's optimal control problem: validation with
//! field paths, compilation of the user model, bounds, scales, options and the guess.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ascent_ode::{AdaptiveOptions, Method};
use ascent_shooting::{
    Bounds, ControlParameterization, FinalTime, InitialGuess, IntervalParallelism, MeshRefinement,
    ModelLabels, OcpBounds, OptimalControlProblem, Scaling, SolveOptions, TranscriptionOptions,
};
use ascent_sqp::{Globalization, HessianMode, InertiaCorrection, InitialMultipliers, SqpOptions};

use crate::compile::{Compiler, Names, TableRef, RESERVED};
use crate::display_unit::check_display_unit;
use crate::error::{with_column, InputError};
use crate::evaluation_error::ExpressionLabels;
use crate::expression::{parse, BinaryOp, Expr};
use crate::format::*;
use crate::result::{ConstraintInfo, NamedUnit, ResultTrajectory};
use crate::table::{Interpolation1d, Interpolation2d, Table1d, Table2d};
use crate::tape::{Op, Tables, TapeBuilder};
use crate::user_model::{
    UserModel, VehicleLayout, VEHICLE_CONTROLS, VEHICLE_MODEL, VEHICLE_STATES,
};
use ascent_vehicle::VehicleParameters;

/// Whether the objective is minimized or maximized.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// `{"minimize": ...}`
    Minimize,
    /// `{"maximize": ...}` (the NLP minimizes the negated objective).
    Maximize,
}

impl Sense {
    /// "minimize" or "maximize".
    pub fn as_str(&self) -> &'static str {
        match self {
            Sense::Minimize => "minimize",
            Sense::Maximize => "maximize",
        }
    }
}

/// A problem file compiled into everything `ascent_shooting::solve` needs.
#[derive(Clone, Debug)]
pub struct CompiledProblem {
    /// Name from the file (or the file stem).
    pub name: String,
    /// The optimal control problem.
    pub problem: OptimalControlProblem<UserModel>,
    /// The initial guess.
    pub guess: InitialGuess,
    /// Transcription and solver options.
    pub options: SolveOptions,
    /// Objective sense.
    pub sense: Sense,
    /// States with units.
    pub states: Vec<NamedUnit>,
    /// Controls with units.
    pub controls: Vec<NamedUnit>,
    /// Static parameters with units, in the order of `model.static_parameters`.
    pub parameters: Vec<NamedUnit>,
    /// Definitions with units, in file order.
    pub definitions: Vec<NamedUnit>,
    /// Path constraints (name, unit, bounds), in file order.
    pub path_constraints: Vec<ConstraintInfo>,
    /// Boundary constraint names.
    pub boundary_constraints: Vec<String>,
    /// Number of 1-D and 2-D tables.
    pub tables: (usize, usize),
    /// Unit of time (the file's `time_unit`; "s" for the built-in vehicle; empty when the
    /// file does not state it).
    pub time_unit: String,
    /// The file's `transcription` and `solver` keys whose values differ from the defaults,
    /// as `section.key = value` in the file's words (the solve log's header).
    pub options_set: Vec<String>,
    /// A multi-phase problem's states and controls of each phase (`phases[j].uses`; empty
    /// for one phase).
    pub phase_uses: Vec<PhaseUses>,
}

/// The states and controls a phase has, by name, in model order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhaseUses {
    /// States the phase has (the others keep their values through it).
    pub states: Vec<String>,
    /// Controls the phase has (the others are fixed in it).
    pub controls: Vec<String>,
}

/// The keys of `section` (a serialized `transcription` or `solver` section) whose values
/// differ from `defaults`, as `name.key = value`; arrays longer than 4 as "[k values]".
fn differing_keys<T: serde::Serialize>(name: &str, section: &T, defaults: &T) -> Vec<String> {
    let (Ok(serde_json::Value::Object(set)), Ok(serde_json::Value::Object(default))) = (
        serde_json::to_value(section),
        serde_json::to_value(defaults),
    ) else {
        return Vec::new();
    };
    set.iter()
        .filter(|(key, value)| default.get(*key) != Some(*value))
        .map(|(key, value)| {
            let text = match value {
                serde_json::Value::Array(a) if a.len() > 4 => format!("[{} values]", a.len()),
                serde_json::Value::String(s) => s.clone(),
                v => v.to_string(),
            };
            format!("{name}.{key} = {text}")
        })
        .collect()
}

/// The built-in vehicle of `model`, if it names one: checks the name, loads the parameters
/// (a file path relative to the problem file, or inline), and requires the states
/// (h, V, gamma, W) and controls (alpha, phi) in that order with no dynamics. With
/// `by_name` (a phase on the vehicle in a user-model problem) the model may have more
/// states and controls, in any order: the layout says where the vehicle's are (`None` when
/// they are the model's, in order).
fn builtin_vehicle(
    model: &ModelSpec,
    base: &Path,
    by_name: bool,
) -> Result<Option<(VehicleParameters, Option<VehicleLayout>)>, InputError> {
    let Some(builtin) = &model.builtin else {
        if model.parameters.is_some() {
            return Err(InputError::new(
                "model.parameters",
                "parameters belong to a built-in model; remove them or name the model with \"builtin\"",
            ));
        }
        return Ok(None);
    };
    if !model.static_parameters.is_empty() {
        return Err(InputError::new(
            "model.static_parameters",
            format!("the built-in model '{builtin}' takes no static parameters; remove model.static_parameters, or write the model as a user model (states, controls, dynamics) to optimize parameters"),
        ));
    }
    if builtin != VEHICLE_MODEL {
        return Err(InputError::new(
            "model.builtin",
            format!("unknown built-in model '{builtin}'; the built-in model is '{VEHICLE_MODEL}'"),
        ));
    }
    let vehicle = match &model.parameters {
        None => VehicleParameters::default(),
        Some(serde_json::Value::String(file)) => VehicleParameters::from_json_file(base.join(file))
            .map_err(|e| InputError::new("model.parameters", format!("{file}: {e}")))?,
        Some(value @ serde_json::Value::Object(_)) => {
            let v: VehicleParameters = serde_json::from_value(value.clone())
                .map_err(|e| InputError::new("model.parameters", e.to_string()))?;
            v.validate()
                .map_err(|e| InputError::new("model.parameters", e.to_string()))?;
            v
        }
        Some(_) => {
            return Err(InputError::new(
                "model.parameters",
                "give a vehicle parameter file (a path relative to this file) or the parameters as an object",
            ))
        }
    };
    fn names(list: &[VariableSpec]) -> Vec<&str> {
        list.iter().map(|v| v.name.as_str()).collect()
    }
    let (states, controls) = (names(&model.states), names(&model.controls));
    let layout = if by_name && (states != VEHICLE_STATES || controls != VEHICLE_CONTROLS) {
        let find = |list: &[&str], field: &str, wanted: &[&str]| {
            wanted
                .iter()
                .map(|w| {
                    list.iter().position(|n| n == w).ok_or_else(|| {
                        InputError::new(
                            field,
                            format!("has no '{w}'; the built-in vehicle needs the states {VEHICLE_STATES:?} (ft, ft/s, rad, lb) and the controls {VEHICLE_CONTROLS:?} (rad, -) among the model's"),
                        )
                    })
                })
                .collect::<Result<Vec<usize>, InputError>>()
        };
        let s = find(&states, "model.states", &VEHICLE_STATES)?;
        let c = find(&controls, "model.controls", &VEHICLE_CONTROLS)?;
        Some(VehicleLayout {
            states: [s[0], s[1], s[2], s[3]],
            controls: [c[0], c[1]],
        })
    } else if states != VEHICLE_STATES {
        return Err(InputError::new(
            "model.states",
            format!("the built-in vehicle's states are {VEHICLE_STATES:?} (ft, ft/s, rad, lb), in this order; list them with their bounds and scales"),
        ));
    } else if controls != VEHICLE_CONTROLS {
        return Err(InputError::new(
            "model.controls",
            format!("the built-in vehicle's controls are {VEHICLE_CONTROLS:?} (rad, -), in this order; list them with their bounds and scales"),
        ));
    } else {
        None
    };
    if !model.dynamics.is_empty() {
        return Err(InputError::new(
            "model.dynamics",
            "the built-in vehicle brings its own equations of motion; remove model.dynamics",
        ));
    }
    Ok(Some((vehicle, layout)))
}

/// What phase j of a multi-phase problem compiles with (`compile_one_phase`).
pub(crate) struct PhaseScope {
    /// The phase's index: its integrals `integral(e, j)` count, the other phases' do not.
    pub index: usize,
    /// The model's states and controls the phase does not have (`phases[j].uses`).
    pub absent: Vec<String>,
}

/// Parses problem-file text; errors name the JSON path (unknown keys, missing fields,
/// wrong types, invalid JSON).
pub fn parse_problem_file(text: &str) -> Result<ProblemFile, InputError> {
    // a UTF-8 byte-order mark (some Windows editors write one) is not part of the JSON
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if let Ok(serde_json::Value::Object(top)) = serde_json::from_str::<serde_json::Value>(text) {
        if !top.contains_key("model")
            && (top.contains_key("mission") || top.contains_key("vehicle"))
        {
            return Err(InputError::new(
                "",
                "this is an energy-state analysis file (it has \"vehicle\"/\"mission\" and no \"model\"); run it with `ascent energy-state FILE` (docs/cli.md)",
            ));
        }
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let file: ProblemFile = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let mut message = inner.to_string();
        if inner.is_syntax() || inner.is_eof() {
            message = format!("invalid JSON: {message}; fix the syntax there");
        } else if message.starts_with("unknown field") {
            message.push_str("; remove the key or correct its spelling");
        } else if message.starts_with("missing field") {
            message.push_str("; add it (see docs/problem-format.md)");
        }
        // serde_path_to_error writes "." for the top level and "?" where the path is unknown
        // (a syntax error before the first key): the line and column then locate the error
        let path = if path == "." || path == "?" {
            String::new()
        } else {
            path
        };
        InputError::new(path, message)
    })?;
    de.end()
        .map_err(|e| InputError::new("", format!("invalid JSON after the problem object: {e}")))?;
    Ok(file)
}

/// [`parse_problem_file`] for a problem already parsed as JSON (a Python dict, a sweep case).
pub fn parse_problem_value(value: serde_json::Value) -> Result<ProblemFile, InputError> {
    if let serde_json::Value::Object(top) = &value {
        if !top.contains_key("model")
            && (top.contains_key("mission") || top.contains_key("vehicle"))
        {
            return Err(InputError::new(
                "",
                "this is an energy-state analysis (it has \"vehicle\"/\"mission\" and no \"model\"); run it with `ascent energy-state FILE` or `ascent.energy_state` (docs/cli.md)",
            ));
        }
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let mut message = e.into_inner().to_string();
        if message.starts_with("unknown field") {
            message.push_str("; remove the key or correct its spelling");
        } else if message.starts_with("missing field") {
            message.push_str("; add it (see docs/problem-format.md)");
        }
        InputError::new(if path == "." { String::new() } else { path }, message)
    })
}

/// [`load_problem_edited`] for a problem given as JSON: relative paths inside it are
/// relative to `base`; `name` is the problem's name when it has none.
pub fn load_problem_value(
    value: serde_json::Value,
    base: &Path,
    name: &str,
    edit: impl FnOnce(&mut ProblemFile),
) -> Result<CompiledProblem, InputError> {
    let mut file = parse_problem_value(value)?;
    edit(&mut file);
    let mut compiled = compile_problem(&file, base)?;
    if compiled.name.is_empty() {
        compiled.name = name.to_string();
    }
    Ok(compiled)
}

/// Reads, parses and compiles a problem file (relative paths inside it are relative to
/// its directory). The error does not repeat the file's path: the caller names it.
pub fn load_problem(path: &Path) -> Result<CompiledProblem, InputError> {
    load_problem_edited(path, |_| {})
}

/// [`load_problem`] with `edit` applied to the parsed file before it is compiled (so that
/// every check of the file applies to the edit too; `ascent solve`'s command-line overrides).
pub fn load_problem_edited(
    path: &Path,
    edit: impl FnOnce(&mut ProblemFile),
) -> Result<CompiledProblem, InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new("", format!("cannot read the problem file: {e}")))?;
    let mut file = parse_problem_file(&text)?;
    edit(&mut file);
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut compiled = compile_problem(&file, &base)?;
    if compiled.name.is_empty() {
        compiled.name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
    }
    Ok(compiled)
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
}

pub(crate) fn parse_at(path: &str, text: &str) -> Result<Expr, InputError> {
    parse(text).map_err(|e| InputError::new(path, format!("{e}; fix the expression")))
}

pub(crate) fn compile_error(path: &str, e: crate::compile::CompileError) -> InputError {
    InputError::new(path, with_column(&e.message, e.column))
}

pub(crate) fn check_bounds(
    path: &str,
    lower: Option<f64>,
    upper: Option<f64>,
) -> Result<(f64, f64), InputError> {
    let lo = lower.unwrap_or(f64::NEG_INFINITY);
    let hi = upper.unwrap_or(f64::INFINITY);
    if lo > hi {
        return Err(InputError::new(
            path,
            format!("lower bound {lo} exceeds upper bound {hi}; swap them or correct one"),
        ));
    }
    Ok((lo, hi))
}

fn check_scale(path: &str, scale: Option<f64>, default: f64) -> Result<f64, InputError> {
    match scale {
        None => Ok(default),
        Some(s) if s.is_finite() && s > 0.0 => Ok(s),
        Some(s) => Err(InputError::new(
            path,
            format!("= {s}; a scale must be a finite number > 0 (the typical magnitude)"),
        )),
    }
}

fn strictly_ascending(path: &str, x: &[f64]) -> Result<(), InputError> {
    if x.len() < 2 {
        return Err(InputError::new(
            path,
            format!("has {} breakpoint(s); a table needs at least 2", x.len()),
        ));
    }
    for i in 1..x.len() {
        if x[i] <= x[i - 1] {
            return Err(InputError::new(
                format!("{path}[{i}]"),
                format!(
                    "= {} does not exceed the previous breakpoint {}; breakpoints must be strictly ascending: sort them (with their values) and remove duplicates",
                    x[i],
                    x[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn build_tables(
    model: &ModelSpec,
) -> Result<(Tables, Vec<(String, TableRef)>), InputError> {
    let mut tables = Tables::default();
    let mut refs = Vec::new();
    for (k, t) in model.tables.iter().enumerate() {
        let p = format!("model.tables[{k}]");
        strictly_ascending(&format!("{p}.x"), &t.x)?;
        match (&t.y, &t.values) {
            (None, TableValues::One(v)) => {
                if v.len() != t.x.len() {
                    return Err(InputError::new(
                        format!("{p}.values"),
                        format!("has {} values for {} breakpoints in x; give one value per breakpoint", v.len(), t.x.len()),
                    ));
                }
                let kind = match t.interpolation {
                    None | Some(InterpolationSpec::Natural) => Interpolation1d::Natural,
                    Some(InterpolationSpec::Monotone) => Interpolation1d::Monotone,
                    Some(InterpolationSpec::Linear) => Interpolation1d::Linear,
                    Some(other) => {
                        return Err(InputError::new(
                            format!("{p}.interpolation"),
                            format!("{other:?} is for 2-D tables; a 1-D table takes natural, monotone or linear"),
                        ))
                    }
                };
                refs.push((t.name.clone(), TableRef::One(tables.one.len() as u32)));
                tables.one.push(Table1d::new(kind, &t.x, v));
            }
            (Some(y), TableValues::Two(rows)) => {
                strictly_ascending(&format!("{p}.y"), y)?;
                if rows.len() != t.x.len() {
                    return Err(InputError::new(
                        format!("{p}.values"),
                        format!("has {} rows for {} breakpoints in x; give one row per x", rows.len(), t.x.len()),
                    ));
                }
                if let Some(i) = rows.iter().position(|r| r.len() != y.len()) {
                    return Err(InputError::new(
                        format!("{p}.values[{i}]"),
                        format!("has {} entries for {} breakpoints in y; give one entry per y", rows[i].len(), y.len()),
                    ));
                }
                let kind = match t.interpolation {
                    None | Some(InterpolationSpec::Bicubic) => Interpolation2d::Bicubic,
                    Some(InterpolationSpec::Bilinear) => Interpolation2d::Bilinear,
                    Some(other) => {
                        return Err(InputError::new(
                            format!("{p}.interpolation"),
                            format!("{other:?} is for 1-D tables; a 2-D table takes bicubic or bilinear"),
                        ))
                    }
                };
                refs.push((t.name.clone(), TableRef::Two(tables.two.len() as u32)));
                tables.two.push(Table2d::new(kind, &t.x, y, rows));
            }
            (None, TableValues::Two(_)) => {
                return Err(InputError::new(
                    format!("{p}.values"),
                    "is a list of rows (2-D) but the table has no y breakpoints; add y or give one value per x",
                ))
            }
            (Some(_), TableValues::One(_)) => {
                return Err(InputError::new(
                    format!("{p}.values"),
                    "is a list of numbers (1-D) but the table has y breakpoints; give one row per x with one value per y, or remove y",
                ))
            }
        }
    }
    Ok((tables, refs))
}

/// Splits the objective into the endpoint (Mayer) part and the integrand of its integral
/// terms, both with `sign` applied. Returns (mayer, integrand) syntax trees. A phase's
/// integral `integral(e, j)` is a term of phase j's integrand only: with `running_phase`
/// `Some(i)` (compiling phase i's model) the terms of other phases are 0; with `None` (the
/// whole problem) every term counts.
fn split_objective(
    path: &str,
    e: &Expr,
    sign: f64,
    names: &Names,
    tables: &Tables,
    running_phase: Option<usize>,
) -> Result<(Vec<Expr>, Vec<Expr>), InputError> {
    fn terms<'e>(e: &'e Expr, sign: f64, out: &mut Vec<(f64, &'e Expr)>) {
        match e {
            Expr::Binary(BinaryOp::Add, a, b) => {
                terms(a, sign, out);
                terms(b, sign, out);
            }
            Expr::Binary(BinaryOp::Sub, a, b) => {
                terms(a, sign, out);
                terms(b, -sign, out);
            }
            Expr::Neg(a) => terms(a, -sign, out),
            _ => out.push((sign, e)),
        }
    }
    fn integral_column(e: &Expr) -> usize {
        match e {
            Expr::Call { name, column, args } => {
                if name == "integral" {
                    *column
                } else {
                    args.iter()
                        .map(integral_column)
                        .find(|&c| c > 0)
                        .unwrap_or(0)
                }
            }
            Expr::Neg(a) => integral_column(a),
            Expr::Binary(_, a, b) => integral_column(a).max(integral_column(b)),
            _ => 0,
        }
    }
    let constant_factor = |k: &Expr| -> Result<f64, InputError> {
        let mut c = Compiler::new(names, TapeBuilder::new(tables));
        let r = c.endpoint(k).map_err(|e| compile_error(path, e))?;
        c.builder.constant(r).ok_or_else(|| {
            InputError::new(
                path,
                with_column(
                    "the factor of integral(...) must be a constant; move it inside the integral",
                    integral_column(k).max(1),
                ),
            )
        })
    };
    let mut list = Vec::new();
    terms(e, sign, &mut list);
    let (mut mayer, mut running) = (Vec::new(), Vec::new());
    let scaled = |c: f64, e: &Expr| {
        Expr::Binary(
            BinaryOp::Mul,
            Box::new(Expr::Number(c)),
            Box::new(e.clone()),
        )
    };
    for (s, term) in list {
        if !term.calls("integral") {
            mayer.push(scaled(s, term));
            continue;
        }
        // the phase of `integral(e, j)`: its index or its name
        let phase_of = |arg: &Expr, column: usize| -> Result<usize, InputError> {
            let found = match arg {
                Expr::Number(v) if v.fract() == 0.0 && *v >= 0.0 => {
                    Some(*v as usize).filter(|&j| j < names.phases.len())
                }
                Expr::Name { name, .. } => names.phases.iter().position(|p| p == name),
                _ => None,
            };
            found.ok_or_else(|| {
                InputError::new(
                    path,
                    with_column(
                        &if names.phases.is_empty() {
                            "integral(e, j) names phase j of a multi-phase problem; this problem has one phase, write integral(e)".to_string()
                        } else {
                            format!(
                                "the phase of integral(e, j) must be an integer from 0 to {} or a phase's name",
                                names.phases.len() - 1
                            )
                        },
                        column,
                    ),
                )
            })
        };
        let integrand = |e: &Expr| -> Result<Option<Expr>, InputError> {
            match e {
                Expr::Call { name, args, .. } if name == "integral" && args.len() == 1 => {
                    Ok(Some(args[0].clone()))
                }
                Expr::Call { name, args, column } if name == "integral" && args.len() == 2 => {
                    let j = phase_of(&args[1], *column)?;
                    Ok(Some(match running_phase {
                        Some(i) if i != j => Expr::Number(0.0),
                        _ => args[0].clone(),
                    }))
                }
                _ => Ok(None),
            }
        };
        let found = match term {
            Expr::Call { .. } => integrand(term)?.map(|i| (1.0, i)),
            Expr::Binary(BinaryOp::Mul, a, b) if !b.calls("integral") => match integrand(a)? {
                Some(i) => Some((constant_factor(b)?, i)),
                None => None,
            },
            Expr::Binary(BinaryOp::Mul, a, b) if !a.calls("integral") => match integrand(b)? {
                Some(i) => Some((constant_factor(a)?, i)),
                None => None,
            },
            Expr::Binary(BinaryOp::Div, a, b) if !b.calls("integral") => match integrand(a)? {
                Some(i) => Some((1.0 / constant_factor(b)?, i)),
                None => None,
            },
            _ => None,
        };
        match found {
            Some((k, i)) => running.push(scaled(s * k, &i)),
            None => {
                return Err(InputError::new(
                    path,
                    with_column(
                        "integral(...) must be a term of the objective, optionally multiplied or divided by a constant (e.g. final(x) + 0.5 * integral(u^2)); rewrite the objective",
                        integral_column(term).max(1),
                    ),
                ))
            }
        }
    }
    Ok((mayer, running))
}

fn sum(mut terms: Vec<Expr>) -> Option<Expr> {
    let first = if terms.is_empty() {
        return None;
    } else {
        terms.remove(0)
    };
    Some(terms.into_iter().fold(first, |acc, t| {
        Expr::Binary(BinaryOp::Add, Box::new(acc), Box::new(t))
    }))
}

pub(crate) fn condition_bounds(
    section: &str,
    conditions: &BTreeMap<String, Condition>,
    states: &[String],
    state_bounds: &Bounds,
) -> Result<Bounds, InputError> {
    let mut b = Bounds::free(states.len());
    for (name, c) in conditions {
        let path = format!("{section}.{name}");
        let Some(i) = states.iter().position(|s| s == name) else {
            return Err(InputError::new(
                path,
                format!("'{name}' is not a state; states are {}", states.join(", ")),
            ));
        };
        let (lo, hi) = match *c {
            Condition::Fixed(v) => (v, v),
            Condition::Free => (f64::NEG_INFINITY, f64::INFINITY),
            Condition::Range { lower, upper } => check_bounds(&path, lower, upper)?,
        };
        let (slo, shi) = (state_bounds.lower[i], state_bounds.upper[i]);
        if lo > shi || hi < slo {
            return Err(InputError::new(
                path,
                format!("[{lo}, {hi}] lies outside the bounds [{slo}, {shi}] of state '{name}' (model.states[{i}]); correct the condition or the state bounds"),
            ));
        }
        b.lower[i] = lo;
        b.upper[i] = hi;
    }
    Ok(b)
}

fn finite_mid(lo: f64, hi: f64) -> Option<f64> {
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => Some(0.5 * (lo + hi)),
        _ => None,
    }
}

/// Compiles a parsed problem file. `base` is the directory that relative paths in the
/// file refer to.
pub fn compile_problem(file: &ProblemFile, base: &Path) -> Result<CompiledProblem, InputError> {
    if file.phases.is_empty() {
        compile_one_phase(file, base, None)
    } else {
        crate::phases::compile_phases(file, base)
    }
}

/// [`compile_problem`] for a file without phases (with phases: each phase's model and the
/// whole problem's endpoint functions, `crate::phases`).
pub(crate) fn compile_one_phase(
    file: &ProblemFile,
    base: &Path,
    scope: Option<&PhaseScope>,
) -> Result<CompiledProblem, InputError> {
    let model = &file.model;
    let running_phase = scope.map(|s| s.index);
    let (vehicle, vehicle_layout) = match builtin_vehicle(model, base, scope.is_some())? {
        Some((v, layout)) => (Some(v), layout),
        None => (None, None),
    };
    if model.states.is_empty() {
        return Err(InputError::new(
            "model.states",
            "a user model needs at least one state: give [{\"name\": ..., \"unit\": ...}, ...]",
        ));
    }

    // Names: valid, not reserved, unique.
    let mut seen: BTreeMap<String, String> = BTreeMap::new();
    let mut declare = |name: &str, path: String| -> Result<(), InputError> {
        if !is_identifier(name) {
            return Err(InputError::new(path, format!("'{name}' is not a valid name; use letters, digits and _, starting with a letter or _")));
        }
        if RESERVED.contains(&name) {
            return Err(InputError::new(
                path,
                format!(
                    "'{name}' is reserved by the expression language ({}); choose another name",
                    RESERVED.join(", ")
                ),
            ));
        }
        if let Some(previous) = seen.get(name) {
            return Err(InputError::new(
                path,
                format!("'{name}' is already defined at {previous}; names must be unique"),
            ));
        }
        seen.insert(name.to_string(), path);
        Ok(())
    };
    for name in model.constants.keys() {
        declare(name, format!("model.constants.{name}"))?;
    }
    for (i, s) in model.states.iter().enumerate() {
        declare(&s.name, format!("model.states[{i}].name"))?;
    }
    for (i, s) in model.controls.iter().enumerate() {
        declare(&s.name, format!("model.controls[{i}].name"))?;
    }
    for (i, s) in model.static_parameters.iter().enumerate() {
        declare(&s.name, format!("model.static_parameters[{i}].name"))?;
    }
    for (i, d) in model.definitions.iter().enumerate() {
        declare(&d.name, format!("model.definitions[{i}].name"))?;
    }
    for (i, t) in model.tables.iter().enumerate() {
        declare(&t.name, format!("model.tables[{i}].name"))?;
    }
    for (name, c) in &model.constants {
        if !c.value.is_finite() {
            return Err(InputError::new(
                format!("model.constants.{name}"),
                "must be a finite number",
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
        states: model.states.iter().map(|s| s.name.clone()).collect(),
        controls: model.controls.iter().map(|s| s.name.clone()).collect(),
        parameters: model
            .static_parameters
            .iter()
            .map(|s| s.name.clone())
            .collect(),
        definitions: Vec::new(),
        tables: table_refs,
        phases: file.phases.iter().map(|p| p.name.clone()).collect(),
        absent: Vec::new(),
        absent_in: String::new(),
    };
    for (i, d) in model.definitions.iter().enumerate() {
        let e = parse_at(&format!("model.definitions[{i}].expr"), &d.expr)?;
        names.definitions.push((d.name.clone(), e));
    }
    // Every definition compiles on its own (errors in unused ones are reported too); its
    // own tape names it when it is the first one that is not finite at a failing point.
    let mut definition_tapes = Vec::new();
    for i in 0..names.definitions.len() {
        let mut c = Compiler::new(&names, TapeBuilder::new(&tables));
        let r = c
            .point(&names.definitions[i].1.clone(), i)
            .map_err(|e| compile_error(&format!("model.definitions[{i}].expr"), e))?;
        definition_tapes.push(c.builder.finish(vec![r]));
    }
    // a phase's dynamics, integrand and path rows may not use what the phase does not have
    // (its definitions may, as long as the phase does not use them)
    if let Some(scope) = scope {
        names.absent = scope.absent.clone();
        names.absent_in = match file.phases.get(scope.index) {
            Some(p) => format!("phases[{}] '{}'", scope.index, p.name),
            None => format!("phases[{}]", scope.index),
        };
    }
    let nx = names.states.len();
    let nu = names.controls.len();
    let np = names.parameters.len();

    // Variable bounds and scales.
    let mut state_bounds = Bounds::free(nx);
    let mut state_scale = vec![1.0; nx];
    for (i, s) in model.states.iter().enumerate() {
        let p = format!("model.states[{i}]");
        let (lo, hi) = check_bounds(&p, s.lower, s.upper)?;
        state_bounds.lower[i] = lo;
        state_bounds.upper[i] = hi;
        let default = finite_mid(lo, hi)
            .map(|_| lo.abs().max(hi.abs()))
            .filter(|v| *v > 0.0)
            .unwrap_or(1.0);
        state_scale[i] = check_scale(&format!("{p}.scale"), s.scale, default)?;
    }
    let mut control_bounds = Bounds::free(nu);
    let mut control_scale = vec![1.0; nu];
    for (i, s) in model.controls.iter().enumerate() {
        let p = format!("model.controls[{i}]");
        let (lo, hi) = check_bounds(&p, s.lower, s.upper)?;
        control_bounds.lower[i] = lo;
        control_bounds.upper[i] = hi;
        let default = finite_mid(lo, hi)
            .map(|_| lo.abs().max(hi.abs()))
            .filter(|v| *v > 0.0)
            .unwrap_or(1.0);
        control_scale[i] = check_scale(&format!("{p}.scale"), s.scale, default)?;
    }

    let (parameter_bounds, parameter_scale, parameter_guess) =
        static_parameters(&model.static_parameters)?;

    // Dynamics (the built-in vehicle brings its own).
    for name in model.dynamics.keys().filter(|_| vehicle.is_none()) {
        if !names.states.contains(name) {
            return Err(InputError::new(
                format!("model.dynamics.{name}"),
                format!(
                    "'{name}' is not a state; give one expression per state ({})",
                    names.states.join(", ")
                ),
            ));
        }
    }
    let dynamics_outputs = |compiler: &mut Compiler| -> Result<Vec<u32>, InputError> {
        let mut outputs = Vec::new();
        for s in names.states.iter().filter(|_| vehicle.is_none()) {
            let path = format!("model.dynamics.{s}");
            let Some(text) = model.dynamics.get(s) else {
                return Err(InputError::new(
                    "model.dynamics",
                    format!(
                        "no expression for state '{s}'; give its time derivative as \"{s}\": \"...\""
                    ),
                ));
            };
            let e = parse_at(&path, text)?;
            outputs.push(
                compiler
                    .point(&e, names.definitions.len())
                    .map_err(|e| compile_error(&path, e))?,
            );
        }
        Ok(outputs)
    };
    let mut compiler = Compiler::new(&names, TapeBuilder::new(&tables));
    let outputs = dynamics_outputs(&mut compiler)?;
    let dynamics = compiler.builder.finish(outputs);

    // Objective.
    let (sense, text) = match (&file.objective.minimize, &file.objective.maximize) {
        (Some(t), None) => (Sense::Minimize, t),
        (None, Some(t)) => (Sense::Maximize, t),
        (Some(_), Some(_)) => {
            return Err(InputError::new("objective", "has both minimize and maximize; keep one"))
        }
        (None, None) => {
            return Err(InputError::new(
                "objective",
                "needs \"minimize\" or \"maximize\" with an expression in final(x), initial(x), tf and integral(...)",
            ))
        }
    };
    let objective_path = format!("objective.{}", sense.as_str());
    let objective = parse_at(&objective_path, text)?;
    let sign = if sense == Sense::Maximize { -1.0 } else { 1.0 };
    let (mayer_terms, running_terms) = split_objective(
        &objective_path,
        &objective,
        sign,
        &names,
        &tables,
        running_phase,
    )?;
    let mut c = Compiler::new(&names, TapeBuilder::new(&tables));
    let r = match sum(mayer_terms) {
        Some(e) => c
            .endpoint(&e)
            .map_err(|e| compile_error(&objective_path, e))?,
        None => c.builder.push(Op::Const(0.0)),
    };
    let mayer = c.builder.finish(vec![r]);
    let running_integrand = sum(running_terms);
    let integrand_path = format!("{objective_path} (integrand)");
    let running = match &running_integrand {
        Some(e) => {
            let mut c = Compiler::new(&names, TapeBuilder::new(&tables));
            let r = c
                .point(e, names.definitions.len())
                .map_err(|e| compile_error(&integrand_path, e))?;
            Some(c.builder.finish(vec![r]))
        }
        None => None,
    };
    // the dynamics and the integrand in one tape, for the integrators' one call per point
    let dynamics_and_running = match (&running_integrand, vehicle.is_none()) {
        (Some(e), true) => {
            let mut c = Compiler::new(&names, TapeBuilder::new(&tables));
            let mut outputs = dynamics_outputs(&mut c)?;
            outputs.push(
                c.point(e, names.definitions.len())
                    .map_err(|e| compile_error(&integrand_path, e))?,
            );
            Some(c.builder.finish(outputs))
        }
        _ => None,
    };
    let objective_scale = check_scale("objective.scale", file.objective.scale, 1.0)?;

    // Path and boundary constraints.
    let constraint_tape = |section: &str, list: &[ConstraintSpec], point: bool| {
        let mut c = Compiler::new(&names, TapeBuilder::new(&tables));
        let mut outputs = Vec::new();
        let mut bounds = Bounds::free(list.len());
        let mut scales = Vec::new();
        for (k, spec) in list.iter().enumerate() {
            let p = format!("{section}[{k}]");
            let e = parse_at(&format!("{p}.expr"), &spec.expr)?;
            let r = if point {
                c.point(&e, names.definitions.len())
            } else {
                c.endpoint(&e)
            }
            .map_err(|e| compile_error(&format!("{p}.expr"), e))?;
            outputs.push(r);
            if spec.lower.is_none() && spec.upper.is_none() {
                return Err(InputError::new(p, "has neither lower nor upper; give at least one bound (equal bounds for an equality)"));
            }
            let (lo, hi) = check_bounds(&p, spec.lower, spec.upper)?;
            bounds.lower[k] = lo;
            bounds.upper[k] = hi;
            scales.push(check_scale(&format!("{p}.scale"), spec.scale, 1.0)?);
        }
        Ok::<_, InputError>((c.builder.finish(outputs), bounds, scales))
    };
    let (path_tape, path_bounds, path_scale) =
        constraint_tape("path_constraints", &file.path_constraints, true)?;
    let (boundary_tape, boundary_bounds, boundary_scale) =
        constraint_tape("boundary_constraints", &file.boundary_constraints, false)?;

    // Boundary conditions and final time.
    let initial_bounds = condition_bounds("initial", &file.initial, &names.states, &state_bounds)?;
    let final_bounds = condition_bounds(
        "final",
        &file.final_conditions,
        &names.states,
        &state_bounds,
    )?;
    let Some(final_time) = file.final_time else {
        return Err(InputError::new(
            "final_time",
            "is missing; give a number (fixed) or {\"lower\", \"upper\", \"guess\"} (free)",
        ));
    };
    let final_time = match final_time {
        FinalTimeSpec::Fixed(t) => {
            if !(t.is_finite() && t > 0.0) {
                return Err(InputError::new(
                    "final_time",
                    format!("= {t}; a fixed final time must be > 0"),
                ));
            }
            FinalTime::Fixed(t)
        }
        FinalTimeSpec::Free {
            lower,
            upper,
            guess,
        } => {
            if lower <= 0.0 {
                return Err(InputError::new(
                    "final_time.lower",
                    format!("= {lower}; the final time bounds must be > 0 (the initial time is 0)"),
                ));
            }
            if upper < lower {
                return Err(InputError::new(
                    "final_time.upper",
                    format!("= {upper} is below final_time.lower = {lower}; swap or correct them"),
                ));
            }
            if !(guess >= lower && guess <= upper) {
                return Err(InputError::new(
                    "final_time.guess",
                    format!(
                        "= {guess} lies outside [{lower}, {upper}]; give a guess within the bounds"
                    ),
                ));
            }
            FinalTime::Free {
                lower,
                upper,
                guess,
            }
        }
    };

    let transcription = transcription_options(&file.transcription)?;
    let sqp = solver_options(&file.solver)?;
    let refinement = match &file.transcription.refinement {
        None => None,
        Some(r) => {
            let m = MeshRefinement {
                tolerance: r.tolerance,
                max_intervals: r.max_intervals,
                max_meshes: r.max_meshes,
                linear_controls: r.linear_controls,
            };
            if r.max_intervals < file.transcription.intervals {
                return Err(InputError::new(
                    "transcription.refinement.max_intervals",
                    format!(
                        "= {} is below transcription.intervals = {}; allow at least the first mesh's intervals",
                        r.max_intervals, file.transcription.intervals
                    ),
                ));
            }
            Some(m)
        }
    };
    let options = SolveOptions {
        transcription,
        sqp,
        dense_samples_per_interval: file.solver.dense_samples_per_interval.max(1),
        refinement,
        ..Default::default()
    };

    let guess = initial_guess(
        &file.guess,
        base,
        model,
        &names,
        &state_bounds,
        &initial_bounds,
        &final_bounds,
        &control_bounds,
        &parameter_guess,
    )?;

    let constraint_label = |section: &str, k: usize, spec: &ConstraintSpec| {
        let what = if spec.name.is_empty() {
            &spec.expr
        } else {
            &spec.name
        };
        format!("{section}[{k}] '{what}'")
    };
    let mut dynamics_labels: Vec<String> = names
        .states
        .iter()
        .map(|s| match vehicle {
            Some(_) => format!("the built-in vehicle's d{s}/dt"),
            None => format!("model.dynamics.{s}"),
        })
        .collect();
    if running_integrand.is_some() {
        dynamics_labels.push(integrand_path.clone());
    }
    let labels = ExpressionLabels {
        model: ModelLabels {
            states: names.states.clone(),
            controls: names.controls.clone(),
            parameters: names.parameters.clone(),
            path: (file.path_constraints.iter().enumerate())
                .map(|(k, c)| constraint_label("path_constraints", k, c))
                .collect(),
            boundary: (file.boundary_constraints.iter().enumerate())
                .map(|(k, c)| constraint_label("boundary_constraints", k, c))
                .collect(),
            objective: objective_path.clone(),
        },
        dynamics: dynamics_labels,
        integrand: integrand_path.clone(),
        definitions: (names.definitions.iter().enumerate())
            .map(|(i, (name, _))| format!("model.definitions[{i}] '{name}'"))
            .collect(),
        definition_tapes,
    };
    let user_model = UserModel {
        nx,
        nu,
        np,
        tables: tables.clone(),
        dynamics,
        vehicle,
        vehicle_layout,
        running,
        dynamics_and_running,
        mayer,
        path: path_tape,
        boundary: boundary_tape,
        labels,
        phases: Vec::new(),
        jumps: Vec::new(),
    };
    let problem = OptimalControlProblem {
        model: user_model,
        bounds: OcpBounds {
            initial_state: initial_bounds,
            final_state: final_bounds,
            state: state_bounds,
            control: control_bounds,
            path: path_bounds,
            boundary: boundary_bounds,
            parameter: parameter_bounds,
        },
        final_time,
        scaling: Scaling {
            state: state_scale,
            control: control_scale,
            time: final_time.guess(),
            objective: objective_scale,
            path: path_scale,
            boundary: boundary_scale,
            parameter: parameter_scale,
        },
        phases: Vec::new(),
    };
    for (list, kind) in [(&model.states, "states"), (&model.controls, "controls")] {
        for (i, v) in list.iter().enumerate() {
            check_display_unit(
                &format!("model.{kind}[{i}]"),
                &v.unit,
                v.display_unit.as_deref(),
            )?;
        }
    }
    let unit = |v: &VariableSpec| NamedUnit {
        name: v.name.clone(),
        unit: v.unit.clone(),
        display_unit: v.display_unit.clone(),
    };
    let named = |list: &[ConstraintSpec], prefix: &str| -> Vec<String> {
        list.iter()
            .enumerate()
            .map(|(k, c)| {
                if c.name.is_empty() {
                    format!("{prefix}[{k}]")
                } else {
                    c.name.clone()
                }
            })
            .collect()
    };
    let mut options_set = differing_keys(
        "transcription",
        &file.transcription,
        &TranscriptionSpec::default(),
    );
    options_set.extend(differing_keys(
        "solver",
        &file.solver,
        &SolverSpec::default(),
    ));
    let time_unit = match (&file.time_unit, model.builtin.is_some()) {
        (Some(unit), _) => unit.clone(),
        (None, true) => "s".to_string(),
        (None, false) => String::new(),
    };
    Ok(CompiledProblem {
        options_set,
        phase_uses: Vec::new(),
        time_unit,
        name: file.name.clone(),
        problem,
        guess,
        options,
        sense,
        states: model.states.iter().map(unit).collect(),
        controls: model.controls.iter().map(unit).collect(),
        parameters: model
            .static_parameters
            .iter()
            .map(|p| NamedUnit {
                name: p.name.clone(),
                unit: p.unit.clone(),
                display_unit: None,
            })
            .collect(),
        definitions: (model.definitions.iter())
            .map(|d| NamedUnit {
                name: d.name.clone(),
                unit: d.unit.clone(),
                display_unit: None,
            })
            .collect(),
        path_constraints: (named(&file.path_constraints, "path_constraints").into_iter())
            .zip(&file.path_constraints)
            .map(|(name, c)| ConstraintInfo {
                name,
                unit: c.unit.clone(),
                lower: c.lower,
                upper: c.upper,
            })
            .collect(),
        boundary_constraints: named(&file.boundary_constraints, "boundary_constraints"),
        tables: (tables.one.len(), tables.two.len()),
    })
}

fn transcription_options(t: &TranscriptionSpec) -> Result<TranscriptionOptions, InputError> {
    if t.intervals == 0 {
        return Err(InputError::new(
            "transcription.intervals",
            "= 0; use at least 1 shooting interval (typically 20-200)",
        ));
    }
    if t.steps == 0 {
        return Err(InputError::new(
            "transcription.steps",
            "= 0; RK4 needs at least 1 step per interval",
        ));
    }
    for (name, v) in [("rtol", t.rtol), ("atol", t.atol)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(InputError::new(
                format!("transcription.{name}"),
                format!("= {v}; a tolerance must be > 0"),
            ));
        }
    }
    check_grid(
        "transcription.grid",
        &t.grid,
        t.intervals,
        "transcription.intervals",
    )?;
    if let Some(r) = &t.refinement {
        if !(r.tolerance.is_finite() && r.tolerance > 0.0) {
            return Err(InputError::new(
                "transcription.refinement.tolerance",
                format!(
                    "= {}; give a positive error tolerance such as 1e-6",
                    r.tolerance
                ),
            ));
        }
        if r.max_meshes == 0 {
            return Err(InputError::new(
                "transcription.refinement.max_meshes",
                "= 0; allow at least 1 mesh (the first is the file's grid)",
            ));
        }
    }
    if t.path_at_substeps && t.integrator != IntegratorSpec::Rk4 {
        return Err(InputError::new(
            "transcription.path_at_substeps",
            "= true needs the fixed-step integrator (its step ends are the sub-step points); \
             use \"integrator\": \"rk4\" or set path_at_substeps to false",
        ));
    }
    let adaptive = AdaptiveOptions {
        rtol: t.rtol,
        atol: t.atol,
        ..Default::default()
    };
    Ok(TranscriptionOptions {
        intervals: t.intervals,
        controls: match t.controls {
            ControlsSpec::Constant => ControlParameterization::PiecewiseConstant,
            ControlsSpec::Linear => ControlParameterization::PiecewiseLinear,
        },
        integrator: match t.integrator {
            IntegratorSpec::Rk4 => Method::Rk4 { steps: t.steps },
            IntegratorSpec::Dopri5 => Method::Dopri5(adaptive),
            IntegratorSpec::Dop853 => Method::Dop853(adaptive),
        },
        parallel: match t.parallel {
            None => IntervalParallelism::Auto,
            Some(true) => IntervalParallelism::Parallel,
            Some(false) => IntervalParallelism::Serial,
        },
        path_at_substeps: t.path_at_substeps,
        grid: t.grid.clone(),
    })
}

fn solver_options(s: &SolverSpec) -> Result<SqpOptions, InputError> {
    for (name, v) in [
        ("tolerance", s.tolerance),
        ("acceptable_tolerance", s.acceptable_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(InputError::new(
                format!("solver.{name}"),
                format!("= {v}; a tolerance must be > 0"),
            ));
        }
    }
    if s.max_iterations == 0 {
        return Err(InputError::new(
            "solver.max_iterations",
            "= 0; allow at least 1 iteration",
        ));
    }
    let o = SqpOptions {
        hessian_mode: match s.hessian {
            HessianSpec::Exact => HessianMode::Exact,
            HessianSpec::Bfgs => HessianMode::Bfgs,
            HessianSpec::BlockBfgs => HessianMode::BlockBfgs,
        },
        globalization: match s.globalization {
            GlobalizationSpec::Filter => Globalization::FilterLineSearch,
            GlobalizationSpec::Merit => Globalization::MeritLineSearch,
        },
        primal_tolerance: s.tolerance,
        stationarity_tolerance: s.tolerance,
        complementarity_tolerance: s.tolerance,
        acceptable_primal_tolerance: s.acceptable_tolerance,
        acceptable_stationarity_tolerance: s.acceptable_tolerance,
        acceptable_complementarity_tolerance: s.acceptable_tolerance,
        acceptable_iterations: s.acceptable_iterations,
        nonmonotone_memory: s.nonmonotone_memory,
        qp_iterative_refinement: s.qp_iterative_refinement,
        qp_active_set_prediction: s.qp_active_set_prediction,
        exact_hessian_on_prediction: s.exact_hessian_on_prediction,
        qp_speculation: s.qp_speculation,
        seeded_qp_rounds: s.seeded_qp_rounds,
        initial_multipliers: match s.initial_multipliers {
            InitialMultipliersSpec::IdentityQp => InitialMultipliers::IdentityQp,
            InitialMultipliersSpec::LeastSquares => InitialMultipliers::LeastSquares,
        },
        inertia_correction: match s.inertia_correction {
            InertiaCorrectionSpec::Limited => InertiaCorrection::Limited,
            InertiaCorrectionSpec::Full => InertiaCorrection::Full,
        },
        max_iterations: s.max_iterations,
        verbosity: s.verbosity,
        ..Default::default()
    };
    o.validate()
        .map_err(|e| InputError::new(format!("solver ({})", e.field), e.message))?;
    Ok(o)
}

/// Bounds, scales and guesses of `model.static_parameters`. A guess is `Some` when the file
/// gives one (checked within the bounds); `None` takes the value of a `result` guess file if
/// it has one, else the default (the middle of finite bounds, else 0 clipped into them).
fn static_parameters(
    list: &[StaticParameterSpec],
) -> Result<(Bounds, Vec<f64>, Vec<ParameterGuess>), InputError> {
    let mut bounds = Bounds::free(list.len());
    let mut scales = Vec::new();
    let mut guesses = Vec::new();
    for (i, s) in list.iter().enumerate() {
        let p = format!("model.static_parameters[{i}]");
        for (key, v) in [("lower", s.lower), ("upper", s.upper), ("guess", s.guess)] {
            if v.is_some_and(f64::is_nan) {
                return Err(InputError::new(
                    format!("{p}.{key}"),
                    "is NaN; give a number (omit a bound for none)",
                ));
            }
        }
        let (lo, hi) = check_bounds(&p, s.lower, s.upper)?;
        if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(InputError::new(
                p,
                format!("bounds [{lo}, {hi}] leave no finite value; correct them"),
            ));
        }
        bounds.lower[i] = lo;
        bounds.upper[i] = hi;
        let default = finite_mid(lo, hi)
            .map(|_| lo.abs().max(hi.abs()))
            .filter(|v| *v > 0.0)
            .unwrap_or(1.0);
        scales.push(check_scale(&format!("{p}.scale"), s.scale, default)?);
        if let Some(g) = s.guess {
            if !(g.is_finite() && g >= lo && g <= hi) {
                return Err(InputError::new(
                    format!("{p}.guess"),
                    format!(
                        "= {g} lies outside the bounds [{lo}, {hi}] of static parameter '{}'; give a guess within them",
                        s.name
                    ),
                ));
            }
        }
        guesses.push(ParameterGuess {
            name: s.name.clone(),
            given: s.guess,
            lower: lo,
            upper: hi,
        });
    }
    Ok((bounds, scales, guesses))
}

/// A static parameter's guess as the file gives it, with its bounds.
struct ParameterGuess {
    name: String,
    given: Option<f64>,
    lower: f64,
    upper: f64,
}

impl ParameterGuess {
    /// The given guess, else `fallback` (clipped into the bounds), else the default.
    fn value(&self, fallback: Option<f64>) -> f64 {
        self.given
            .or(fallback
                .filter(|v| v.is_finite())
                .map(|v| v.clamp(self.lower, self.upper)))
            .unwrap_or_else(|| ascent_shooting::default_parameter_guess(self.lower, self.upper))
    }
}

#[allow(clippy::too_many_arguments)]
fn initial_guess(
    g: &GuessSpec,
    base: &Path,
    model: &ModelSpec,
    names: &Names,
    state_bounds: &Bounds,
    initial: &Bounds,
    final_bounds: &Bounds,
    control_bounds: &Bounds,
    parameter_guess: &[ParameterGuess],
) -> Result<InitialGuess, InputError> {
    let parameters: Vec<f64> = parameter_guess.iter().map(|p| p.value(None)).collect();
    let check_keys = |section: &str, map: &BTreeMap<String, f64>, list: &[String], what: &str| {
        for key in map.keys() {
            if !list.contains(key) {
                return Err(InputError::new(
                    format!("guess.{section}.{key}"),
                    format!("'{key}' is not a {what}; {what}s are {}", list.join(", ")),
                ));
            }
        }
        Ok(())
    };
    check_keys("initial", &g.initial, &names.states, "state")?;
    check_keys("final", &g.final_values, &names.states, "state")?;
    check_keys("controls", &g.controls, &names.controls, "control")?;
    let within = |path: String, v: f64, lo: f64, hi: f64, what: &str| {
        if v < lo || v > hi || !v.is_finite() {
            return Err(InputError::new(
                path,
                format!("= {v} lies outside the bounds [{lo}, {hi}] of {what}; give a guess within them"),
            ));
        }
        Ok(v)
    };
    let controls: Vec<f64> = model
        .controls
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (lo, hi) = (control_bounds.lower[i], control_bounds.upper[i]);
            match g.controls.get(&c.name) {
                Some(&v) => within(
                    format!("guess.controls.{}", c.name),
                    v,
                    lo,
                    hi,
                    &format!("control '{}'", c.name),
                ),
                None => Ok(finite_mid(lo, hi).unwrap_or_else(|| 0.0_f64.clamp(lo, hi))),
            }
        })
        .collect::<Result<_, _>>()?;
    let mut x0 = Vec::new();
    for (i, s) in names.states.iter().enumerate() {
        let b = state_bounds.intersect(initial);
        let (lo, hi) = (b.lower[i], b.upper[i]);
        let v = match g.initial.get(s) {
            Some(&v) => v,
            None => match finite_mid(lo, hi) {
                Some(v) => v,
                None => {
                    return Err(InputError::new(
                        format!("guess.initial.{s}"),
                        format!("is needed: the initial value of state '{s}' is not fixed or bounded; give a guess value"),
                    ))
                }
            },
        };
        x0.push(within(
            format!("guess.initial.{s}"),
            v,
            lo,
            hi,
            &format!("state '{s}' at t = 0"),
        )?);
    }
    match g.method {
        GuessMethod::Linear => {
            let mut xf = Vec::new();
            for (i, s) in names.states.iter().enumerate() {
                let b = state_bounds.intersect(final_bounds);
                let (lo, hi) = (b.lower[i], b.upper[i]);
                let v = match g.final_values.get(s) {
                    Some(&v) => v,
                    None => finite_mid(lo, hi).unwrap_or_else(|| x0[i].clamp(lo, hi)),
                };
                xf.push(within(
                    format!("guess.final.{s}"),
                    v,
                    lo,
                    hi,
                    &format!("state '{s}' at the final time"),
                )?);
            }
            Ok(InitialGuess::Linear {
                initial: x0,
                final_state: xf,
                control: controls,
                parameters,
            })
        }
        GuessMethod::Simulate => {
            if !g.final_values.is_empty() {
                return Err(InputError::new(
                    "guess.final",
                    "is not used by the simulate method; remove it or use \"method\": \"linear\"",
                ));
            }
            Ok(InitialGuess::Simulation {
                initial: x0,
                control: controls,
                parameters,
            })
        }
        GuessMethod::Result => {
            let (r, field): (ResultTrajectory, &str) = match (&g.file, &g.result) {
                (Some(_), Some(_)) => {
                    return Err(InputError::new(
                        "guess.result",
                        "is given together with guess.file; keep one of them",
                    ))
                }
                (None, None) => {
                    return Err(InputError::new("guess.file", "is needed by the result method: give the path of a result file written by `ascent solve` (or the result itself as guess.result)"));
                }
                (None, Some(value)) => (
                    serde_json::from_value(value.clone()).map_err(|e| {
                        InputError::new(
                            "guess.result",
                            format!("is not a usable result: {e}; give the content of a result file written by `ascent solve`"),
                        )
                    })?,
                    "guess.result",
                ),
                (Some(file), None) => {
                    let path: PathBuf = base.join(file);
                    let text = std::fs::read_to_string(&path).map_err(|e| {
                        InputError::new(
                            "guess.file",
                            format!("cannot read {}: {e}", path.display()),
                        )
                    })?;
                    (
                        serde_json::from_str(&text).map_err(|e| {
                            InputError::new(
                                "guess.file",
                                format!("{} is not a usable result file: {e}", path.display()),
                            )
                        })?,
                        "guess.file",
                    )
                }
            };
            let pick = |from: &[NamedUnit],
                        to: &[String],
                        what: &str|
             -> Result<Vec<usize>, InputError> {
                to.iter()
                    .map(|n| {
                        from.iter().position(|f| &f.name == n).ok_or_else(|| {
                            InputError::new(field, format!("the result has no {what} '{n}'; use a result of the same model"))
                        })
                    })
                    .collect()
            };
            let si = pick(&r.states, &names.states, "state")?;
            let ci = pick(&r.controls, &names.controls, "control")?;
            let n = r.nodes.times.len();
            if n < 2 || r.nodes.states.len() != n || r.nodes.controls.len() != n {
                return Err(InputError::new(field, "the result's nodes are incomplete (times, states and controls must have the same length >= 2)"));
            }
            let parameters = parameter_guess
                .iter()
                .map(|p| p.value(r.static_parameters.get(&p.name).copied().flatten()))
                .collect();
            Ok(InitialGuess::Trajectory {
                parameters,
                phase_starts: r.phases.iter().skip(1).map(|p| p.first_node).collect(),
                times: r.nodes.times.clone(),
                states: r
                    .nodes
                    .states
                    .iter()
                    .map(|x| {
                        si.iter()
                            .map(|&i| x.get(i).copied().unwrap_or(f64::NAN))
                            .collect()
                    })
                    .collect(),
                controls: r
                    .nodes
                    .controls
                    .iter()
                    .map(|u| {
                        ci.iter()
                            .map(|&i| u.get(i).copied().unwrap_or(f64::NAN))
                            .collect()
                    })
                    .collect(),
            })
        }
    }
}

/// Checks a grid of interval fractions at `field` for `intervals` intervals (named by
/// `intervals_field`): empty, or one finite positive fraction per interval, summing to 1.
pub(crate) fn check_grid(
    field: &str,
    grid: &[f64],
    intervals: usize,
    intervals_field: &str,
) -> Result<(), InputError> {
    if grid.is_empty() {
        return Ok(());
    }
    if grid.len() != intervals {
        return Err(InputError::new(
            field,
            format!(
                "has {} interval fractions but {intervals_field} = {intervals}; give one per interval or remove the grid for a uniform one",
                grid.len()
            ),
        ));
    }
    if let Some(i) = grid.iter().position(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(InputError::new(
            format!("{field}[{i}]"),
            format!("= {}; interval fractions must be > 0", grid[i]),
        ));
    }
    let sum: f64 = grid.iter().sum();
    if (sum - 1.0).abs() > 1e-9 {
        return Err(InputError::new(
            field,
            format!("sums to {sum}; the interval fractions must sum to 1"),
        ));
    }
    Ok(())
}
