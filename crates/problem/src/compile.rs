//! Name resolution and compilation of syntax trees into tape instructions.
//!
//! Two contexts: *point* expressions (dynamics, definitions, path constraints, integrands)
//! see `t`, states, controls, static parameters, definitions, constants and tables;
//! *endpoint* expressions (the objective's Mayer part, boundary constraints) see
//! `initial(x)`, `final(x)`, `tf`, static parameters and constants. Argument slices of a
//! point tape: 0 = `[t]`, 1 = states, 2 = controls, 3 = static parameters; of an endpoint
//! tape: 0 = initial states, 1 = final states, 2 = `[tf]`, 3 = static parameters. With K
//! phases ([`Names::phases`]) the endpoint slices hold K state vectors each (the phases'
//! start and end states) and the K end times, and `initial(x, j)`, `final(x, j)`, `tf(j)`
//! name phase j's.

use crate::expression::{BinaryOp, Expr};
use crate::tape::{Function1, Op, TapeBuilder};

/// A compile error with the column of the offending name (1-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CompileError {
    /// Column in the expression (1-based).
    pub column: usize,
    /// What is wrong and what to do.
    pub message: String,
}

/// Which table a name denotes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableRef {
    /// 1-D table with this index.
    One(u32),
    /// 2-D table with this index.
    Two(u32),
}

/// Everything a model defines, by name.
#[derive(Clone, Debug, Default)]
pub struct Names {
    /// Constants and their values.
    pub constants: Vec<(String, f64)>,
    /// State names in order.
    pub states: Vec<String>,
    /// Control names in order.
    pub controls: Vec<String>,
    /// Static parameter names in order (constant in time, usable in every expression).
    pub parameters: Vec<String>,
    /// Definitions in order, parsed.
    pub definitions: Vec<(String, Expr)>,
    /// Tables by name.
    pub tables: Vec<(String, TableRef)>,
    /// Number of phases of a multi-phase problem (0 or 1 for one phase). With K phases the
    /// endpoint tapes' slices hold the K phases' start states, their end states and the end
    /// times t_1..t_K: `initial(x)` is the first phase's start, `final(x)` and `tf` the last
    /// phase's end, `initial(x, j)`, `final(x, j)` and `tf(j)` phase j's (0-based, or the
    /// phase's name). The phases' names in order (empty for one phase).
    pub phases: Vec<String>,
    /// States and controls that point expressions may not use: those of a phase that the
    /// phase does not have (`phases[j].uses`; empty otherwise).
    pub absent: Vec<String>,
    /// The phase `absent` belongs to, for messages (e.g. `phases[1] 'coast'`).
    pub absent_in: String,
}

/// Names that the language reserves.
pub const RESERVED: &[&str] = &[
    "t", "tf", "pi", "initial", "final", "integral", "sin", "cos", "tan", "asin", "acos", "atan",
    "atan2", "exp", "log", "sqrt", "abs", "tanh", "min", "max",
];

fn function1(name: &str) -> Option<Function1> {
    Some(match name {
        "sqrt" => Function1::Sqrt,
        "exp" => Function1::Exp,
        "log" => Function1::Ln,
        "sin" => Function1::Sin,
        "cos" => Function1::Cos,
        "tan" => Function1::Tan,
        "asin" => Function1::Asin,
        "acos" => Function1::Acos,
        "atan" => Function1::Atan,
        "tanh" => Function1::Tanh,
        "abs" => Function1::Abs,
        _ => return None,
    })
}

/// Compiles expressions of one model into one tape builder, compiling each definition
/// once, on first use.
pub struct Compiler<'n, 't> {
    names: &'n Names,
    /// The tape under construction.
    pub builder: TapeBuilder<'t>,
    definitions: Vec<Option<u32>>,
}

fn err<T>(column: usize, message: impl Into<String>) -> Result<T, CompileError> {
    Err(CompileError {
        column,
        message: message.into(),
    })
}

impl<'n, 't> Compiler<'n, 't> {
    /// A compiler for `names` emitting into `builder`.
    pub fn new(names: &'n Names, builder: TapeBuilder<'t>) -> Self {
        Self {
            names,
            builder,
            definitions: vec![None; names.definitions.len()],
        }
    }

    /// Compiles a point expression that may use the first `visible` definitions.
    pub fn point(&mut self, e: &Expr, visible: usize) -> Result<u32, CompileError> {
        self.expr(e, Some(visible))
    }

    /// Compiles an endpoint expression.
    pub fn endpoint(&mut self, e: &Expr) -> Result<u32, CompileError> {
        self.expr(e, None)
    }

    fn definition(&mut self, i: usize) -> Result<u32, CompileError> {
        if let Some(r) = self.definitions[i] {
            return Ok(r);
        }
        let names = self.names;
        let r = self
            .expr(&names.definitions[i].1, Some(i))
            .map_err(|e| CompileError {
                column: e.column,
                message: format!("in definition '{}': {}", names.definitions[i].0, e.message),
            })?;
        self.definitions[i] = Some(r);
        Ok(r)
    }

