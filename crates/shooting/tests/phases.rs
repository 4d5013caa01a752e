//! Multi-phase problems: the transcription's derivatives against central differences with
//! phase-dependent functions, a parameter-dependent state jump and free links, and
//! bang-bang problems whose optimum is known in closed form.

use ascent_ode::{Method, RhsError, Scalar};
use ascent_shooting::{
    solve, Bounds, ControlParameterization, FinalTime, InitialGuess, OcpBounds, OcpModel,
    OptimalControlProblem, Phase, Scaling, SolveOptions, Transcription, TranscriptionOptions,
};
use ascent_sqp::{Nlp, SqpStatus};

mod common;

/// Three states, two controls, two parameters; each phase has its own dynamics, running cost
/// and path constraint, and the link adds a jump in the end state and the parameters.
struct Phased;

impl OcpModel for Phased {
    fn state_dim(&self) -> usize {
        3
    }
    fn control_dim(&self) -> usize {
        2
    }
    fn parameter_dim(&self) -> usize {
        2
    }
    fn dynamics<D: Scalar>(
        &self,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        dx: &mut [D],
    ) -> Result<(), RhsError> {
        let mut out = [D::zero(); 4];
        self.phase_dynamics_and_running_cost(0, t, x, u, p, &mut out)?;
        dx.copy_from_slice(&out[..3]);
        Ok(())
    }
    fn has_running_cost(&self) -> bool {
        true
    }
    fn phase_dynamics_and_running_cost<D: Scalar>(
        &self,
        phase: usize,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) -> Result<(), RhsError> {
        let w = D::from(1.0 + phase as f64);
        out[0] = x[1] * u[0].cos() * w + t * 0.1 + p[0] * x[2];
        out[1] = -x[0] * x[2] + u[1] * u[0].sin() - (p[1] * x[1] * w).sin();
        out[2] = (x[0] * 0.3).exp() * u[1] - x[2] * x[2] * w + p[0] * p[1] * t;
        out[3] = u[1] * u[1] * w + x[0] * x[1] * 0.5 + t * x[2] * 0.1 + p[1] * x[0];
        Ok(())
    }
    fn mayer_cost<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, p: &[D]) -> D {
        xf[0] * xf[0] - x0[1] * xf[2] + tf * tf * 0.3 + p[0] * xf[1]
    }
    fn path_dim(&self) -> usize {
        1
    }
    fn phase_path_constraints<D: Scalar>(
        &self,
        phase: usize,
        t: D,
        x: &[D],
        u: &[D],
        p: &[D],
        out: &mut [D],
    ) {
        out[0] = if phase == 0 {
            x[0] * u[1] + (x[1] * t).sin() + p[0] * u[0]
        } else {
            x[2] * u[0] * t + p[1] * x[1] * x[1]
        };
    }
    fn link_jump<D: Scalar>(&self, link: usize, x: &[D], p: &[D], jump: &mut [D]) {
        let w = 1.0 + link as f64;
        jump[0] = p[0] * w;
        jump[1] = x[0] * x[1] * 0.2;
        jump[2] = p[0] * p[1] + (x[2] * p[1]).sin() * 0.3;
    }
    fn boundary_dim(&self) -> usize {
        1
    }
    fn boundary_constraints<D: Scalar>(&self, x0: &[D], xf: &[D], tf: D, p: &[D], out: &mut [D]) {
        out[0] = xf[1] * xf[2] - x0[0] * tf + (p[0] * xf[0]).exp() * p[1];
    }
    /// The one-phase terms plus terms in the first phase's end, the second phase's start
    /// and end, and the first two end times.
    fn phase_endpoint<D: Scalar>(
        &self,
        starts: &[D],
        ends: &[D],
        times: &[D],
        p: &[D],
        out: &mut [D],
    ) {
        let k = times.len();
        let (x0, xf, tf) = (&starts[..3], &ends[(k - 1) * 3..], times[k - 1]);
        out[0] = self.mayer_cost(x0, xf, tf, p)
            + ends[1] * times[0] * 0.5
            + starts[3 + 2] * ends[3] * 0.3;
        self.boundary_constraints(x0, xf, tf, p, &mut out[1..]);
        out[1] += ends[3 + 1] * times[1] - (ends[2] * times[0]).sin() * 0.2;
    }
}

