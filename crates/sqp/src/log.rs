//! The iteration log, written to a caller-supplied sink.

use std::io::Write;

use crate::result::IterationRecord;

/// Column header of the iteration log.
/// Labels right-aligned over their values, as in IPOPT's log.
pub(crate) const HEADER: &str =
    "iter         objective    inf_pr    inf_du     compl     alpha   penalty  qp_it     regul  info";

/// `v` in scientific notation with `digits` after the point and a signed two-digit
/// exponent, as IPOPT prints it: `1.00e+00`, `-1.26232475e+00`, `3.05e-06`.
pub fn scientific(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) => {
            let e: i32 = exponent.parse().unwrap_or(0);
            format!("{mantissa}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
        }
        None => s, // NaN, inf
    }
}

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
    let e2 = |v: f64| scientific(v, 2);
    if r.iteration == 0 {
        format!(
            "{:4}  {:>16}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  {:>5}  {:>8}",
            r.iteration,
            scientific(r.objective, 8),
            e2(r.constraint_violation),
            e2(r.stationarity),
            e2(r.complementarity),
            "-",
            "-",
            "-",
            "-"
        )
    } else {
        format!(
            "{:4}  {:>16}  {:>8}  {:>8}  {:>8}  {:>8}  {:>8}  {:5}  {:>8}  {}",
            r.iteration,
            scientific(r.objective, 8),
            e2(r.constraint_violation),
            e2(r.stationarity),
            e2(r.complementarity),
            e2(r.step_length),
            e2(r.penalty),
            r.qp_iterations,
            e2(r.regularization),
            info
        )
    }
}

#[cfg(test)]
mod tests {
    use super::scientific;

    #[test]
    fn numbers_are_printed_as_ipopt_prints_them() {
        assert_eq!(scientific(1.0, 2), "1.00e+00");
        assert_eq!(scientific(-1.262324751, 8), "-1.26232475e+00");
        assert_eq!(scientific(3.05e-6, 2), "3.05e-06");
        assert_eq!(scientific(1.5e123, 2), "1.50e+123");
        assert_eq!(scientific(0.0, 2), "0.00e+00");
        assert_eq!(scientific(f64::NAN, 2), "NaN");
        // the text reads back as the number it rounds to
        assert_eq!("-1.26232475e+00".parse::<f64>(), Ok(-1.26232475));
    }
}
