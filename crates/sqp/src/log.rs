//! The iteration log, written to a caller-supplied sink.

use std::io::Write;

use crate::result::IterationRecord;

/// Column header of the iteration log.
pub(crate) const HEADER: &str =
    "iter    objective        inf_pr    inf_du    compl     alpha     penalty   qp_it  regul     info";

/// Writes text to an optional sink, ignoring write errors (a broken log must not stop
/// the solve).
pub(crate) struct LogSink<'a> {
    sink: Option<&'a mut dyn Write>,
    /// Verbosity 0, 1 or 2.
    pub verbosity: u8,
}

impl<'a> LogSink<'a> {
    pub fn new(sink: Option<&'a mut dyn Write>, verbosity: u8) -> Self {
        LogSink { sink, verbosity }
    }

    /// Writes `line` if the verbosity is at least `level`.
    pub fn line(&mut self, level: u8, line: &str) {
        if self.verbosity >= level {
            if let Some(s) = self.sink.as_mut() {
                let _ = writeln!(s, "{line}");
            }
        }
    }

    /// True when a message at `level` would be written.
    pub fn enabled(&self, level: u8) -> bool {
        self.sink.is_some() && self.verbosity >= level
    }
}

/// One log line for an iteration record.
pub(crate) fn format_record(r: &IterationRecord) -> String {
    let mut info = String::new();
    if r.second_order_correction {
        info.push('s');
    }
    if r.elastic {
        info.push('e');
    }
    if r.predicted_active_set {
        info.push('a');
    }
    if r.lagrangian_hessian {
        info.push('x');
    }
    if r.speculative_qp {
        info.push('c');
    }
    if r.iteration == 0 {
        format!(
            "{:4}  {:15.8e}  {:8.2e}  {:8.2e}  {:8.2e}  {:>8}  {:>8}  {:>5}  {:>8}",
            r.iteration,
            r.objective,
            r.constraint_violation,
            r.stationarity,
            r.complementarity,
            "-",
            "-",
            "-",
            "-"
        )
    } else {
        format!(
            "{:4}  {:15.8e}  {:8.2e}  {:8.2e}  {:8.2e}  {:8.2e}  {:8.2e}  {:5}  {:8.2e}  {}",
            r.iteration,
            r.objective,
            r.constraint_violation,
            r.stationarity,
            r.complementarity,
            r.step_length,
            r.penalty,
            r.qp_iterations,
            r.regularization,
            info
        )
    }
}