fn phase(name: &str, intervals: usize, guess: f64, linked: [bool; 3]) -> Phase {
    Phase {
        name: name.into(),
        intervals,
        grid: Vec::new(),
        duration: FinalTime::Free {
            lower: 0.1,
            upper: 5.0,
            guess,
        },
        start_state: Bounds::free(3),
        end_state: Bounds::free(3),
        state: Bounds::free(3),
        control: Bounds::free(2),
        path: Bounds::new(&[f64::NEG_INFINITY], &[1.0]),
        linked: linked.to_vec(),
        controls: None,
        integrator: None,
    }
}

fn phased_transcription(
    controls: ControlParameterization,
    path_at_substeps: bool,
    own: [Own; 3],
) -> Transcription<'static, Phased> {
    let mut phases = vec![
        phase("first", 2, 0.6, [true, true, true]),
        phase("second", 3, 0.5, [true, false, true]),
        phase("third", 2, 0.4, [true, true, true]),
    ];
    for (phase, (controls, integrator)) in phases.iter_mut().zip(own) {
        phase.controls = controls;
        phase.integrator = integrator;
    }
    Transcription::with_phases(
        &Phased,
        OcpBounds {
            initial_state: Bounds::free(3),
            final_state: Bounds::free(3),
            state: Bounds::free(3),
            control: Bounds::free(2),
            path: Bounds::new(&[-10.0], &[10.0]),
            boundary: Bounds::fixed(&[0.0]),
            parameter: Bounds::new(&[-5.0, -5.0], &[5.0, 5.0]),
        },
        FinalTime::Free {
            lower: 0.1,
            upper: 20.0,
            guess: 1.5,
        },
        Scaling {
            state: vec![2.0, 0.5, 1.0],
            control: vec![1.0, 3.0],
            time: 2.0,
            objective: 4.0,
            path: vec![2.0],
            boundary: vec![0.5],
            parameter: vec![0.7, 1.5],
        },
        TranscriptionOptions {
            controls,
            path_at_substeps,
            ..Default::default()
        },
        phases,
    )
    .unwrap()
}

/// Gradient, Jacobian and Lagrangian Hessian of the phased transcription against central
/// differences of its own values and gradients (with `path_at_substeps`, the path rows at
/// the 3 interior RK4 step ends of every interval too).
fn check_derivatives(controls: ControlParameterization, path_at_substeps: bool, own: [Own; 3]) {
    let mut t = phased_transcription(controls, path_at_substeps, own);
    let st = t.structure();
    let n = st.variables;
    let m = st.constraints();
    // 7 shooting intervals and 2 links, each 3 continuity and 2 + 3 chain rows; path rows
    // at the nodes with controls; 3 sub-step rows per interval (links included, free);
    // 1 boundary row; 3 duration rows
    let path_nodes: usize = [2, 3, 2]
        .iter()
        .zip(own)
        .map(|(n, (c, _))| match c.unwrap_or(controls) {
            ControlParameterization::PiecewiseConstant => *n,
            ControlParameterization::PiecewiseLinear => n + 1,
        })
        .sum();
    let substep_rows = if path_at_substeps { 9 * 3 } else { 0 };
    assert_eq!(m, 9 * (3 + 5) + path_nodes + substep_rows + 1 + 3);
    let x: Vec<f64> = (0..n)
        .map(|i| 0.3 + 0.4 * ((i as f64) * 1.7).sin())
        .collect();
    // the phase end-time copies increase: times 0.4, 0.9, 1.3 (scaled by 2)
    let mut x = x;
    for block in &st.variable_blocks {
        for (i, v) in (block.end - 3..block.end).enumerate() {
            x[v] = [0.2, 0.45, 0.65][i] + 0.01 * (v as f64).sin();
        }
    }
    let dense_jac = common::central_differences::check(&mut t, &st, &x);
    // the check is not vacuous: each link's first continuity row depends on the parameter
    // copy p0 of its node and its second row on the node's x0 (the jump), and the second
    // phase's intervals on its start time
    for (k, node) in [(2, 2), (6, 6)] {
        let row = 8 * k;
        let p0 = st.variable_blocks[node].end - 5;
        assert!(dense_jac[row][p0] != 0.0, "link {k} has no jump derivative");
        let x0 = st.variable_blocks[node].start;
        assert!(
            dense_jac[row + 1][x0] != 0.0,
            "link {k}'s jump has no state derivative"
        );
    }
    let start_of_second = st.variable_blocks[3].end - 3;
    assert!(dense_jac[8 * 3][start_of_second] != 0.0);
    if path_at_substeps {
        // the sub-step rows of interval 3 (the second phase's first) hold its phase's path
        // function at its times: they depend on the phase's start time; a link's are empty
        let first_substep = 9 * 8 + path_nodes;
        let row = first_substep + 3 * 3;
        assert!(dense_jac[row][start_of_second] != 0.0);
        let link = first_substep + 2 * 3;
        assert!(dense_jac[link].iter().all(|&d| d == 0.0));
    }
    // the boundary row depends on the first phase's and the second phase's end states
    let boundary = m - 3 - 1;
    for node in [2, 6] {
        let x1 = st.variable_blocks[node].start + 1;
        let x2 = st.variable_blocks[node].start + 2;
        assert!(dense_jac[boundary][x1] != 0.0 || dense_jac[boundary][x2] != 0.0);
    }
}

