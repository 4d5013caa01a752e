//! Both methods on both problems: the energy-state paths and the full-dynamic solutions
//! (from the energy-state guess and from a plain guess), with the measured features.

use std::path::PathBuf;
use std::time::Instant;

use ascent_energy_state::{
    energy_state_analysis_reporting, paper_data, EnergyStateOptions, EnergyStateResult, Mission,
    ANALYSIS_STAGES,
};
use ascent_shooting::{solve, InitialGuess, MeshRefinement, OcpSolution};
use serde::Serialize;

use crate::ssto_problem::{
    energy_state_guess, load_embedded_ssto_problem, load_embedded_ssto_problem_edited,
    load_ssto_problem, load_ssto_problem_edited,
};
use crate::trajectory_features::{
    final_climb, initial_segment, speed_leaving_floor, AscentSamples, FinalClimb, InitialSegment,
};

/// One of the paper's two problems.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ProblemKind {
    /// Maximize the final weight.
    MinFuel,
    /// Minimize the flight time (h >= the altitude floor).
    MinTime,
}

impl ProblemKind {
    /// The name used on the command line and in files: `min-fuel`, `min-time`.
    pub fn name(&self) -> &'static str {
        match self {
            ProblemKind::MinFuel => "min-fuel",
            ProblemKind::MinTime => "min-time",
        }
    }

    /// The problem file name: `ssto-min-fuel.json`, `ssto-min-time.json`.
    pub fn file_name(&self) -> String {
        format!("ssto-{}.json", self.name())
    }

    /// Parses `min-fuel` or `min-time`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "min-fuel" => Some(ProblemKind::MinFuel),
            "min-time" => Some(ProblemKind::MinTime),
            _ => None,
        }
    }
}

/// What to compare.
#[derive(Clone, Debug)]
pub struct CompareOptions {
    /// Directory of `ssto-min-fuel.json` and `ssto-min-time.json` (the full-dynamic problems,
    /// built-in vehicle; their vehicle is also the energy-state analysis's); `None` for the
    /// copies of the repository's files compiled into the binary.
    pub problem_dir: Option<PathBuf>,
    /// The mission (the paper's by default); the problem files must fly the same.
    pub mission: Mission,
    /// Energy-state options.
    pub energy_state: EnergyStateOptions,
    /// The problems to run.
    pub problems: Vec<ProblemKind>,
    /// Mesh refinement of each reported solution to this tolerance (dimensionless error
    /// estimate, docs/shooting.md), reported next to the N = 50 result; `None` skips it.
    pub refinement_tolerance: Option<f64>,
    /// With the minimum-fuel problem: also solve `ssto-min-fuel-zoom.json` (a powered phase
    /// and an engine-off zoom, [`ZoomComparison`]) when it is in `problem_dir` (or compiled
    /// in).
    pub zoom: bool,
}

/// The file of the minimum-fuel problem with an engine-off zoom phase.
pub const ZOOM_PROBLEM_FILE: &str = "ssto-min-fuel-zoom.json";

/// Where the paper's minimum-fuel zoom starts (Schmidt & Hermann, Fig. 6): about
/// 145,000 ft at 24,600 ft/s.
pub const PAPER_ZOOM_START: (f64, f64) = (145_000.0, 24_600.0);

/// The minimum-fuel problem with a powered phase and an engine-off zoom
/// (`problems/ssto-min-fuel-zoom.json`), the switch chosen by the optimizer, and the same
/// problem with the zoom made to start at the paper's point (units in the names).
#[derive(Clone, Debug, Serialize)]
pub struct ZoomComparison {
    /// The two-phase solve from the file's guess.
    pub solve: FullSolve,
    /// Where the zoom phase starts and how long it lasts.
    pub zoom_start_time_s: f64,
    pub zoom_duration_s: f64,
    pub zoom_start_altitude_ft: f64,
    pub zoom_start_velocity_ft_per_s: f64,
    /// The one-phase minimum-fuel solution from the same (file) guess, for comparison.
    pub one_phase_final_weight_lb: Option<f64>,
    /// The zoom forced to start at [`PAPER_ZOOM_START`] (`phases[0].final`): its status,
    /// why it stopped, and its final weight when it converged.
    pub paper_start_status: String,
    pub paper_start_message: String,
    pub paper_start_final_weight_lb: Option<f64>,
}