    /// The phase index `j` of `tf(j)`, `initial(x, j)` or `final(x, j)`: an integer literal
    /// in `0..K` (K = 1 without phases) or a phase's name.
    fn phase_index(&self, e: &Expr, column: usize) -> Result<usize, CompileError> {
        let phases = self.names.phases.len().max(1);
        match e {
            Expr::Number(v) if v.fract() == 0.0 && *v >= 0.0 && *v < phases as f64 => {
                Ok(*v as usize)
            }
            Expr::Name { name, .. } if self.names.phases.contains(name) => Ok(self
                .names
                .phases
                .iter()
                .position(|p| p == name)
                .expect("a phase name")),
            _ => {
                let named: Vec<&str> = self
                    .names
                    .phases
                    .iter()
                    .filter(|p| crate::expression::is_identifier(p))
                    .map(String::as_str)
                    .collect();
                err(
                    column,
                    format!(
                        "the phase index must be an integer from 0 to {} (the index j of phases[j]){}",
                        phases - 1,
                        if phases == 1 {
                            "; this problem has one phase".to_string()
                        } else if named.is_empty() {
                            String::new()
                        } else {
                            format!(" or a phase's name ({})", named.join(", "))
                        }
                    ),
                )
            }
        }
    }

    fn known_names(&self, visible: Option<usize>) -> String {
        let n = self.names;
        let mut list: Vec<String> = Vec::new();
        match visible {
            Some(v) => {
                list.push("t".into());
                list.extend(n.states.iter().cloned());
                list.extend(n.controls.iter().cloned());
                list.extend(n.parameters.iter().cloned());
                list.extend(n.definitions[..v].iter().map(|d| d.0.clone()));
            }
            None => {
                list.push("tf".into());
                list.extend(n.states.iter().map(|s| format!("initial({s})")));
                list.extend(n.states.iter().map(|s| format!("final({s})")));
                list.extend(n.parameters.iter().cloned());
            }
        }
        list.extend(n.constants.iter().map(|c| c.0.clone()));
        list.push("pi".into());
        list.join(", ")
    }

    fn name(
        &mut self,
        name: &str,
        column: usize,
        visible: Option<usize>,
    ) -> Result<u32, CompileError> {
        let n = self.names;
        if let Some((_, v)) = n.constants.iter().find(|c| c.0 == name) {
            return Ok(self.builder.push(Op::Const(*v)));
        }
        if name == "pi" {
            return Ok(self.builder.push(Op::Const(std::f64::consts::PI)));
        }
        if let Some(i) = n.parameters.iter().position(|s| s == name) {
            // constant in time: the same input in point and endpoint expressions
            return Ok(self.builder.push(Op::Input(3, i as u32)));
        }
        let state = n.states.iter().position(|s| s == name);
        let control = n.controls.iter().position(|s| s == name);
        let definition = n.definitions.iter().position(|d| d.0 == name);
        match visible {
            Some(_) if n.absent.iter().any(|a| a == name) => {
                return err(column, format!(
                    "'{name}' is not in {} (its uses leaves it out); add '{name}' to the phase's uses, or leave it out of this expression",
                    n.absent_in
                ));
            }
            Some(v) => {
                if name == "t" {
                    return Ok(self.builder.push(Op::Input(0, 0)));
                }
                if let Some(i) = state {
                    return Ok(self.builder.push(Op::Input(1, i as u32)));
                }
                if let Some(i) = control {
                    return Ok(self.builder.push(Op::Input(2, i as u32)));
                }
                if let Some(i) = definition {
                    if i >= v {
                        return err(column, format!(
                            "definition '{name}' is used before it is defined (model.definitions[{i}]); a definition may use only the definitions listed before it"
                        ));
                    }
                    return self.definition(i);
                }
                if name == "tf" {
                    return err(column, "'tf' is available only in the objective's endpoint terms and in boundary constraints; use t for the current time");
                }
            }
            None => {
                if name == "tf" {
                    let last = self.names.phases.len().max(1) - 1;
                    return Ok(self.builder.push(Op::Input(2, last as u32)));
                }
                if state.is_some() {
                    return err(
                        column,
                        format!(
                        "state '{name}' needs a time here: write initial({name}) or final({name})"
                    ),
                    );
                }
                if control.is_some() || definition.is_some() || name == "t" {
                    return err(column, format!(
                        "'{name}' depends on time, states or controls and is not available in an endpoint expression; use initial(x), final(x), tf and constants, or integral(...) in the objective"
                    ));
                }
            }
        }
        if n.tables.iter().any(|t| t.0 == name) || function1(name).is_some() {
            return err(
                column,
                format!("'{name}' is a function; call it as {name}(...)"),
            );
        }
        err(
            column,
            format!(
                "unknown name '{name}'; defined names are {}",
                self.known_names(visible)
            ),
        )
    }