#[test]
fn phased_derivatives_match_central_differences_piecewise_constant() {
    check_derivatives(
        ControlParameterization::PiecewiseConstant,
        false,
        [(None, None); 3],
    );
}

#[test]
fn phased_derivatives_match_central_differences_piecewise_linear() {
    check_derivatives(
        ControlParameterization::PiecewiseLinear,
        false,
        [(None, None); 3],
    );
}

#[test]
fn phased_derivatives_with_path_at_substeps_match_central_differences() {
    check_derivatives(
        ControlParameterization::PiecewiseConstant,
        true,
        [(None, None); 3],
    );
    check_derivatives(
        ControlParameterization::PiecewiseLinear,
        true,
        [(None, None); 3],
    );
}

/// Phases on integrators of their own (RK4 with 1 and with 7 steps besides the default 4):
/// the derivatives of each interval follow its phase's steps.
#[test]
fn phased_derivatives_with_phase_integrators_match_central_differences() {
    let rk4 = |steps| Some(Method::Rk4 { steps });
    for controls in [
        ControlParameterization::PiecewiseConstant,
        ControlParameterization::PiecewiseLinear,
    ] {
        check_derivatives(
            controls,
            false,
            [(None, rk4(1)), (None, None), (None, rk4(7))],
        );
    }
    // and the values do: the first phase on 1 step ends elsewhere than on 4, the others
    // (rows from interval 3, the second phase's first, on) where they did
    let pc = ControlParameterization::PiecewiseConstant;
    let rows = [None, rk4(1)].map(|first| {
        let mut t = phased_transcription(pc, false, [(None, first), (None, None), (None, None)]);
        let st = t.structure();
        let x = vec![0.3; st.variables];
        let mut c = vec![0.0; st.constraints()];
        t.constraints(&x, &mut c).unwrap();
        c
    });
    assert_ne!(rows[0][..3], rows[1][..3]);
    assert_eq!(rows[0][8 * 3..], rows[1][8 * 3..]);
}

/// Phases on control parameterizations of their own (constant, linear, constant and the
/// reverse), with one on its own RK4 steps.
#[test]
fn phased_derivatives_with_mixed_control_parameterizations_match_central_differences() {
    let (pc, pl) = (
        ControlParameterization::PiecewiseConstant,
        ControlParameterization::PiecewiseLinear,
    );
    check_derivatives(pc, false, [(None, None), (Some(pl), None), (None, None)]);
    check_derivatives(
        pl,
        false,
        [
            (Some(pc), None),
            (None, Some(Method::Rk4 { steps: 2 })),
            (Some(pc), None),
        ],
    );
    check_derivatives(pc, true, [(Some(pl), None), (None, None), (Some(pl), None)]);
}

