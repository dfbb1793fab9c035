//! The progress display (indicatif): scenario runs, simulated time and
//! forecasts scored; silent with `--quiet`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// Shared live counters for the progress display.
#[derive(Default)]
pub struct Progress {
    /// Simulated steps across running scenarios.
    pub steps: AtomicU64,
    /// Forecasts scored so far.
    pub scored: AtomicU64,
}

/// A progress bar over the runs of a suite.
pub struct Display {
    bar: ProgressBar,
}

impl Display {
    /// A bar for `runs` scenario runs (hidden when `quiet`).
    pub fn new(runs: usize, quiet: bool) -> Self {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::with_draw_target(Some(runs as u64), ProgressDrawTarget::stderr())
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} runs  {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Self { bar }
    }

    /// One more run finished.
    pub fn finished_one(&self) {
        self.bar.inc(1);
    }

    /// Runs `work`, refreshing the message from `counters` meanwhile.
    pub fn watch<T: Send>(&self, counters: &Progress, work: impl FnOnce() -> T + Send) -> T {
        let done = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|s| {
            let done_ref = &done;
            let bar = &self.bar;
            s.spawn(move || {
                while !done_ref.load(Ordering::Relaxed) {
                    let steps = counters.steps.load(Ordering::Relaxed);
                    let scored = counters.scored.load(Ordering::Relaxed);
                    bar.set_message(format!(
                        "{:.0} s simulated, {scored} forecasts scored",
                        steps as f64 * 0.1
                    ));
                    bar.tick();
                    std::thread::sleep(Duration::from_millis(200));
                }
            });
            let out = work();
            done.store(true, Ordering::Relaxed);
            bar.finish_and_clear();
            out
        })
    }
}