    fn expr(&mut self, e: &Expr, visible: Option<usize>) -> Result<u32, CompileError> {
        match e {
            Expr::Number(v) => Ok(self.builder.push(Op::Const(*v))),
            Expr::Name { name, column } => self.name(name, *column, visible),
            Expr::Neg(a) => {
                let a = self.expr(a, visible)?;
                Ok(self.builder.push(Op::Neg(a)))
            }
            Expr::Binary(op, a, b) => {
                let a = self.expr(a, visible)?;
                let b = self.expr(b, visible)?;
                Ok(self.builder.push(match op {
                    BinaryOp::Add => Op::Add(a, b),
                    BinaryOp::Sub => Op::Sub(a, b),
                    BinaryOp::Mul => Op::Mul(a, b),
                    BinaryOp::Div => Op::Div(a, b),
                    BinaryOp::Pow => Op::Pow(a, b),
                }))
            }
            Expr::Call { name, args, column } => self.call(name, args, *column, visible),
        }
    }

    fn call(
        &mut self,
        name: &str,
        args: &[Expr],
        column: usize,
        visible: Option<usize>,
    ) -> Result<u32, CompileError> {
        let arity = |k: usize| -> Result<(), CompileError> {
            if args.len() != k {
                return err(
                    column,
                    format!(
                        "'{name}' takes {k} argument{}, got {}",
                        if k == 1 { "" } else { "s" },
                        args.len()
                    ),
                );
            }
            Ok(())
        };
        if name == "tf" {
            if visible.is_some() {
                return err(
                    column,
                    "tf(...) is available only in the objective and in boundary constraints",
                );
            }
            arity(1)?;
            let j = self.phase_index(&args[0], column)?;
            return Ok(self.builder.push(Op::Input(2, j as u32)));
        }
        if name == "initial" || name == "final" {
            if visible.is_some() {
                return err(
                    column,
                    format!(
                    "{name}(...) is available only in the objective and in boundary constraints"
                ),
                );
            }
            if args.len() != 2 {
                arity(1)?;
            }
            let source = if name == "initial" { 0 } else { 1 };
            let phases = self.names.phases.len().max(1);
            let phase = match args.get(1) {
                Some(a) => self.phase_index(a, column)?,
                None if name == "initial" => 0,
                None => phases - 1,
            };
            let nx = self.names.states.len();
            if let Expr::Name { name: s, column: c } = &args[0] {
                if let Some(i) = self.names.states.iter().position(|x| x == s) {
                    let input = phase * nx + i;
                    return Ok(self.builder.push(Op::Input(source, input as u32)));
                }
                if self.names.parameters.contains(s) {
                    return err(
                        *c,
                        format!(
                            "'{s}' is a static parameter, constant in time: write {s} instead of {name}({s})"
                        ),
                    );
                }
                return err(
                    *c,
                    format!(
                        "{name}(...) takes a state name; '{s}' is not a state (states are {})",
                        self.names.states.join(", ")
                    ),
                );
            }
            return err(column, format!("{name}(...) takes a state name"));
        }
        if name == "integral" {
            return err(column, "integral(...) may appear only as a term of the objective (a sum of terms, each optionally multiplied by a constant)");
        }
        if let Some(f) = function1(name) {
            arity(1)?;
            let a = self.expr(&args[0], visible)?;
            return Ok(self.builder.push(Op::Call(f, a)));
        }
        if matches!(name, "atan2" | "min" | "max") {
            arity(2)?;
            let a = self.expr(&args[0], visible)?;
            let b = self.expr(&args[1], visible)?;
            return Ok(self.builder.push(match name {
                "atan2" => Op::Atan2(a, b),
                "min" => Op::Min(a, b),
                _ => Op::Max(a, b),
            }));
        }
        if let Some((_, table)) = self.names.tables.iter().find(|t| t.0 == name) {
            return match *table {
                TableRef::One(i) => {
                    arity(1)?;
                    let a = self.expr(&args[0], visible)?;
                    Ok(self.builder.push(Op::Table1(i, a)))
                }
                TableRef::Two(i) => {
                    arity(2)?;
                    let a = self.expr(&args[0], visible)?;
                    let b = self.expr(&args[1], visible)?;
                    Ok(self.builder.push(Op::Table2(i, a, b)))
                }
            };
        }
        let tables: Vec<&str> = self.names.tables.iter().map(|t| t.0.as_str()).collect();
        err(column, format!(
            "unknown function '{name}'; functions are sin, cos, tan, asin, acos, atan, atan2, exp, log, sqrt, abs, tanh, min, max{}{}",
            if tables.is_empty() { "" } else { " and the tables " },
            tables.join(", ")
        ))
    }
}
