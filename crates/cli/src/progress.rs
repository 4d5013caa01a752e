//! The progress bar of multi-step commands (compare, bench, energy-state, sweep, refined
//! solves): drawn on stderr only when stderr is a terminal (and `TERM` is not `dumb`), with
//! the command's log lines printed above it as they happen. Without a terminal the lines
//! alone are written, exactly as without a bar.

use std::io::Write;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `steps` steps on stderr with the current step's name beside it.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar for `steps` steps of `what` ("compare", "bench", ...).
    pub fn new(steps: usize, what: &str) -> Self {
        let bar = ProgressBar::new(steps as u64);
        if !bar.is_hidden() {
            bar.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{bar:30}] {pos}/{len} {elapsed_precise} {wide_msg}",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_prefix(what.to_string());
            bar.tick();
        }
        Progress { bar }
    }

    /// The bar redrawn twice a second, so that its clock moves during a long step (not for
    /// `bench`, whose timings the redraw thread would disturb).
    pub fn ticking(self) -> Self {
        if !self.bar.is_hidden() {
            self.bar.enable_steady_tick(Duration::from_millis(500));
        }
        self
    }

    /// A bar that is never drawn (a quiet run).
    pub fn hidden() -> Self {
        Progress {
            bar: ProgressBar::hidden(),
        }
    }

    /// Prints `line` on stderr now, above the bar.
    pub fn line(&self, line: &str) {
        self.bar.suspend(|| eprintln!("{line}"));
    }

    /// Runs `f` (which prints) with the bar cleared, then redraws it.
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        self.bar.suspend(f)
    }

    /// Names the step now running.
    pub fn step(&self, name: &str) {
        self.bar.set_message(name.to_string());
    }

    /// One more step done.
    pub fn advance(&self) {
        self.bar.inc(1);
    }

    /// A writer whose complete lines go to stderr above the bar (the solver's log); each
    /// line that starts with `step_prefix` and a digit ("mesh 2: ...") is one step done.
    pub fn log_writer<'a>(&'a self, step_prefix: &'a str) -> ProgressLog<'a> {
        ProgressLog {
            progress: self,
            step_prefix,
            pending: Vec::new(),
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// [`Progress::log_writer`]: bytes are held until a line is complete, then printed above
/// the bar; the rest is printed when the writer is flushed or dropped.
pub struct ProgressLog<'a> {
    progress: &'a Progress,
    step_prefix: &'a str,
    pending: Vec<u8>,
}

impl Write for ProgressLog<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(buf);
        if let Some(end) = self.pending.iter().rposition(|&b| b == b'\n') {
            let lines: Vec<u8> = self.pending.drain(..=end).collect();
            let steps = lines
                .split(|&b| b == b'\n')
                .filter(|line| {
                    line.strip_prefix(self.step_prefix.as_bytes())
                        .is_some_and(|rest| rest.first().is_some_and(u8::is_ascii_digit))
                })
                .count();
            self.progress.bar.inc(steps as u64);
            self.progress.bar.suspend(|| {
                let mut err = std::io::stderr().lock();
                err.write_all(&lines)?;
                err.flush()
            })?;
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let rest = std::mem::take(&mut self.pending);
        self.progress.bar.suspend(|| {
            let mut err = std::io::stderr().lock();
            err.write_all(&rest)?;
            err.flush()
        })
    }
}

impl Drop for ProgressLog<'_> {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}
