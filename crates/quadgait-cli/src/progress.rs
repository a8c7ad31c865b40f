//! Progress of one long run on a terminal: model time, steps per second and an ETA on
//! stderr, shown once the run has taken a second (a short run prints nothing) and never
//! off a terminal (logs stay clean).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Wall time before the bar appears.
const SHOW_AFTER: Duration = Duration::from_secs(1);

pub(crate) struct RunProgress {
    bar: ProgressBar,
    start: Instant,
    dt: f64,
    terminal: bool,
}

impl RunProgress {
    /// A hidden bar for a run of time step `dt` (s).
    pub(crate) fn new(dt: f64) -> Self {
        let bar = ProgressBar::hidden();
        if let Ok(style) = ProgressStyle::with_template("{bar:30} {percent:>3}% {msg}, eta {eta}") {
            bar.set_style(style);
        }
        Self {
            bar,
            start: Instant::now(),
            dt,
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// `taken` of `planned` steps done.
    pub(crate) fn update(&self, taken: u64, planned: u64) {
        if !self.terminal {
            return;
        }
        if self.bar.is_hidden() && self.start.elapsed() >= SHOW_AFTER {
            self.bar.set_length(planned);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_position(taken);
        let rate = taken as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_message(format!(
            "{:.1} of {:.1} s model time, {:.2} M steps/s",
            taken as f64 * self.dt,
            planned as f64 * self.dt,
            rate * 1e-6
        ));
    }

    /// Clears the bar.
    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
