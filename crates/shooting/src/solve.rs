//! Solving an optimal control problem: transcription -> NLP -> SQP -> solution.

use std::io::Write;

use ascent_sqp::{BlockEigenClipping, Sqp, SqpOptions};

use crate::guess::InitialGuess;
use crate::mesh_refinement::MeshRefinement;
use crate::model::OcpModel;
use crate::problem::{FinalTime, OcpBounds, Phase, ProblemError, Scaling, TranscriptionOptions};
use crate::solution::OcpSolution;
use crate::stagewise_convexification::StageFallback;
use crate::transcription::{NodeValues, Transcription};

/// An optimal control problem: model, bounds, final time and scales.
#[derive(Clone, Debug)]
pub struct OptimalControlProblem<M> {
    /// The model's functions.
    pub model: M,
    /// All bounds.
    pub bounds: OcpBounds,
    /// Fixed or free final time.
    pub final_time: FinalTime,
    /// Scales of states, controls, time, objective and constraints.
    pub scaling: Scaling,
    /// The phases of a multi-phase problem, in time order (empty: one phase on
    /// `[0, final_time]`, with `transcription.intervals` intervals). With phases, each phase
    /// has its own intervals, duration and bounds, consecutive phases are joined at
    /// duplicated boundary nodes, and `final_time` bounds the end of the last phase.
    pub phases: Vec<Phase>,
}

/// How the exact Lagrangian Hessian is made convex for the QPs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConvexificationChoice {
    /// Stage-wise (Verschueren et al. 2017) where it applies (piecewise-constant controls,
    /// block-diagonal Hessian), else per-block eigenvalue clipping. `floor` is the smallest
    /// eigenvalue of each reduced control Hessian (scaled units).
    Stagewise {
        /// Eigenvalue floor (scaled units).
        floor: f64,
        /// Treatment of stages whose reduced Hessian is not positive definite.
        fallback: StageFallback,
    },
    /// Per-node-block eigenvalue clipping (`ascent_sqp::BlockEigenClipping`).
    BlockClipping {
        /// Eigenvalue floor (scaled units).
        floor: f64,
    },
}

impl Default for ConvexificationChoice {
    fn default() -> Self {
        ConvexificationChoice::Stagewise {
            floor: 1e-6,
            fallback: StageFallback::RegularizeStage,
        }
    }
}

/// Everything that controls a solve.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// Convexification of the exact Hessian (default stage-wise).
    pub convexification: ConvexificationChoice,
    /// Transcription: intervals, control parameterization, integrator, parallelism.
    pub transcription: TranscriptionOptions,
    /// SQP options.
    pub sqp: SqpOptions,
    /// Samples per interval of the dense re-integration in the result (default 10 when 0).
    pub dense_samples_per_interval: usize,
    /// Mesh refinement to an error tolerance (default none: one solve on the given grid).
    pub refinement: Option<MeshRefinement>,
}

/// Transcribes and solves `problem` from `guess`, writing the SQP log to `log` if given;
/// with [`SolveOptions::refinement`], mesh after mesh until the error estimate meets its
/// tolerance. Fails only on bad input; a solver failure is a solution with that status.
pub fn solve<M: OcpModel>(
    problem: &OptimalControlProblem<M>,
    guess: &InitialGuess,
    options: &SolveOptions,
    log: Option<&mut (dyn Write + '_)>,
) -> Result<OcpSolution, ProblemError> {
    let Some(refinement) = &options.refinement else {
        let mut transcription = transcribe(problem, &options.transcription)?;
        let nodes = transcription
            .guess_nodes(guess)
            .map_err(|m| ProblemError::new("guess", m))?;
        return solve_from(&mut transcription, &nodes, None, options, log);
    };
    crate::mesh_refinement::solve_refined(problem, guess, options, refinement, log)
}

/// The transcription of `problem` with the options `options` (one phase or several).
pub fn transcribe<'a, M: OcpModel>(
    problem: &'a OptimalControlProblem<M>,
    options: &TranscriptionOptions,
) -> Result<Transcription<'a, M>, ProblemError> {
    Transcription::with_phases(
        &problem.model,
        problem.bounds.clone(),
        problem.final_time,
        problem.scaling.clone(),
        options.clone(),
        problem.phases.clone(),
    )
}

/// Solves the transcribed problem from the node values `nodes` (physical units) and, when
/// given, the scaled NLP multipliers (constraint rows, variable bounds).
pub(crate) fn solve_from<M: OcpModel>(
    transcription: &mut Transcription<'_, M>,
    nodes: &NodeValues,
    multipliers: Option<(Vec<f64>, Vec<f64>)>,
    options: &SolveOptions,
    log: Option<&mut (dyn Write + '_)>,
) -> Result<OcpSolution, ProblemError> {
    transcription.set_second_order_with_jacobians(
        options.sqp.hessian_mode == ascent_sqp::HessianMode::Exact,
    );
    let x0 = transcription.pack(nodes);
    let mut sqp = Sqp::new(transcription.structure(), options.sqp.clone())
        .map_err(|e| ProblemError::new(format!("solver.{}", e.field), e.message))?;
    if let Some((constraints, bounds)) = multipliers {
        sqp = sqp.with_initial_multipliers(constraints, bounds);
    }
    sqp = match options.convexification {
        ConvexificationChoice::Stagewise { floor, fallback }
            if transcription.stagewise_applicable() =>
        {
            sqp.with_convexification(Box::new(
                transcription.stagewise_convexification(floor, fallback),
            ))
        }
        ConvexificationChoice::Stagewise { floor, .. }
        | ConvexificationChoice::BlockClipping { floor } => {
            sqp.with_convexification(Box::new(BlockEigenClipping { floor }))
        }
    };
    let result = match log {
        Some(w) => sqp.solve_with_log(transcription, &x0, w),
        None => sqp.solve(transcription, &x0),
    }
    .map_err(|e| ProblemError::new(format!("solver.{}", e.field), e.message))?;
    let samples = if options.dense_samples_per_interval == 0 {
        10
    } else {
        options.dense_samples_per_interval
    };
    Ok(transcription.solution(result, samples))
}