/// The tolerance of the SSTO solutions' mesh refinement: state errors of 1e-4 of the state
/// scales (10 ft, 1 ft/s, 1e-5 rad, 10 lb).
pub const SSTO_REFINEMENT_TOLERANCE: f64 = 1e-4;

impl CompareOptions {
    /// Both problems from the files in `problem_dir`, the paper's mission.
    pub fn new(problem_dir: impl Into<PathBuf>) -> Self {
        Self {
            problem_dir: Some(problem_dir.into()),
            mission: Mission::default(),
            energy_state: EnergyStateOptions::default(),
            problems: vec![ProblemKind::MinFuel, ProblemKind::MinTime],
            refinement_tolerance: Some(SSTO_REFINEMENT_TOLERANCE),
            zoom: true,
        }
    }
}

/// One full-dynamic solve (units in the names).
#[derive(Clone, Debug, Serialize)]
pub struct FullSolve {
    /// `energy-state` or `linear`.
    pub guess: String,
    /// SQP status.
    pub status: String,
    /// Why it stopped.
    pub message: String,
    /// True for Converged or AcceptableLevel.
    pub converged: bool,
    pub iterations: usize,
    /// Wall-clock seconds (in report/timings.md, not in comparison.json, which stays the same
    /// from run to run).
    #[serde(skip)]
    pub solve_seconds: f64,
    pub fuel_lb: f64,
    pub time_s: f64,
    pub final_weight_lb: f64,
    /// Largest deviation of the DOPRI5 (1e-10) re-integration from the node states, divided
    /// by the state scales (h 1e5 ft, V 1e4 ft/s, gamma 0.1 rad, W 1e5 lb).
    pub reintegration_deviation: f64,
    /// Largest continuity defect (scaled).
    pub max_continuity_defect: f64,
    /// Largest bound violation (scaled).
    pub max_constraint_violation: f64,
    /// The dense re-integrated trajectory.
    pub trajectory: AscentSamples,
    /// Controls along `trajectory`: alpha (rad).
    pub alpha_rad: Vec<f64>,
    /// Controls along `trajectory`: phi (-).
    pub phi: Vec<f64>,
}

impl FullSolve {
    fn from_solution(guess: &str, sol: &OcpSolution, seconds: f64, initial_weight: f64) -> Self {
        let d = &sol.dense;
        let col = |i: usize| d.states.iter().map(|x| x[i]).collect::<Vec<f64>>();
        let final_weight = sol.states.last().map_or(f64::NAN, |x| x[3]);
        let converged = matches!(
            sol.status,
            ascent_sqp::SqpStatus::Converged | ascent_sqp::SqpStatus::AcceptableLevel
        );
        FullSolve {
            guess: guess.to_string(),
            status: format!("{:?}", sol.status),
            message: sol.message.clone(),
            converged,
            iterations: sol.iterations,
            solve_seconds: seconds,
            fuel_lb: initial_weight - final_weight,
            time_s: sol.final_time,
            final_weight_lb: final_weight,
            reintegration_deviation: sol.dense_deviation,
            max_continuity_defect: sol.max_continuity_defect,
            max_constraint_violation: sol.max_constraint_violation,
            trajectory: AscentSamples {
                time: d.times.clone(),
                altitude: col(0),
                velocity: col(1),
                flight_path_angle: col(2),
                weight: col(3),
            },
            alpha_rad: d.controls.iter().map(|u| u[0]).collect(),
            phi: d.controls.iter().map(|u| u[1]).collect(),
        }
    }
}

/// One mesh of the refinement (units in the names).
#[derive(Clone, Debug, Serialize)]
pub struct RefinedMesh {
    pub intervals: usize,
    pub status: String,
    pub iterations: usize,
    /// Wall-clock seconds (report/timings.md only).
    #[serde(skip)]
    pub solve_seconds: f64,
    pub fuel_lb: f64,
    pub time_s: f64,
    /// Largest error estimate of its intervals (dimensionless).
    pub max_error: f64,
    /// The control parameterization on this mesh: "constant" or "linear" (mesh refinement
    /// makes smooth piecewise-constant controls linear where that is predicted cheaper).
    pub controls: String,
}

