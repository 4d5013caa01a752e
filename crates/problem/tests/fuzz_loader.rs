//! Structure-aware fuzzing of the problem loader and the expression compiler: problem files
//! generated from a grammar (a valid base problem with tables, definitions, a static
//! parameter, path and boundary constraints, then mutated: expressions drawn from the
//! expression grammar with token-level damage, keys deleted, values replaced by other JSON
//! types and extreme numbers, tables made inconsistent, the text truncated or given a
//! byte-order mark). Each case is parsed and compiled; a problem that loads is evaluated at
//! random points (dynamics on f64 and on dual numbers, path and boundary constraints, Mayer
//! term) and once through the transcription at its guess. The property: no input panics and
//! none takes 10 s (docs/problem-format.md, "Fuzzing").
//!
//! CI runs 20,000 cases (`the_loader_survives_generated_problems`); the full run:
//!
//! ```sh
//! ASCENT_FUZZ_CASES=1000000 cargo test --release -p ascent-problem --test fuzz_loader \
//!     -- --ignored --nocapture
//! ```
//!
//! `ASCENT_FUZZ_SEED` picks another deterministic sequence; a failing case prints its index
//! and its file text; `ASCENT_FUZZ_ERRORS=1` prints the error each rejected case gets.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

use ascent_problem::{compile_problem, parse_problem_file, CompiledProblem};
use ascent_shooting::{OcpModel, Transcription};
use num_dual::Dual64;
use serde_json::{json, Value};

/// SplitMix64 (Steele, Lea & Flood 2014): a deterministic stream of choices.
struct Choices(u64);

