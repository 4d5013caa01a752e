//! The plain QP's Clarabel solve started on rayon's pool while the QP (or the Lagrangian
//! Hessian's QP) is still being tried on the predicted active set: when the prediction fails,
//! Clarabel's answer is ready, or nearer. The solve runs on the same solver object with the
//! same data as the serial solve would, so the answer is the same bit for bit; it is used
//! only if the QP's data have not changed since it started.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, TryRecvError};
use std::sync::Arc;

use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus};

/// The values of the plain QP's data: Hessian P, constraint matrix A, gradient q and
/// right-hand side b (the patterns are fixed).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlainQpData {
    pub p: Vec<f64>,
    pub a: Vec<f64>,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
}

impl PlainQpData {
    /// True if these are the values `p, a, q, b`.
    pub fn equals(&self, p: &[f64], a: &[f64], q: &[f64], b: &[f64]) -> bool {
        self.p == p && self.a == a && self.q == q && self.b == b
    }
}

/// What one Clarabel solve returned: status, primal x, dual z, slacks s, iterations.
#[derive(Debug)]
pub(crate) struct ClarabelRun {
    pub status: SolverStatus,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub s: Vec<f64>,
    pub iterations: u32,
}

/// Updates `solver` to the values `p, a, q, b` and solves; `Err` names a failed data
/// update. (Vectors, not slices: Clarabel's update methods take sized data.)
#[allow(clippy::ptr_arg)]
pub(crate) fn update_and_solve(
    solver: &mut DefaultSolver<f64>,
    p: &Vec<f64>,
    a: &Vec<f64>,
    q: &Vec<f64>,
    b: &Vec<f64>,
) -> Result<ClarabelRun, String> {
    solver
        .update_P(p)
        .and_then(|_| solver.update_A(a))
        .and_then(|_| solver.update_q(q))
        .and_then(|_| solver.update_b(b))
        .map_err(|e| format!("Clarabel data update failed: {e}"))?;
    Ok(solve(solver))
}

/// Solves with the data `solver` holds.
pub(crate) fn solve(solver: &mut DefaultSolver<f64>) -> ClarabelRun {
    solver.solve();
    let s = &solver.solution;
    ClarabelRun {
        status: s.status,
        x: s.x.clone(),
        z: s.z.clone(),
        s: s.s.clone(),
        iterations: s.iterations,
    }
}

/// A job's answer: `None` when it was cancelled before it started.
type JobAnswer = Option<Result<ClarabelRun, String>>;

/// A Clarabel solve of the plain QP in flight on rayon's pool. The solver object travels
/// with it and comes back through [`Self::finish`].
pub(crate) struct QpSpeculation {
    data: PlainQpData,
    cancel: Arc<AtomicBool>,
    receiver: Receiver<(DefaultSolver<f64>, JobAnswer)>,
}

impl QpSpeculation {
    /// Starts solving `data` with `solver` on rayon's pool.
    pub fn start(mut solver: DefaultSolver<f64>, data: PlainQpData) -> Self {
        let cancel = Arc::new(AtomicBool::new(false));
        let (sender, receiver) = channel();
        let (flag, job_data) = (Arc::clone(&cancel), data.clone());
        rayon::spawn(move || {
            let answer = (!flag.load(Ordering::Relaxed)).then(|| {
                let stop = Arc::clone(&flag);
                solver.set_termination_callback(move |_| stop.load(Ordering::Relaxed));
                let answer = update_and_solve(
                    &mut solver,
                    &job_data.p,
                    &job_data.a,
                    &job_data.q,
                    &job_data.b,
                );
                solver.unset_termination_callback();
                answer
            });
            // the receiver is gone when the QP subproblem was dropped meanwhile
            let _ = sender.send((solver, answer));
        });
        QpSpeculation {
            data,
            cancel,
            receiver,
        }
    }

    /// True if this solve is of the values `p, a, q, b` and not cancelled.
    pub fn solves(&self, p: &[f64], a: &[f64], q: &[f64], b: &[f64]) -> bool {
        !self.cancel.load(Ordering::Relaxed) && self.data.equals(p, a, q, b)
    }

    /// Asks the solve to stop at its next interior-point iteration.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Waits for the solve (running rayon's pending work meanwhile, so that a pool whose
    /// every thread waits still makes progress); the solver back, and the answer (a
    /// solution or a failed data update) if the solve was of `p, a, q, b` and ran to its
    /// end.
    pub fn finish(
        self,
        p: &[f64],
        a: &[f64],
        q: &[f64],
        b: &[f64],
    ) -> (DefaultSolver<f64>, JobAnswer) {
        let wanted = self.solves(p, a, q, b);
        if !wanted {
            // its answer would be dropped: no need to wait for the whole solve
            self.cancel();
        }
        let (solver, answer) = loop {
            match self.receiver.try_recv() {
                Ok(v) => break v,
                Err(TryRecvError::Empty) => {
                    if rayon::yield_now() != Some(rayon::Yield::Executed) {
                        // nothing else to run here: the solve is running on another thread
                        match self.receiver.recv() {
                            Ok(v) => break v,
                            Err(_) => unreachable!("the speculative QP job always sends"),
                        }
                    }
                }
                Err(TryRecvError::Disconnected) => {
                    unreachable!("the speculative QP job always sends")
                }
            }
        };
        let ran_to_end =
            !matches!(&answer, Some(Ok(run)) if run.status == SolverStatus::CallbackTerminated);
        (solver, answer.filter(|_| wanted && ran_to_end))
    }
}
