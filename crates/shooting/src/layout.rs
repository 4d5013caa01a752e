//! Where each node's variables sit in the NLP vector.
//!
//! Node k (0..=N) owns one contiguous block `[s_k (nx), q_k (nu), p_k (np), T_k]`: its state,
//! its control vector (absent at node N for piecewise-constant controls), its own copy of the
//! static parameters and, for a free final time, its own copy of the final time. The copies
//! (the *chained globals* `c_k = (p_k, T_k)`) are tied by the chain rows
//! `c_k - c_{k+1} = 0` (as acados does for the time), so that every interval couples only
//! neighbouring blocks and the Hessian stays block-diagonal.

use crate::problem::ControlParameterization;
use std::ops::Range;

/// Index layout of the NLP variables and constraints.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    pub intervals: usize,
    pub nx: usize,
    pub nu: usize,
    /// Number of static parameters.
    pub np: usize,
    pub controls: ControlParameterization,
    pub free_time: bool,
    pub npath: usize,
    pub nboundary: usize,
    /// Interior sub-step points per interval where the path constraints are also enforced
    /// (steps - 1 with `path_at_substeps`, else 0).
    pub substeps: usize,
    block_start: Vec<usize>,
    /// [`Self::interval_inputs`] of every interval (built once: the derivative passes ask
    /// for them per interval and iteration).
    inputs: Vec<Vec<Option<usize>>>,
}

impl Layout {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        intervals: usize,
        nx: usize,
        nu: usize,
        np: usize,
        controls: ControlParameterization,
        free_time: bool,
        npath: usize,
        nboundary: usize,
        substeps: usize,
    ) -> Self {
        let mut layout = Self {
            intervals,
            nx,
            nu,
            np,
            controls,
            free_time,
            npath,
            nboundary,
            substeps,
            block_start: Vec::with_capacity(intervals + 2),
            inputs: Vec::new(),
        };
        let mut start = 0;
        for k in 0..=intervals {
            layout.block_start.push(start);
            start += nx + layout.control_len(k) + layout.chained_len();
        }
        layout.block_start.push(start);
        layout.inputs = (0..intervals).map(|k| layout.inputs_of(k)).collect();
        layout
    }

    fn control_len(&self, k: usize) -> usize {
        if self.has_control(k) {
            self.nu
        } else {
            0
        }
    }

    /// Number of chained globals per node: the parameters, then the final time if free.
    pub fn chained_len(&self) -> usize {
        self.np + usize::from(self.free_time)
    }

    /// True when node k has its own control vector.
    pub fn has_control(&self, k: usize) -> bool {
        k < self.intervals || self.controls == ControlParameterization::PiecewiseLinear
    }

    /// Number of NLP variables.
    pub fn variables(&self) -> usize {
        self.block_start[self.intervals + 1]
    }

    /// Variable block of node k.
    pub fn block(&self, k: usize) -> Range<usize> {
        self.block_start[k]..self.block_start[k + 1]
    }

    /// State variables of node k.
    pub fn state(&self, k: usize) -> Range<usize> {
        let s = self.block_start[k];
        s..s + self.nx
    }

    /// Control variables of node k (empty at node N for piecewise-constant controls).
    pub fn control(&self, k: usize) -> Range<usize> {
        let s = self.block_start[k] + self.nx;
        s..s + self.control_len(k)
    }

    /// The static-parameter copy p_k of node k (empty without parameters).
    pub fn parameter(&self, k: usize) -> Range<usize> {
        let s = self.control(k).end;
        s..s + self.np
    }

    /// The final-time copy of node k (free final time only).
    pub fn time(&self, k: usize) -> Option<usize> {
        self.free_time.then(|| self.block_start[k + 1] - 1)
    }

    /// The chained globals of node k, in chain order: the parameter copy p_k, then T_k.
    pub fn chained(&self, k: usize) -> Vec<usize> {
        self.parameter(k).chain(self.time(k)).collect()
    }

    /// Node whose control vector is applied at node k (node N uses q_{N-1} when
    /// controls are piecewise constant).
    pub fn control_node(&self, k: usize) -> usize {
        if self.has_control(k) {
            k
        } else {
            k - 1
        }
    }

    /// Variable indices of interval k's differentiated inputs (s_k, its controls, p_k, T), in
    /// the order of the interval's sensitivity columns. `None` marks an input that is not a
    /// variable (a fixed final time).
    pub fn interval_inputs(&self, k: usize) -> &[Option<usize>] {
        &self.inputs[k]
    }

    fn inputs_of(&self, k: usize) -> Vec<Option<usize>> {
        let mut v: Vec<Option<usize>> = self.state(k).map(Some).collect();
        v.extend(self.control(k).map(Some));
        if self.controls == ControlParameterization::PiecewiseLinear {
            v.extend(self.control(k + 1).map(Some));
        }
        v.extend(self.parameter(k).map(Some));
        v.push(self.time(k));
        v
    }

    // Constraint rows: per interval nx continuity rows then the chain rows (np parameter
    // rows, then one time row for a free final time); then npath rows per node; then npath
    // rows per interval and interior sub-step point; then the boundary rows.

    /// Rows per interval.
    fn rows_per_interval(&self) -> usize {
        self.nx + self.chained_len()
    }

    /// Continuity rows of interval k.
    pub fn continuity_rows(&self, k: usize) -> Range<usize> {
        let s = k * self.rows_per_interval();
        s..s + self.nx
    }

    /// The chain rows of interval k, `chained(k)[i] - chained(k + 1)[i] = 0` for row i.
    pub fn chain_rows(&self, k: usize) -> Range<usize> {
        let s = k * self.rows_per_interval() + self.nx;
        s..s + self.chained_len()
    }

    /// Nodes where path constraints are enforced: 0..N-1 for piecewise-constant controls
    /// (node N has no control of its own, as in acados), 0..N for piecewise-linear ones.
    pub fn path_nodes(&self) -> usize {
        if self.controls == ControlParameterization::PiecewiseLinear {
            self.intervals + 1
        } else {
            self.intervals
        }
    }

    /// Path-constraint rows of node k.
    pub fn path_rows(&self, k: usize) -> Range<usize> {
        let s = self.intervals * self.rows_per_interval() + k * self.npath;
        s..s + self.npath
    }

    /// Path-constraint rows at the interior sub-step points of interval k: `npath` rows per
    /// point, points j = 1..=substeps in order.
    pub fn substep_rows(&self, k: usize) -> Range<usize> {
        let per_interval = self.substeps * self.npath;
        let s = self.intervals * self.rows_per_interval()
            + self.path_nodes() * self.npath
            + k * per_interval;
        s..s + per_interval
    }

    /// Boundary-constraint rows.
    pub fn boundary_rows(&self) -> Range<usize> {
        let s = self.intervals * self.rows_per_interval()
            + self.path_nodes() * self.npath
            + self.intervals * self.substeps * self.npath;
        s..s + self.nboundary
    }

    /// Number of constraints.
    pub fn constraints(&self) -> usize {
        self.boundary_rows().end
    }
}
