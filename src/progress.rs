//! Progress bars with an ETA for long runs (DEM shaking, packing, sweeps, the lowamp-vs-DEM
//! route, fits), drawn on standard error only when it is a terminal and only when the
//! program asked for them ([`enable`]; the command line does unless `--quiet`). A library
//! user (tests, the Python module) sees none. A bar appears only after
//! [`SHOW_AFTER`] of work, so a short run prints nothing; it is cleared when done, so
//! piped output and logs stay clean.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

static ENABLED: AtomicBool = AtomicBool::new(false);
/// A bar is on screen (or an outer loop such as a sweep draws its own): nested or parallel
/// work shows no second bar.
static ACTIVE: AtomicBool = AtomicBool::new(false);

/// Work shorter than this shows no bar (the "longer than about 2 s").
pub const SHOW_AFTER: Duration = Duration::from_secs(2);

/// Allow progress bars in this process (they still appear only on a terminal).
pub fn enable(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// True when bars are allowed and standard error is a terminal.
pub fn visible() -> bool {
    ENABLED.load(Ordering::Relaxed) && std::io::stderr().is_terminal()
}

/// A progress bar over `len` units of work named `what` (e.g. "shaking", "packing"),
/// hidden unless [`visible`]; drawn from [`SHOW_AFTER`] on.
pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
    live: bool,
}

impl Progress {
    /// A bar of `len` units, `unit` naming them ("steps", "points", "passes").
    pub fn new(what: &str, len: u64, unit: &str) -> Self {
        let live = visible() && !ACTIVE.swap(true, Ordering::AcqRel);
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template(&format!(
            "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit}  {{elapsed_precise}} elapsed, ETA {{eta}}"
        )) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(what.to_string());
        Self {
            bar,
            start: Instant::now(),
            shown: false,
            live,
        }
    }

    /// Set the position (units done).
    pub fn set(&mut self, pos: u64) {
        if !self.live {
            return;
        }
        if !self.shown && self.start.elapsed() >= SHOW_AFTER {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(pos);
    }

    /// Advance by `n` units.
    pub fn inc(&mut self, n: u64) {
        let p = self.bar.position() + n;
        self.set(p);
    }

    /// Whether the bar has been drawn (the work took longer than [`SHOW_AFTER`]).
    pub fn shown(&self) -> bool {
        self.shown
    }

    /// Remove the bar.
    pub fn finish(self) {
        self.bar.finish_and_clear();
        // (Drop releases the terminal.)
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if !self.bar.is_finished() {
            self.bar.finish_and_clear();
        }
        if self.live {
            ACTIVE.store(false, Ordering::Release);
        }
    }
}

/// Held while an outer loop draws its own bar (a sweep's points): no [`Progress`] inside it
/// draws. Released on drop.
#[derive(Debug)]
pub struct Busy(bool);

/// Claim the terminal for an outer bar (see [`Busy`]).
pub fn busy() -> Busy {
    Busy(!ACTIVE.swap(true, Ordering::AcqRel))
}

impl Drop for Busy {
    fn drop(&mut self) {
        if self.0 {
            ACTIVE.store(false, Ordering::Release);
        }
    }
}