/// The reported solution refined to a tolerance, started from it.
#[derive(Clone, Debug, Serialize)]
pub struct RefinedSolve {
    /// The tolerance (dimensionless).
    pub tolerance: f64,
    /// Every interval within the tolerance on the last mesh.
    pub tolerance_met: bool,
    /// Why the refinement stopped.
    pub message: String,
    /// The last mesh's solve.
    pub solve: FullSolve,
    /// Intervals of the last mesh.
    pub intervals: usize,
    /// The interval lengths of the last mesh (s).
    pub interval_lengths_s: Vec<f64>,
    /// Every mesh solved.
    pub meshes: Vec<RefinedMesh>,
    /// Wall-clock seconds of the whole refinement (report/timings.md only).
    #[serde(skip)]
    pub total_seconds: f64,
}

/// Measured features of the full solution that the paper describes in words.
#[derive(Clone, Debug, Serialize)]
pub struct Findings {
    /// The final climb of the full solution.
    pub final_climb: FinalClimb,
    /// The first 60 s of the full solution.
    pub initial_segment: InitialSegment,
    /// Lowest altitude (ft) and the speed at which the solution leaves it (ft/s).
    pub lowest_altitude_ft: f64,
    pub speed_leaving_lowest_altitude_ft_per_s: f64,
}

/// Both methods on one problem, next to the paper.
#[derive(Clone, Debug, Serialize)]
pub struct ProblemComparison {
    pub problem: ProblemKind,
    pub energy_state_fuel_lb: f64,
    pub energy_state_time_s: f64,
    pub energy_state_status: String,
    /// The full-dynamic solves, energy-state guess first.
    pub full: Vec<FullSolve>,
    /// Index into `full` of the reported solution (the converged one with the best
    /// objective), if any converged.
    pub reported: Option<usize>,
    pub findings: Option<Findings>,
    /// The reported solution refined to [`CompareOptions::refinement_tolerance`].
    pub refined: Option<RefinedSolve>,
    pub paper_energy_state_fuel_lb: f64,
    pub paper_energy_state_time_s: f64,
    pub paper_full_fuel_lb: f64,
    pub paper_full_time_s: f64,
}

impl ProblemComparison {
    /// The reported full solution.
    pub fn reported_solve(&self) -> Option<&FullSolve> {
        self.reported.map(|i| &self.full[i])
    }
}

/// The whole comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub vehicle_name: String,
    /// Shooting intervals and integrator of each problem file, as text.
    pub transcription: String,
    /// Wall-clock seconds of the energy-state analysis (report/timings.md only).
    #[serde(skip)]
    pub energy_state_seconds: f64,
    pub problems: Vec<ProblemComparison>,
    /// The minimum-fuel problem with a zoom phase (`None` when not run).
    pub zoom: Option<ZoomComparison>,
}

/// Everything a comparison run produced.
pub struct ComparisonRun {
    /// The serializable comparison.
    pub comparison: Comparison,
    /// The energy-state analysis (for the figures and tables).
    pub energy_state: EnergyStateResult,
    /// The vehicle of the problem files.
    pub vehicle: ascent_vehicle::VehicleParameters,
}

