//! The sweep's cases, each with the problem it solves, and the warm-start tree.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::json_pointer::set_pointer;
use crate::sweep_file::{SweepError, SweepFile};

/// Where a case starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WarmStart {
    /// From the solution of the nearest solved case (continuation).
    #[default]
    Nearest,
    /// From the base problem's guess.
    None,
}

impl WarmStart {
    /// The sweep file's spelling: `nearest` or `none`.
    pub fn as_str(self) -> &'static str {
        match self {
            WarmStart::Nearest => "nearest",
            WarmStart::None => "none",
        }
    }
}

/// One case: its overrides and the bundled problem they make.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepCase {
    /// Position in the sweep (0-based, in the order of the sweep file).
    pub index: usize,
    /// `case-0007` (zero-padded to the width of the last index): the result file's stem.
    pub name: String,
    /// JSON Pointer -> value.
    pub overrides: BTreeMap<String, Value>,
    /// The base problem with the overrides applied (self-contained: no file references).
    pub problem: Value,
    /// The case whose solution starts this one (`warm_start: nearest`); `None` for the first
    /// case and without warm starts. If that case did not converge, its own start is used,
    /// up to the base guess.
    pub parent: Option<usize>,
}

/// `--shard K/M`: the K-th (1-based) of M parts of the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1..=count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `K/M` (1 <= K <= M).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (k, m) = text
            .split_once('/')
            .ok_or_else(|| format!("'{text}' is not K/M; write e.g. 2/8 for the second of 8"))?;
        let (k, m) = (
            k.trim()
                .parse::<usize>()
                .map_err(|e| format!("'{k}': {e}"))?,
            m.trim()
                .parse::<usize>()
                .map_err(|e| format!("'{m}': {e}"))?,
        );
        if m == 0 || k == 0 || k > m {
            return Err(format!("{k}/{m}: K must be in 1..=M and M at least 1"));
        }
        Ok(Shard { index: k, count: m })
    }
}

/// A case that moves a fixed boundary value (`/initial/h`, `/final/V/value`) moves the base
/// guess's stated endpoint of that state with it (`guess.final.V`), unless the case sets
/// that endpoint itself: the base guess's endpoint is where the base problem's boundary
/// value was, and would otherwise lie outside the case's bounds.
fn move_guess_endpoints(problem: &mut Value, overrides: &BTreeMap<String, Value>) {
    for (pointer, value) in overrides {
        let Some(v) = value
            .as_f64()
            .or_else(|| value.get("value").and_then(Value::as_f64))
        else {
            continue;
        };
        let parts: Vec<&str> = pointer.trim_start_matches('/').split('/').collect();
        let (section, state) = match parts.as_slice() {
            [s @ ("initial" | "final"), state] | [s @ ("initial" | "final"), state, "value"] => {
                (*s, *state)
            }
            _ => continue,
        };
        let guess_pointer = format!("/guess/{section}/{state}");
        if overrides.contains_key(&guess_pointer) {
            continue;
        }
        if let Some(slot) = problem.pointer_mut(&guess_pointer) {
            if slot.is_number() {
                *slot = Value::from(v);
            }
        }
    }
}

/// The cases of a sweep with the warm-start tree.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepPlan {
    /// Name of the sweep.
    pub name: String,
    /// Directory relative paths of the problems resolve against (the base problem's).
    pub base_dir: PathBuf,
    /// Where cases start.
    pub warm_start: WarmStart,
    /// The cases, in the order of the sweep file.
    pub cases: Vec<SweepCase>,
    /// The cases in depth-first order of the warm-start tree (a parent before its
    /// children): the order the engines start them in and the order shards are cut from.
    pub order: Vec<usize>,
}

