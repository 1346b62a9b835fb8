//! Progress of a stage for people and for farms: an indicatif bar with ETA on a terminal, a text line per
//! frame when stderr is not one, or (`--log-format json`) one JSON object per frame on stdout.

use super::sim::FrameProgress;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// A progress bar on a terminal, a line per frame otherwise.
    Text,
    /// One JSON object per frame on stdout.
    Json,
}

/// Per-frame figures, averaged over the steps since the previous frame.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct FrameFigures {
    pub frame: usize,
    pub frames: usize,
    pub time: f64,
    pub steps: usize,
    pub dt_ms: f64,
    pub density_iterations: f64,
    pub divergence_iterations: f64,
    /// Mean over the frame's steps of the actual density error at each step's start
    /// ([`crate::sph::StepStats::density_error`]), percent.
    pub avg_density_error_pct: f64,
    pub max_speed: f64,
    pub wall_seconds: f64,
}

impl FrameFigures {
    pub fn of(p: &FrameProgress) -> Self {
        let n = p.steps.len().max(1) as f64;
        // fold from +0.0: an empty sum is 0, not −0.
        let mean = |f: &dyn Fn(&crate::sph::StepStats) -> f64| {
            p.steps.iter().map(f).fold(0.0, |a, b| a + b) / n
        };
        Self {
            frame: p.frame,
            frames: p.frames,
            time: p.time,
            steps: p.steps.len(),
            dt_ms: 1e3 * mean(&|s| s.dt),
            density_iterations: mean(&|s| s.pressure.iterations as f64),
            divergence_iterations: mean(&|s| s.divergence.iterations as f64),
            avg_density_error_pct: 100.0 * mean(&|s| s.density_error.avg),
            max_speed: p.steps.iter().map(|s| s.max_speed).fold(0.0, f64::max),
            wall_seconds: p.wall_seconds,
        }
    }
}

/// Reports the frames of one stage.
pub struct Reporter {
    format: LogFormat,
    bar: Option<ProgressBar>,
    stage: &'static str,
}

impl Reporter {
    pub fn new(stage: &'static str, format: LogFormat) -> Self {
        Self {
            format,
            bar: None,
            stage,
        }
    }

    /// The terminal's progress bar over `frames` frames, made on first use.
    fn bar(&mut self, frames: usize) -> &ProgressBar {
        let stage = self.stage;
        self.bar.get_or_insert_with(|| {
            let b = ProgressBar::new(frames as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "[{prefix}] {bar:30} {pos}/{len} frames  {msg}  ETA {eta}",
                )
                .expect("valid template"),
            );
            b.set_prefix(stage);
            b
        })
    }

    /// A frame of the whitewater stage.
    pub fn whitewater_frame(&mut self, p: &super::whitewater::FrameProgress) {
        let [spray, foam, bubbles] = p.counts;
        match self.format {
            LogFormat::Json => {
                let v = serde_json::json!({
                    "stage": self.stage,
                    "frame": p.frame,
                    "frames": p.frames,
                    "spray": spray,
                    "foam": foam,
                    "bubbles": bubbles,
                    "generated": p.report.generated,
                    "wall_seconds": p.wall_seconds,
                });
                let _ = writeln!(std::io::stdout(), "{v}");
            }
            LogFormat::Text if std::io::stderr().is_terminal() => {
                let bar = self.bar(p.frames);
                bar.set_position(p.frame as u64);
                bar.set_message(format!("spray {spray}  foam {foam}  bubbles {bubbles}"));
            }
            LogFormat::Text => eprintln!(
                "[{}] frame {:>4}/{}  spray {spray}  foam {foam}  bubbles {bubbles}  (made {})  {:.1} s",
                self.stage, p.frame, p.frames, p.report.generated, p.wall_seconds
            ),
        }
    }

    pub fn frame(&mut self, p: &FrameProgress) {
        let f = FrameFigures::of(p);
        match self.format {
            LogFormat::Json => {
                let mut v = serde_json::to_value(f).expect("figures serialise");
                v["stage"] = self.stage.into();
                // A closed pipe (`| head`) is not an error of the run.
                let _ = writeln!(std::io::stdout(), "{v}");
            }
            LogFormat::Text if std::io::stderr().is_terminal() => {
                let bar = self.bar(f.frames);
                bar.set_position(f.frame as u64);
                bar.set_message(format!(
                    "t = {:.3} s  Δt {:.3} ms  iterations {:.1} + {:.1}",
                    f.time, f.dt_ms, f.density_iterations, f.divergence_iterations
                ));
            }
            LogFormat::Text => eprintln!(
                "[{}] frame {:>4}/{} t = {:.3} s  {:>3} steps  Δt {:.3} ms  iterations {:.1} + {:.1}  density error {:.4} %  {:.1} s",
                self.stage,
                f.frame,
                f.frames,
                f.time,
                f.steps,
                f.dt_ms,
                f.density_iterations,
                f.divergence_iterations,
                f.avg_density_error_pct,
                f.wall_seconds
            ),
        }
    }

    /// A frame of a per-frame stage (surface, export, preview) made or found in the cache.
    pub fn stage_frame(&mut self, p: &super::frames::FrameDone) {
        match self.format {
            LogFormat::Json => {
                let v = serde_json::json!({
                    "stage": self.stage,
                    "frame": p.frame,
                    "done": p.done,
                    "of": p.of,
                    "cached": p.cached,
                    "wall_seconds": p.wall_seconds,
                });
                let _ = writeln!(std::io::stdout(), "{v}");
            }
            LogFormat::Text if std::io::stderr().is_terminal() => {
                let bar = self.bar(p.of);
                bar.set_position(p.done as u64);
                bar.set_message(format!("frame {}", p.frame));
            }
            LogFormat::Text => eprintln!(
                "[{}] frame {:>4} ({}/{}){}  {:.1} s",
                self.stage,
                p.frame,
                p.done,
                p.of,
                if p.cached { " from the cache" } else { "" },
                p.wall_seconds
            ),
        }
    }

    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish();
        }
    }
}