/// Refines `solution` of `compiled` to `tolerance`, starting from its nodes (the first mesh
/// is the file's, converged from its own optimum).
fn refine(
    compiled: &ascent_problem::CompiledProblem,
    solution: &OcpSolution,
    guess_name: &str,
    tolerance: f64,
    initial_weight: f64,
) -> Result<RefinedSolve, String> {
    let guess = InitialGuess::Trajectory {
        times: solution.node_times.clone(),
        states: solution.states.clone(),
        controls: solution.controls.clone(),
        parameters: solution.parameters.clone(),
        phase_starts: Vec::new(),
    };
    let mut options = compiled.options.clone();
    options.refinement = Some(MeshRefinement::to_tolerance(tolerance));
    let start = Instant::now();
    let sol = solve(&compiled.problem, &guess, &options, None).map_err(|e| e.to_string())?;
    let total_seconds = start.elapsed().as_secs_f64();
    let outcome = sol.refinement.clone().ok_or("no refinement outcome")?;
    let last = outcome.meshes.last().map_or(0.0, |m| m.seconds);
    let solve_summary = FullSolve::from_solution(
        &format!("refined from the {guess_name} solution"),
        &sol,
        last,
        initial_weight,
    );
    // each mesh's objective in the problem's terms: the minimized -W(tf) gives the fuel, tf
    // the time
    let minimizes_time = compiled.sense == ascent_problem::Sense::Minimize;
    let meshes = outcome
        .meshes
        .iter()
        .map(|m| RefinedMesh {
            intervals: m.intervals,
            status: format!("{:?}", m.status),
            iterations: m.iterations,
            solve_seconds: m.seconds,
            fuel_lb: if minimizes_time {
                f64::NAN
            } else {
                initial_weight + m.objective
            },
            time_s: if minimizes_time {
                m.objective
            } else {
                f64::NAN
            },
            max_error: m.max_error,
            controls: m.controls.first().map_or("constant", |c| c.word()).into(),
        })
        .collect();
    Ok(RefinedSolve {
        tolerance,
        tolerance_met: outcome.tolerance_met,
        message: outcome.message,
        intervals: sol.interval_errors.len(),
        interval_lengths_s: sol.node_times.windows(2).map(|w| w[1] - w[0]).collect(),
        solve: solve_summary,
        meshes,
        total_seconds,
    })
}