impl SweepPlan {
    /// Builds the plan of `file`, whose relative paths are relative to `dir`.
    pub fn new(file: &SweepFile, dir: &Path) -> Result<SweepPlan, SweepError> {
        let (base, base_dir) = match &file.base {
            Value::String(path) => {
                let path = dir.join(path);
                let bundle = ascent_problem::bundle_problem(&path).map_err(|e| {
                    SweepError::new("base", format!("{}: {e}", path.display()))
                })?;
                (bundle, path.parent().map(Path::to_path_buf).unwrap_or_default())
            }
            Value::Object(_) => {
                let mut bundle = file.base.clone();
                let name = if file.name.is_empty() { "sweep" } else { &file.name };
                ascent_problem::bundle_value(&mut bundle, dir, name).map_err(|e| {
                    SweepError::new(
                        if e.path.is_empty() { "base".to_string() } else { format!("base.{}", e.path) },
                        e.message,
                    )
                })?;
                (bundle, dir.to_path_buf())
            }
            _ => {
                return Err(SweepError::new(
                    "base",
                    "give the base problem as a file path (relative to the sweep file) or as a problem object",
                ))
            }
        };
        let overrides = file.expanded_cases();
        let width = overrides.len().saturating_sub(1).to_string().len().max(4);
        let mut cases = Vec::with_capacity(overrides.len());
        for (index, o) in overrides.into_iter().enumerate() {
            let mut problem = base.clone();
            for (pointer, value) in &o {
                set_pointer(&mut problem, pointer, value.clone())
                    .map_err(|e| SweepError::new(format!("cases[{index}].{pointer}"), e))?;
            }
            move_guess_endpoints(&mut problem, &o);
            cases.push(SweepCase {
                index,
                name: format!("case-{index:0width$}"),
                overrides: o,
                problem,
                parent: None,
            });
        }
        let name = if file.name.is_empty() {
            base.get("name")
                .and_then(Value::as_str)
                .unwrap_or("sweep")
                .to_string()
        } else {
            file.name.clone()
        };
        let mut plan = SweepPlan {
            name,
            base_dir,
            warm_start: file.warm_start,
            cases,
            order: Vec::new(),
        };
        plan.build_tree(&base);
        Ok(plan)
    }

    /// Parents by nearest earlier case (cases sorted by their distance to the base
    /// problem), then the depth-first order.
    fn build_tree(&mut self, base: &Value) {
        let n = self.cases.len();
        if self.warm_start == WarmStart::None || n < 2 {
            self.order = (0..n).collect();
            return;
        }
        let pointers: Vec<&String> = {
            let mut p: Vec<&String> = self.cases.iter().flat_map(|c| c.overrides.keys()).collect();
            p.sort();
            p.dedup();
            p
        };
        // each case's coordinate along each pointer: its value there (numbers, scaled by the
        // span of the sweep's values) or, for other values, the value itself
        let at = |problem: &Value, p: &str| problem.pointer(p).cloned().unwrap_or(Value::Null);
        let spans: Vec<f64> = pointers
            .iter()
            .map(|p| {
                let values = self
                    .cases
                    .iter()
                    .map(|c| at(&c.problem, p))
                    .chain([at(base, p)])
                    .filter_map(|v| v.as_f64());
                let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
                if hi > lo {
                    hi - lo
                } else {
                    1.0
                }
            })
            .collect();
        let coordinates =
            |problem: &Value| -> Vec<Value> { pointers.iter().map(|p| at(problem, p)).collect() };
        let distance = |a: &[Value], b: &[Value]| -> f64 {
            a.iter()
                .zip(b)
                .zip(&spans)
                .map(|((x, y), span)| match (x.as_f64(), y.as_f64()) {
                    (Some(x), Some(y)) => ((x - y) / span).powi(2),
                    _ => f64::from(u8::from(x != y)),
                })
                .sum()
        };
        let points: Vec<Vec<Value>> = self.cases.iter().map(|c| coordinates(&c.problem)).collect();
        let origin = coordinates(base);
        let mut by_distance: Vec<usize> = (0..n).collect();
        let to_base: Vec<f64> = points.iter().map(|p| distance(p, &origin)).collect();
        by_distance.sort_by(|&a, &b| to_base[a].total_cmp(&to_base[b]).then(a.cmp(&b)));
        for k in 1..n {
            let case = by_distance[k];
            let parent = by_distance[..k]
                .iter()
                .copied()
                .min_by(|&a, &b| {
                    distance(&points[case], &points[a])
                        .total_cmp(&distance(&points[case], &points[b]))
                })
                .expect("k >= 1");
            self.cases[case].parent = Some(parent);
        }
        // depth-first from the root, children in the order they were attached
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &case in &by_distance[1..] {
            let p = self.cases[case]
                .parent
                .expect("every case but the root has a parent");
            children[p].push(case);
        }
        let mut stack = vec![by_distance[0]];
        while let Some(case) = stack.pop() {
            self.order.push(case);
            stack.extend(children[case].iter().rev());
        }
    }