/// A phase's own control parameterization and integrator (`None`: the transcription's).
type Own = (Option<ControlParameterization>, Option<Method>);

/// The double integrator `x' = v, v' = u` with a speed jump `v+ = v- + jump` between an
/// accelerating phase (`0 <= u <= 1`) and a braking one (`-1 <= u <= 0`).
struct DoubleIntegrator {
    jump: f64,
}

impl OcpModel for DoubleIntegrator {
    fn state_dim(&self) -> usize {
        2
    }
    fn control_dim(&self) -> usize {
        1
    }
    fn dynamics<D: Scalar>(
        &self,
        _t: D,
        x: &[D],
        u: &[D],
        _p: &[D],
        dx: &mut [D],
    ) -> Result<(), RhsError> {
        dx[0] = x[1];
        dx[1] = u[0];
        Ok(())
    }
    fn mayer_cost<D: Scalar>(&self, _x0: &[D], _xf: &[D], tf: D, _p: &[D]) -> D {
        tf
    }
    fn link_jump<D: Scalar>(&self, _link: usize, _x: &[D], _p: &[D], jump: &mut [D]) {
        jump[0] = D::zero();
        jump[1] = D::from(self.jump);
    }
}

/// Minimum time from rest at x = 0 to rest at x = 1 in an accelerating and a braking phase
/// (8 and 6 intervals; `fixed`: u = 1 and u = -1, else 0 <= u <= 1 and -1 <= u <= 0), on
/// default options; returns (final time, first phase's end time).
fn bang_bang(jump: f64, linked: [bool; 2], min_duration: f64, fixed: bool) -> (f64, f64) {
    bang_bang_on(jump, linked, min_duration, fixed, [None, None])
}

/// [`bang_bang`] with the phases' own control parameterizations (`None`: the default,
/// piecewise constant).
fn bang_bang_on(
    jump: f64,
    linked: [bool; 2],
    min_duration: f64,
    fixed: bool,
    controls: [Option<ControlParameterization>; 2],
) -> (f64, f64) {
    let phase = |name: &str, intervals: usize, lower: f64, upper: f64| Phase {
        name: name.into(),
        intervals,
        grid: Vec::new(),
        duration: FinalTime::Free {
            lower: min_duration,
            upper: 5.0,
            guess: 1.5,
        },
        start_state: Bounds::free(2),
        end_state: Bounds::free(2),
        state: Bounds::free(2),
        control: Bounds::new(&[lower], &[upper]),
        path: Bounds::free(0),
        linked: linked.to_vec(),
        controls: None,
        integrator: None,
    };
    let problem = OptimalControlProblem {
        model: DoubleIntegrator { jump },
        bounds: OcpBounds {
            initial_state: Bounds::fixed(&[0.0, 0.0]),
            final_state: Bounds::fixed(&[1.0, 0.0]),
            state: Bounds::free(2),
            control: Bounds::new(&[-1.0], &[1.0]),
            path: Bounds::free(0),
            boundary: Bounds::free(0),
            parameter: Bounds::free(0),
        },
        final_time: FinalTime::Free {
            lower: 0.1,
            upper: 10.0,
            guess: 3.0,
        },
        scaling: Scaling {
            state: vec![1.0, 1.0],
            control: vec![1.0],
            time: 1.0,
            objective: 1.0,
            path: vec![],
            boundary: vec![],
            parameter: vec![],
        },
        phases: vec![
            Phase {
                controls: controls[0],
                ..phase("accelerate", 8, if fixed { 1.0 } else { 0.0 }, 1.0)
            },
            Phase {
                controls: controls[1],
                ..phase("brake", 6, -1.0, if fixed { -1.0 } else { 0.0 })
            },
        ],
    };
    // every Hessian entry lies in one stage, whatever the phases' parameterizations: the
    // stage-wise convexification applies (a linear phase's first node starts its controls,
    // its last node has none after it)
    let transcription = Transcription::with_phases(
        &problem.model,
        problem.bounds.clone(),
        problem.final_time,
        problem.scaling.clone(),
        TranscriptionOptions::default(),
        problem.phases.clone(),
    )
    .unwrap();
    assert!(transcription.stagewise_applicable(), "{controls:?}");
    let guess = InitialGuess::Linear {
        initial: vec![0.0, 0.0],
        final_state: vec![1.0, 0.0],
        control: vec![0.0],
        parameters: vec![],
    };
    let solution = solve(&problem, &guess, &SolveOptions::default(), None).unwrap();
    assert_eq!(
        solution.status,
        SqpStatus::Converged,
        "{}",
        solution.message
    );
    assert_eq!(solution.phases.len(), 2);
    let first = &solution.phases[0];
    let second = &solution.phases[1];
    assert_eq!(first.nodes, (0, 8));
    assert_eq!(second.nodes, (9, 15));
    assert_eq!(solution.states.len(), 16);
    // the duplicated boundary nodes sit at the same time
    assert_eq!(
        solution.node_times[8].to_bits(),
        solution.node_times[9].to_bits()
    );
    assert_eq!(first.times.1, second.times.0);
    (solution.final_time, first.times.1)
}