/// What a running comparison reports as it goes (a command's log and progress bar), in
/// this order: the energy-state stages, then per problem its solves and its refinement.
#[derive(Clone, Copy, Debug)]
pub enum ComparisonStep<'a> {
    /// A stage of the energy-state analysis starts (one of [`ANALYSIS_STAGES`]).
    EnergyStateStage(&'a str),
    /// The energy-state analysis ended.
    EnergyStateDone(&'a EnergyStateResult),
    /// A full-dynamic solve of `problem` from the `guess` named starts.
    SolveStarts {
        problem: ProblemKind,
        guess: &'a str,
    },
    /// That solve ended.
    SolveDone {
        problem: ProblemKind,
        solve: &'a FullSolve,
    },
    /// The mesh refinement of `problem`'s reported solution starts.
    RefinementStarts { problem: ProblemKind },
    /// It ended.
    RefinementDone {
        problem: ProblemKind,
        refined: &'a RefinedSolve,
    },
}

impl CompareOptions {
    /// The number of [`ComparisonStep`]s that start a step of work (energy-state stages,
    /// solves, refinements): the length of a progress bar.
    pub fn steps(&self) -> usize {
        let per_problem = 2 + usize::from(self.refinement_tolerance.is_some());
        let zoom = if self.runs_zoom() { 2 } else { 0 };
        ANALYSIS_STAGES.len() + per_problem * self.problems.len() + zoom
    }

    /// Whether the zoom problem is solved: asked for, with the minimum-fuel problem, and
    /// its file present (or compiled in).
    fn runs_zoom(&self) -> bool {
        self.zoom
            && self.problems.contains(&ProblemKind::MinFuel)
            && self
                .problem_dir
                .as_ref()
                .is_none_or(|dir| dir.join(ZOOM_PROBLEM_FILE).is_file())
    }
}

/// Runs the energy-state analysis and the full-dynamic solves.
pub fn run_comparison(options: &CompareOptions) -> Result<ComparisonRun, String> {
    run_comparison_reporting(options, &mut |_| {})
}

/// [`run_comparison`], calling `report` at each [`ComparisonStep`] as it happens.
pub fn run_comparison_reporting(
    options: &CompareOptions,
    report: &mut dyn FnMut(ComparisonStep),
) -> Result<ComparisonRun, String> {
    let ssto: Vec<_> = options
        .problems
        .iter()
        .map(|kind| {
            match &options.problem_dir {
                Some(dir) => load_ssto_problem(&dir.join(kind.file_name()), &options.mission),
                None => load_embedded_ssto_problem(&kind.file_name(), &options.mission),
            }
            .map(|p| (*kind, p))
        })
        .collect::<Result<_, _>>()?;
    let vehicle = ssto
        .first()
        .map(|(_, p)| p.vehicle.clone())
        .ok_or("no problem to compare")?;
    if let Some((kind, _)) = ssto.iter().find(|(_, p)| p.vehicle != vehicle) {
        return Err(format!(
            "{} uses other vehicle parameters than {}; the comparison needs one vehicle",
            kind.file_name(),
            ssto[0].0.file_name()
        ));
    }
    let start = Instant::now();
    let es = energy_state_analysis_reporting(
        &vehicle,
        &options.mission,
        &options.energy_state,
        &mut |stage| report(ComparisonStep::EnergyStateStage(stage)),
    )
    .map_err(|e| format!("energy-state analysis: {e}"))?;
    let es_seconds = start.elapsed().as_secs_f64();
    report(ComparisonStep::EnergyStateDone(&es));
    let paper = paper_data();
    let mut problems = Vec::new();
    let mut transcription = String::new();
    for (kind, ssto_problem) in &ssto {
        let kind = *kind;
        let compiled = &ssto_problem.compiled;
        let t = &compiled.options.transcription;
        transcription = t.describe();
        let (path, es_guess, paper_es, paper_full) = match kind {
            ProblemKind::MinFuel => (
                &es.min_fuel,
                &es.min_fuel_guess,
                paper.energy_state_min_fuel,
                paper.nlp_min_fuel,
            ),
            ProblemKind::MinTime => (
                &es.min_time,
                &es.min_time_guess,
                paper.energy_state_min_time,
                paper.nlp_min_time,
            ),
        };
        // both guesses always: the energy-state path's guess is the paper's central use of
        // the method, and a failure to make it fails the analysis (never a silent drop)
        let guesses: [(&str, InitialGuess); 2] = [
            (
                "energy-state",
                energy_state_guess(es_guess, t.intervals, &ssto_problem.vehicle),
            ),
            ("file (linear)", compiled.guess.clone()),
        ];
        let mut full = Vec::new();
        let mut solutions = Vec::new();
        for (name, guess) in &guesses {
            report(ComparisonStep::SolveStarts {
                problem: kind,
                guess: name,
            });
            let t = Instant::now();
            let sol = solve(&compiled.problem, guess, &compiled.options, None)
                .map_err(|e| format!("{} from the {name} guess: {e}", kind.name()))?;
            full.push(FullSolve::from_solution(
                name,
                &sol,
                t.elapsed().as_secs_f64(),
                options.mission.initial_weight_lb,
            ));
            report(ComparisonStep::SolveDone {
                problem: kind,
                solve: full.last().expect("just pushed"),
            });
            solutions.push(sol);
        }
        let objective = |f: &FullSolve| match kind {
            ProblemKind::MinFuel => f.fuel_lb,
            ProblemKind::MinTime => f.time_s,
        };
        let reported = full
            .iter()
            .enumerate()
            .filter(|(_, f)| f.converged)
            .min_by(|a, b| objective(a.1).total_cmp(&objective(b.1)))
            .map(|(i, _)| i);
        let findings = reported.map(|i| {
            let s = &full[i].trajectory;
            let (speed, lowest) = speed_leaving_floor(s, 2_000.0);
            Findings {
                final_climb: final_climb(s),
                initial_segment: initial_segment(s, 60.0),
                lowest_altitude_ft: lowest,
                speed_leaving_lowest_altitude_ft_per_s: speed,
            }
        });
        let refined = match (reported, options.refinement_tolerance) {
            (Some(i), Some(tolerance)) => {
                report(ComparisonStep::RefinementStarts { problem: kind });
                let refined = refine(
                    compiled,
                    &solutions[i],
                    &full[i].guess,
                    tolerance,
                    options.mission.initial_weight_lb,
                )
                .map_err(|e| format!("{} refined from its solution: {e}", kind.name()))?;
                report(ComparisonStep::RefinementDone {
                    problem: kind,
                    refined: &refined,
                });
                Some(refined)
            }
            _ => None,
        };
        problems.push(ProblemComparison {
            problem: kind,
            refined,
            energy_state_fuel_lb: path.fuel_lb,
            energy_state_time_s: path.time_s,
            energy_state_status: format!("{:?}", path.status),
            full,
            reported,
            findings,
            paper_energy_state_fuel_lb: paper_es.0,
            paper_energy_state_time_s: paper_es.1,
            paper_full_fuel_lb: paper_full.0,
            paper_full_time_s: paper_full.1,
        });
    }
    let zoom = if options.runs_zoom() {
        let one_phase = problems
            .iter()
            .find(|p| p.problem == ProblemKind::MinFuel)
            .and_then(|p| p.full.iter().find(|f| f.guess == "file (linear)"))
            .filter(|f| f.converged)
            .map(|f| f.final_weight_lb);
        Some(zoom_comparison(options, one_phase, report)?)
    } else {
        None
    };
    Ok(ComparisonRun {
        comparison: Comparison {
            vehicle_name: vehicle.name.clone(),
            transcription,
            energy_state_seconds: es_seconds,
            problems,
            zoom,
        },
        energy_state: es,
        vehicle,
    })
}

/// Solves the zoom problem from its file's guess, and with the zoom made to start at the
/// paper's point.
fn zoom_comparison(
    options: &CompareOptions,
    one_phase_final_weight_lb: Option<f64>,
    report: &mut dyn FnMut(ComparisonStep),
) -> Result<ZoomComparison, String> {
    let load = |edit: &dyn Fn(&mut serde_json::Value)| match &options.problem_dir {
        Some(dir) => load_ssto_problem_edited(&dir.join(ZOOM_PROBLEM_FILE), &options.mission, edit),
        None => load_embedded_ssto_problem_edited(ZOOM_PROBLEM_FILE, &options.mission, edit),
    };
    let run = |name: &str,
               problem: &crate::ssto_problem::SstoProblem,
               report: &mut dyn FnMut(ComparisonStep)|
     -> Result<(FullSolve, OcpSolution), String> {
        report(ComparisonStep::SolveStarts {
            problem: ProblemKind::MinFuel,
            guess: name,
        });
        let c = &problem.compiled;
        let t = Instant::now();
        let sol = solve(&c.problem, &c.guess, &c.options, None)
            .map_err(|e| format!("{ZOOM_PROBLEM_FILE} ({name}): {e}"))?;
        let f = FullSolve::from_solution(
            name,
            &sol,
            t.elapsed().as_secs_f64(),
            options.mission.initial_weight_lb,
        );
        report(ComparisonStep::SolveDone {
            problem: ProblemKind::MinFuel,
            solve: &f,
        });
        Ok((f, sol))
    };
    let free = load(&|_| {})?;
    let (solve_free, sol) = run("zoom phase (file guess)", &free, report)?;
    let zoom = sol
        .phases
        .get(1)
        .ok_or_else(|| format!("{ZOOM_PROBLEM_FILE}: no second (zoom) phase"))?;
    let start = &sol.states[zoom.nodes.0];
    let (h, v) = PAPER_ZOOM_START;
    let forced = load(&|value| {
        value["phases"][0]["final"] = serde_json::json!({ "h": h, "V": v });
    })?;
    let (solve_forced, _) = run(
        "zoom phase from the paper's start (file guess)",
        &forced,
        report,
    )?;
    Ok(ZoomComparison {
        zoom_start_time_s: zoom.times.0,
        zoom_duration_s: zoom.times.1 - zoom.times.0,
        zoom_start_altitude_ft: start[0],
        zoom_start_velocity_ft_per_s: start[1],
        one_phase_final_weight_lb,
        paper_start_status: solve_forced.status.clone(),
        paper_start_message: solve_forced.message.clone(),
        paper_start_final_weight_lb: solve_forced
            .converged
            .then_some(solve_forced.final_weight_lb),
        solve: solve_free,
    })
}