    /// The cases of `shard`: a contiguous part of [`SweepPlan::order`], so that a shard needs
    /// few cases of other shards as warm starts. Returns (the shard's cases, the cases it
    /// solves: its own and the ancestors they start from, parents first).
    pub fn shard(&self, shard: Option<Shard>) -> (Vec<usize>, Vec<usize>) {
        let n = self.order.len();
        let (start, end) = match shard {
            None => (0, n),
            Some(s) => ((s.index - 1) * n / s.count, s.index * n / s.count),
        };
        let members: Vec<usize> = self.order[start..end].to_vec();
        let mut needed = vec![false; self.cases.len()];
        for &m in &members {
            let mut c = Some(m);
            while let Some(i) = c {
                if needed[i] {
                    break;
                }
                needed[i] = true;
                c = self.cases[i].parent;
            }
        }
        let solves = self.order.iter().copied().filter(|&i| needed[i]).collect();
        let mut members = members;
        members.sort_unstable();
        (members, solves)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn brachistochrone() -> Value {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../problems/benchmarks/brachistochrone.json");
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    fn plan(cases: Value, warm_start: &str) -> SweepPlan {
        let file = SweepFile::from_value(json!({
            "base": brachistochrone(), "cases": cases, "warm_start": warm_start
        }))
        .unwrap();
        SweepPlan::new(&file, Path::new(".")).unwrap()
    }

    #[test]
    fn a_moved_boundary_value_moves_the_guess_endpoint_unless_the_case_sets_it() {
        let p = plan(
            json!([{"/final/x": 2.0}, {"/final/x": 3.0, "/guess/final/x": 2.5}, {"/initial/v": {"value": 1.5}}]),
            "none",
        );
        assert_eq!(p.cases[0].problem["guess"]["final"]["x"], json!(2.0));
        assert_eq!(p.cases[1].problem["guess"]["final"]["x"], json!(2.5));
        // the base guess states no initial v: nothing is added
        assert!(p.cases[2].problem["guess"].get("initial").is_none());
    }

    #[test]
    fn each_case_warm_starts_from_its_nearest_earlier_neighbour_and_shards_partition_the_order() {
        // distances to the base (x_f = 1): 0.1, 3, 0.2, 2.9; the tree is a chain
        // 0 -> 2 -> 3 -> 1 by nearest earlier case in that order
        let p = plan(
            json!([{"/final/x": 1.1}, {"/final/x": 4.0}, {"/final/x": 1.2}, {"/final/x": 3.9}]),
            "nearest",
        );
        let parents: Vec<Option<usize>> = p.cases.iter().map(|c| c.parent).collect();
        assert_eq!(parents, [None, Some(3), Some(0), Some(2)]);
        assert_eq!(p.order, [0, 2, 3, 1]);
        let mut all = Vec::new();
        for k in 1..=3 {
            let (members, solves) = p.shard(Some(Shard { index: k, count: 3 }));
            // a shard solves its members' ancestors first, for their warm starts
            for &m in &members {
                let mut a = p.cases[m].parent;
                while let Some(i) = a {
                    assert!(solves.contains(&i));
                    a = p.cases[i].parent;
                }
            }
            all.extend(members);
        }
        all.sort();
        assert_eq!(all, [0, 1, 2, 3]);
        let cold = plan(json!([{"/final/x": 1.1}, {"/final/x": 4.0}]), "none");
        assert!(cold.cases.iter().all(|c| c.parent.is_none()));
    }
}