impl Choices {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Numbers: the first nine are valid, the rest probe the lexer.
const NUMBERS: &[&str] = &[
    "0", "1", "2", "0.5", "-1", "1e308", "1e-308", "3.0e+2", "6.02e23", "1e999", ".5", "5.", "00",
    "1e", "1.2.3",
];
const VALID_NUMBERS: usize = 9;
/// Names at a point: the first seven are defined in the base problem's model.
const POINT_NAMES: &[&str] = &[
    "x", "v", "u", "p", "q", "g", "d", "t", "tf", "pi", "rho", "unknown", "sin", "integral",
    "initial", "final",
];
const VALID_NAMES: usize = 7;
const FUNCTIONS: &[&str] = &[
    "sqrt", "exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "tanh", "abs", "atan2",
    "min", "max", "rho", "drag", "integral", "initial", "final", "nosuch",
];
const OPERATORS: &[&str] = &["+", "-", "*", "/", "^", "**", "<", "<=", "==", "%", ","];
const DAMAGE: &[&str] = &[
    "(", ")", ",", "*", "**", "<", "@", "#", "é", "\u{0}", " ", "\t", "e", ".", "1e", "--", "^^",
    "\u{feff}", "()", "x(", "\"",
];

/// An expression from the grammar (depth-limited), then damaged sometimes.
fn expression(c: &mut Choices, depth: usize) -> String {
    let e = expression_tree(c, depth);
    if !c.chance(15) {
        return e;
    }
    let mut chars: Vec<char> = e.chars().collect();
    let at = c.below(chars.len() + 1);
    match c.below(3) {
        0 => {
            let d: Vec<char> = c.pick(DAMAGE).chars().collect();
            chars.splice(at..at, d);
        }
        1 if at < chars.len() => {
            chars.remove(at);
        }
        _ => chars.truncate(at),
    }
    chars.into_iter().collect()
}

fn expression_tree(c: &mut Choices, depth: usize) -> String {
    if depth == 0 || c.chance(30) {
        // mostly valid leaves, so that many generated problems reach the compiler and the
        // evaluation; the rest probe the lexer and the name resolution
        let (list, valid) = if c.chance(50) {
            (NUMBERS, VALID_NUMBERS)
        } else {
            (POINT_NAMES, VALID_NAMES)
        };
        return if c.chance(90) {
            list[c.below(valid)].to_string()
        } else {
            c.pick(list).to_string()
        };
    }
    match c.below(5) {
        0 => format!("-{}", expression_tree(c, depth - 1)),
        1 => format!("({})", expression_tree(c, depth - 1)),
        2 => {
            let name = if c.chance(95) {
                *c.pick(&FUNCTIONS[..15])
            } else {
                *c.pick(FUNCTIONS)
            };
            let arity = if c.chance(80) {
                match name {
                    "atan2" | "min" | "max" | "drag" => 2,
                    _ => 1,
                }
            } else {
                c.below(4)
            };
            let args: Vec<String> = (0..arity).map(|_| expression_tree(c, depth - 1)).collect();
            format!("{name}({})", args.join(", "))
        }
        _ => format!(
            "{} {} {}",
            expression_tree(c, depth - 1),
            if c.chance(90) {
                *c.pick(&OPERATORS[..5])
            } else {
                *c.pick(OPERATORS)
            },
            expression_tree(c, depth - 1)
        ),
    }
}

/// A valid problem: two states, one control, a static parameter, a 1-D and a 2-D table,
/// definitions, a path and a boundary constraint, an objective with both parts.
fn base_problem() -> Value {
    json!({
        "name": "fuzz",
        "model": {
            "states": [
                {"name": "x", "unit": "m", "lower": -10, "upper": 10},
                {"name": "v", "unit": "m/s", "scale": 2}
            ],
            "controls": [{"name": "u", "unit": "m/s^2", "lower": -1, "upper": 1}],
            "static_parameters": [{"name": "p", "unit": "1", "lower": 0, "upper": 2, "guess": 1}],
            "constants": {"g": {"value": 9.81, "unit": "m/s^2"}},
            "tables": [
                {"name": "rho", "x": [0.0, 1.0, 2.0, 3.0], "values": [1.0, 0.5, 0.25, 0.125]},
                {"name": "drag", "x": [0.0, 1.0, 2.0], "y": [0.0, 1.0],
                 "values": [[0.0, 1.0], [1.0, 2.0], [2.0, 3.0]], "interpolation": "bilinear"}
            ],
            "definitions": [
                {"name": "q", "expr": "0.5 * rho(x) * v^2"},
                {"name": "d", "expr": "drag(x, v) * p"}
            ],
            "dynamics": {"x": "v", "v": "u - q * 0.01 - d * 0.01"}
        },
        "path_constraints": [{"name": "load", "expr": "q + u", "upper": 100}],
        "boundary_constraints": [{"expr": "final(x) - initial(x)", "lower": 0}],
        "initial": {"x": 0, "v": 0},
        "final": {"x": 1, "v": {"lower": -1, "upper": 1}},
        "final_time": {"lower": 0.5, "upper": 5, "guess": 2},
        "objective": {"minimize": "final(v)^2 + p^2 + integral(u^2)"},
        "transcription": {"intervals": 8}
    })
}

/// The JSON paths (object keys and array indices) of every value in `v`.
fn paths(v: &Value, here: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => {
            for (k, sub) in m {
                here.push(Value::String(k.clone()));
                paths(sub, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, sub) in a.iter().enumerate() {
                here.push(Value::from(i));
                paths(sub, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

fn at_path<'v>(v: &'v mut Value, path: &[Value]) -> &'v mut Value {
    path.iter().fold(v, |v, key| match key {
        Value::String(k) => &mut v[k.as_str()],
        Value::Number(i) => &mut v[i.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

fn random_value(c: &mut Choices) -> Value {
    match c.below(12) {
        0 => Value::Null,
        1 => Value::Bool(c.chance(50)),
        2 => json!(-1),
        3 => json!(0),
        4 => json!(1e308),
        5 => json!(-1e-300),
        6 => json!(c.below(100_000)),
        7 => json!(c.unit() * 10.0 - 5.0),
        8 => Value::String(expression(c, 3)),
        9 => json!([]),
        10 => json!({}),
        _ => json!([1, "x", null, {"name": "y"}]),
    }
}

/// One generated problem file's text.
fn generated_problem(c: &mut Choices) -> String {
    let mut p = base_problem();
    // expressions from the grammar
    let expression_fields: &[&[&str]] = &[
        &["model", "dynamics", "x"],
        &["model", "dynamics", "v"],
        &["objective", "minimize"],
    ];
    for f in expression_fields {
        if c.chance(40) {
            let mut v = &mut p;
            for k in *f {
                v = &mut v[*k];
            }
            *v = Value::String(expression(c, 4));
        }
    }
    for (section, key) in [
        ("model", "definitions"),
        ("path_constraints", ""),
        ("boundary_constraints", ""),
    ] {
        let list = if key.is_empty() {
            &mut p[section]
        } else {
            &mut p[section][key]
        };
        if let Some(items) = list.as_array_mut() {
            for item in items.iter_mut() {
                if c.chance(40) {
                    item["expr"] = Value::String(expression(c, 4));
                }
            }
        }
    }
    // structural mutations
    for _ in 0..c.below(4) {
        let mut all = Vec::new();
        paths(&p, &mut Vec::new(), &mut all);
        let path = c.pick(&all[1..]).clone();
        let (last, parent_path) = path.split_last().unwrap();
        match c.below(4) {
            0 => {
                let parent = at_path(&mut p, parent_path);
                match (parent, last) {
                    (Value::Object(m), Value::String(k)) => {
                        m.remove(k);
                    }
                    (Value::Array(a), Value::Number(i)) => {
                        a.remove(i.as_u64().unwrap() as usize);
                    }
                    _ => {}
                }
            }
            1 => {
                let parent = at_path(&mut p, parent_path);
                if let Value::Array(a) = parent {
                    let copy = a[last.as_u64().unwrap() as usize].clone();
                    a.push(copy);
                }
            }
            2 => {
                let parent = at_path(&mut p, parent_path);
                if let Value::Object(m) = parent {
                    let key = c.pick(&[
                        "lower", "upper", "scale", "guess", "unit", "bogus", "expr", "value",
                    ]);
                    m.insert(key.to_string(), random_value(c));
                }
            }
            _ => *at_path(&mut p, &path) = random_value(c),
        }
    }
    if c.chance(10) {
        p["transcription"] = json!({
            "intervals": c.below(40),
            "controls": c.pick(&["constant", "linear", "cubic"]),
            "integrator": c.pick(&[json!({"rk4": {"steps": 0}}), json!("dopri5"), json!({"rk4": {"steps": 2}}), json!("euler")]),
        });
    }
    let mut text = if c.chance(50) {
        serde_json::to_string(&p).unwrap()
    } else {
        serde_json::to_string_pretty(&p).unwrap()
    };
    if c.chance(3) {
        text = format!("\u{feff}{text}");
    }
    if c.chance(3) {
        let mut cut = c.below(text.len() + 1);
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
    }
    text
}

/// Evaluates a problem that loaded: the model's functions at random points on f64 and dual
/// numbers, and the transcription once at the guess (small grids only).
fn exercise(problem: &CompiledProblem, c: &mut Choices) {
    let m = &problem.problem.model;
    let (nx, nu, np) = (m.state_dim(), m.control_dim(), m.parameter_dim());
    for _ in 0..3 {
        let mut r = |scale: f64| (c.unit() * 2.0 - 1.0) * scale;
        let t = r(10.0);
        let x: Vec<f64> = (0..nx).map(|_| r(20.0)).collect();
        let u: Vec<f64> = (0..nu).map(|_| r(2.0)).collect();
        let p: Vec<f64> = (0..np).map(|_| r(3.0)).collect();
        let mut dx = vec![0.0; nx + 1];
        let _ = m.dynamics_and_running_cost(
            t,
            &x,
            &u,
            &p,
            &mut dx[..nx + usize::from(m.has_running_cost())],
        );
        let xd: Vec<Dual64> = x.iter().map(|v| Dual64::from(*v).derivative()).collect();
        let ud: Vec<Dual64> = u.iter().map(|v| Dual64::from(*v)).collect();
        let pd: Vec<Dual64> = p.iter().map(|v| Dual64::from(*v)).collect();
        let mut dxd = vec![Dual64::from(0.0); nx];
        let _ = m.dynamics(Dual64::from(t), &xd, &ud, &pd, &mut dxd);
        let mut path = vec![0.0; m.path_dim()];
        m.path_constraints(t, &x, &u, &p, &mut path);
        let mut boundary = vec![0.0; m.boundary_dim()];
        m.boundary_constraints(&x, &x, t.abs(), &p, &mut boundary);
        let _ = m.mayer_cost(&x, &x, t.abs(), &p);
        let _ = m.explain_non_finite(t, &x, &u, &p);
        let _ = m.definition_values(t, &x, &u, &p);
    }
    if problem.options.transcription.intervals <= 50 {
        if let Ok(mut tr) = Transcription::new(
            m,
            problem.problem.bounds.clone(),
            problem.problem.final_time,
            problem.problem.scaling.clone(),
            problem.options.transcription.clone(),
        ) {
            if let Ok(nodes) = tr.guess_nodes(&problem.guess) {
                let _ = tr.evaluate_at(&nodes);
            }
        }
    }
}

struct Report {
    cases: usize,
    loaded: usize,
    panics: Vec<(usize, String, String)>,
    slow: Vec<(usize, Duration)>,
}

fn run(cases: usize, seed: u64) -> Report {
    let base = std::env::temp_dir().join(format!("ascent-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut report = Report {
        cases: 0,
        loaded: 0,
        panics: Vec::new(),
        slow: Vec::new(),
    };
    let show_errors = std::env::var_os("ASCENT_FUZZ_ERRORS").is_some();
    let mut c = Choices(seed);
    for case in 0..cases {
        let text = generated_problem(&mut c);
        let mut evaluation = Choices(c.next());
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let loaded =
                parse_problem_file(&text).and_then(|file| compile_problem(&file, Path::new(&base)));
            let problem = match loaded {
                Ok(problem) => problem,
                Err(e) => {
                    if show_errors {
                        println!("case {case}: {e}");
                    }
                    return None;
                }
            };
            exercise(&problem, &mut evaluation);
            Some(())
        }));
        let took = start.elapsed();
        report.cases += 1;
        match outcome {
            Ok(Some(())) => report.loaded += 1,
            Ok(None) => {}
            Err(payload) => {
                let message = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                report.panics.push((case, message, text.clone()));
            }
        }
        if took > Duration::from_secs(10) {
            report.slow.push((case, took));
        }
    }
    std::panic::set_hook(previous);
    report
}

fn check(report: &Report) {
    println!(
        "fuzz: {} cases, {} loaded and evaluated, {} panics, {} over 10 s",
        report.cases,
        report.loaded,
        report.panics.len(),
        report.slow.len()
    );
    if let Some((case, message, text)) = report.panics.first() {
        panic!(
            "case {case} panicked: {message}\n{text}\n({} panics in all)",
            report.panics.len()
        );
    }
    assert!(report.slow.is_empty(), "slow cases: {:?}", report.slow);
}

fn seed() -> u64 {
    std::env::var("ASCENT_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20261222)
}

#[test]
fn the_loader_survives_generated_problems() {
    let report = run(20_000, seed());
    check(&report);
    // the generator reaches the compiler and the evaluation, not only the parser
    assert!(
        report.loaded > 1_000,
        "only {} problems loaded",
        report.loaded
    );
}

#[test]
#[ignore = "the full run: ASCENT_FUZZ_CASES=1000000 cargo test --release -p ascent-problem --test fuzz_loader -- --ignored --nocapture"]
fn the_loader_survives_a_million_generated_problems() {
    let cases = std::env::var("ASCENT_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    check(&run(cases, seed()));
}
