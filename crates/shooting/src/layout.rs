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
    /// Per phase (one entry for one phase): its control parameterization.
    pub phase_controls: Vec<ControlParameterization>,
    pub free_time: bool,
    pub npath: usize,
    pub nboundary: usize,
    /// Interior sub-step points per interval where the path constraints are also enforced
    /// (steps - 1 with `path_at_substeps`, else 0).
    pub substeps: usize,
    /// Number of phases of a multi-phase problem (0 for one phase: the final time is then
    /// the optional [`Self::time`] copy; with phases every node carries the copies of all
    /// phase end times, [`Self::phase_times`]).
    pub phases: usize,
    /// Per node: its phase (all 0 for one phase).
    pub node_phase: Vec<usize>,
    /// Per interval: true for the link between two phases (the last node of a phase to the
    /// first of the next), false for a shooting interval.
    pub link: Vec<bool>,
    /// The nodes with path-constraint rows, in row order.
    path_node_list: Vec<usize>,
    /// Per phase (multi-phase only): its first and last node.
    pub phase_nodes: Vec<(usize, usize)>,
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
            phase_controls: vec![controls],
            free_time,
            npath,
            nboundary,
            substeps,
            phases: 0,
            node_phase: vec![0; intervals + 1],
            link: vec![false; intervals],
            path_node_list: Vec::new(),
            phase_nodes: Vec::new(),
            block_start: Vec::with_capacity(intervals + 2),
            inputs: Vec::new(),
        };
        layout.finish();
        layout
    }

    /// The layout of a multi-phase problem: phase j has `phase_intervals[j]` shooting
    /// intervals and its own `N_j + 1` nodes; consecutive phases are joined by a link
    /// interval from the last node of one to the first node of the next (duplicated
    /// boundary nodes). Every node carries the copies of all phase end times. `substeps`
    /// as in [`Self::new`] (a link's sub-step rows are free).
    #[allow(clippy::too_many_arguments)]
    pub fn phased(
        phase_intervals: &[usize],
        nx: usize,
        nu: usize,
        np: usize,
        controls: &[ControlParameterization],
        npath: usize,
        nboundary: usize,
        substeps: usize,
    ) -> Self {
        let mut node_phase = Vec::new();
        let mut link = Vec::new();
        let mut phase_nodes = Vec::new();
        for (j, &n) in phase_intervals.iter().enumerate() {
            phase_nodes.push((node_phase.len(), node_phase.len() + n));
            node_phase.extend(std::iter::repeat_n(j, n + 1));
            link.extend(std::iter::repeat_n(false, n));
            if j + 1 < phase_intervals.len() {
                link.push(true);
            }
        }
        let mut layout = Self {
            intervals: link.len(),
            nx,
            nu,
            np,
            phase_controls: controls.to_vec(),
            free_time: true,
            npath,
            nboundary,
            substeps,
            phases: phase_intervals.len(),
            node_phase,
            link,
            path_node_list: Vec::new(),
            phase_nodes,
            block_start: Vec::new(),
            inputs: Vec::new(),
        };
        layout.finish();
        layout
    }

    fn finish(&mut self) {
        let intervals = self.intervals;
        self.path_node_list = (0..=intervals)
            .filter(|&k| match self.controls(k) {
                ControlParameterization::PiecewiseLinear => true,
                ControlParameterization::PiecewiseConstant => self.has_control(k),
            })
            .collect();
        self.block_start = Vec::with_capacity(intervals + 2);
        let mut start = 0;
        for k in 0..=intervals {
            self.block_start.push(start);
            start += self.nx + self.control_len(k) + self.chained_len();
        }
        self.block_start.push(start);
        self.inputs = (0..intervals).map(|k| self.inputs_of(k)).collect();
    }

    /// True when node k is the last node of its phase (node N for one phase).
    pub fn is_phase_end(&self, k: usize) -> bool {
        k == self.intervals || self.link[k]
    }

    /// True when node k is the first node of its phase.
    pub fn is_phase_start(&self, k: usize) -> bool {
        k == 0 || self.link[k - 1]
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
        if self.phases > 0 {
            self.np + self.phases
        } else {
            self.np + usize::from(self.free_time)
        }
    }

    /// True when node k has its own control vector.
    pub fn has_control(&self, k: usize) -> bool {
        !self.is_phase_end(k) || self.controls(k) == ControlParameterization::PiecewiseLinear
    }

    /// The control parameterization of node k's phase (for an interval k: of its phase; a
    /// link's is its first node's).
    pub fn controls(&self, k: usize) -> ControlParameterization {
        self.phase_controls[self.node_phase[k]]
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

    /// The final-time copy of node k (one phase with a free final time only).
    pub fn time(&self, k: usize) -> Option<usize> {
        (self.free_time && self.phases == 0).then(|| self.block_start[k + 1] - 1)
    }

    /// The copies of the phase end times t_1..t_K at node k (multi-phase only; empty else).
    pub fn phase_times(&self, k: usize) -> Range<usize> {
        let s = self.parameter(k).end;
        if self.phases == 0 {
            s..s
        } else {
            s..s + self.phases
        }
    }

    /// The variables of the start and end time of interval k's phase at node k (multi-phase
    /// only): `None` for the start of the first phase (t = 0).
    pub fn phase_span(&self, k: usize) -> (Option<usize>, usize) {
        let j = self.node_phase[k];
        let times = self.phase_times(k);
        ((j > 0).then(|| times.start + j - 1), times.start + j)
    }

    /// The chained globals of node k, in chain order: the parameter copy p_k, then T_k (or
    /// the phase end times).
    pub fn chained(&self, k: usize) -> Vec<usize> {
        self.parameter(k)
            .chain(self.time(k))
            .chain(self.phase_times(k))
            .collect()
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
        if self.link[k] {
            // a link: the jump depends on the state and the parameters only
            v.extend(self.parameter(k).map(Some));
            v.extend([None, None]);
            return v;
        }
        v.extend(self.control(k).map(Some));
        if self.controls(k) == ControlParameterization::PiecewiseLinear {
            v.extend(self.control(k + 1).map(Some));
        }
        v.extend(self.parameter(k).map(Some));
        if self.phases > 0 {
            let (start, end) = self.phase_span(k);
            v.extend([start, Some(end)]);
        } else {
            v.push(self.time(k));
        }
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

    /// Nodes where path constraints are enforced, in row order: every node with a control
    /// of its own (0..N-1 for piecewise-constant controls, as in acados: node N has none;
    /// 0..N for piecewise-linear ones; with phases, every phase's nodes alike).
    pub fn path_nodes(&self) -> &[usize] {
        &self.path_node_list
    }

    /// Path-constraint rows of the i-th path node ([`Self::path_nodes`]`[i]`).
    pub fn path_rows(&self, i: usize) -> Range<usize> {
        let s = self.intervals * self.rows_per_interval() + i * self.npath;
        s..s + self.npath
    }

    /// Path-constraint rows at the interior sub-step points of interval k: `npath` rows per
    /// point, points j = 1..=substeps in order.
    pub fn substep_rows(&self, k: usize) -> Range<usize> {
        let per_interval = self.substeps * self.npath;
        let s = self.intervals * self.rows_per_interval()
            + self.path_node_list.len() * self.npath
            + k * per_interval;
        s..s + per_interval
    }

    /// Boundary-constraint rows.
    pub fn boundary_rows(&self) -> Range<usize> {
        let s = self.intervals * self.rows_per_interval()
            + self.path_node_list.len() * self.npath
            + self.intervals * self.substeps * self.npath;
        s..s + self.nboundary
    }

    /// The phase-duration rows `t_j - t_{j-1}` (multi-phase only), on node N's copies.
    pub fn duration_rows(&self) -> Range<usize> {
        let s = self.boundary_rows().end;
        s..s + self.phases
    }

    /// Number of constraints.
    pub fn constraints(&self) -> usize {
        self.duration_rows().end
    }
}