#[test]
fn two_phase_bang_bang_reaches_the_analytic_minimum_time() {
    // switch at t = 1, arrival at t = 2; RK4 integrates the quadratic arcs exactly
    let (tf, switch) = bang_bang(0.0, [true, true], 0.1, false);
    assert!((tf - 2.0).abs() < 1e-9, "tf = {tf}");
    assert!((switch - 1.0).abs() < 1e-9, "switch = {switch}");
}

#[test]
fn mixed_control_parameterizations_reach_the_analytic_minimum_time_stage_wise() {
    let (pc, pl) = (
        Some(ControlParameterization::PiecewiseConstant),
        Some(ControlParameterization::PiecewiseLinear),
    );
    // (both phases linear end 2.2e-8 from tf = 2, within the solver's tolerance 1e-8 on
    // the scaled KKT errors; the mixed ones at the bounds' exact active set)
    for (controls, tolerance) in [([pl, pc], 1e-9), ([pc, pl], 1e-9), ([pl, pl], 1e-7)] {
        let (tf, switch) = bang_bang_on(0.0, [true, true], 0.1, false, controls);
        assert!((tf - 2.0).abs() < tolerance, "{controls:?}: tf = {tf}");
        assert!(
            (switch - 1.0).abs() < tolerance,
            "{controls:?}: switch = {switch}"
        );
    }
}

#[test]
fn a_state_jump_between_phases_moves_the_optimum_as_derived() {
    // u = 1, then u = -1 (the phases fix the switching structure; with free controls a
    // coast would beat it), and v drops by 0.5 at the switch: D1^2 / 2 + (D1 - 0.5)^2 / 2
    // = 1, so D1 = (1 + sqrt 15) / 4 and tf = 2 D1 - 0.5 = sqrt(15) / 2
    let (tf, switch) = bang_bang(-0.5, [true, true], 0.1, true);
    let d1 = (1.0 + 15f64.sqrt()) / 4.0;
    assert!((switch - d1).abs() < 1e-9, "switch = {switch} vs {d1}");
    assert!((tf - 15f64.sqrt() / 2.0).abs() < 1e-9, "tf = {tf}");
}

#[test]
fn a_free_link_lets_the_next_phase_start_anywhere() {
    // x is free across the link, so only v must return to 0: accelerate and brake for the
    // shortest durations allowed (0.25 each)
    let (tf, switch) = bang_bang(0.0, [false, true], 0.25, true);
    assert!((tf - 0.5).abs() < 1e-9, "tf = {tf}");
    assert!((switch - 0.25).abs() < 1e-9, "switch = {switch}");
}
