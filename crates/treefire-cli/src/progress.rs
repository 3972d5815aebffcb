//! Progress of `treefire run`: an indicatif bar with the simulated time,
//! burning fraction and ETA when stdout and stderr are terminals; otherwise
//! (logs, pipes) a plain line on stderr every 5 s; nothing with `--quiet`.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use treefire::metrics::MetricsRow;

/// How progress is shown.
pub enum Progress {
    /// Nothing (`--quiet`).
    Off,
    /// A bar on the terminal.
    Bar(ProgressBar),
    /// A line every few seconds.
    Lines { started: Instant, last: Instant, frames: u64 },
}

impl Progress {
    /// Progress for a run of `frames` frames.
    pub fn new(quiet: bool, frames: u64) -> Self {
        if quiet {
            return Progress::Off;
        }
        if std::io::stderr().is_terminal() && std::io::stdout().is_terminal() {
            let bar = ProgressBar::new(frames.max(1));
            let style = ProgressStyle::with_template(
                "{bar:40.red/yellow} {percent:>3}%  {msg}  [{elapsed_precise} < ETA {eta}]",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar.enable_steady_tick(Duration::from_millis(250));
            return Progress::Bar(bar);
        }
        Progress::Lines { started: Instant::now(), last: Instant::now(), frames: frames.max(1) }
    }

    /// Frame `f` is done; `row` is the latest metrics row.
    pub fn update(&mut self, f: u64, row: &MetricsRow) {
        match self {
            Progress::Off => {}
            Progress::Bar(bar) => {
                bar.set_position(f);
                bar.set_message(format!(
                    "t = {:.1} s  burning {:.1} %  max air {:.0} °C",
                    row.time_s,
                    row.burning_fraction * 100.0,
                    row.max_air_temp_c
                ));
            }
            Progress::Lines { started, last, frames } => {
                if last.elapsed().as_secs_f32() > 5.0 {
                    *last = Instant::now();
                    let done = f as f64 / *frames as f64;
                    let eta = started.elapsed().as_secs_f64() * (1.0 - done) / done.max(1e-9);
                    eprintln!(
                        "  t = {:7.2} s  wood {:.4} kg  burning {:5.1} %  max air {:6.0} °C  ({:.0} % done, ETA {eta:.0} s)",
                        row.time_s,
                        row.wood_mass_kg,
                        row.burning_fraction * 100.0,
                        row.max_air_temp_c,
                        done * 100.0
                    );
                }
            }
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}
