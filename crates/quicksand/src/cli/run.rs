//! `quicksand run NAME|FILE [--out DIR] [--set k=v]...` and `quicksand run --resume DIR`:
//! one scenario, with a progress bar on a terminal and periodic plain lines otherwise.
//!
//! SIGINT and SIGTERM (and SIGHUP) raise a stop flag: the run finishes its LBM step,
//! writes a checkpoint and its outputs, and the binary exits with code 3 (during the
//! set-up, before shaking, it exits with 3 at once and writes nothing resumable). A second signal
//! exits at once (130); the checkpoint files are written atomically, so none is torn.
//!
//! A run holds its directory's lock (`DIR/.lock`) while it runs: a second `run` or
//! `--resume` into the same directory exits with 2, naming the holder's pid. The kernel
//! drops the lock when the process ends, even by a crash; a `.lock` left behind is inert.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use quicksand_scenario::config::Config;
use quicksand_scenario::run::{self, Control, Progress, ScenarioSummary};

/// Progress reporting: an indicatif bar on a terminal, else a line every 10 s.
pub struct Reporter {
    bar: Option<ProgressBar>,
    last_line: Instant,
    name: String,
}

impl Reporter {
    pub fn new(name: &str) -> Self {
        Self::with_bars(name, None)
    }

    /// As [`Reporter::new`], its bar drawn in `bars` beside the other reporters' bars
    /// (members of a study running side by side).
    pub fn with_bars(name: &str, bars: Option<&MultiProgress>) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(0);
            let b = match bars {
                Some(m) => m.add(b),
                None => b,
            };
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix} {bar:30} {pos}/{len} steps {per_sec} eta {eta} {msg}",
                )
                .expect("a valid template"),
            );
            b.set_prefix(name.to_string());
            b
        });
        Self {
            bar,
            last_line: Instant::now() - Duration::from_secs(60),
            name: name.to_string(),
        }
    }

    pub fn report(&mut self, p: Progress<'_>) {
        match p.phase {
            "warning" => self.println(&format!("warning: {}", p.message)),
            "setup" => self.println(&format!("{}: {}", self.name, p.message)),
            _ => {
                if let Some(b) = &self.bar {
                    b.set_length(p.total);
                    b.set_position(p.step);
                    b.set_message(format!("[{}] {}", p.phase, p.message));
                } else if self.last_line.elapsed() > Duration::from_secs(10) || p.step == p.total {
                    self.last_line = Instant::now();
                    eprintln!(
                        "{}: {} {}/{} {}",
                        self.name, p.phase, p.step, p.total, p.message
                    );
                }
            }
        }
    }

    fn println(&self, s: &str) {
        match &self.bar {
            Some(b) => b.println(s),
            None => eprintln!("{s}"),
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Raised by the signal handler; read by the runner before every step.
static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the SIGINT/SIGTERM/SIGHUP handler (once per process).
fn install_stop_handler() -> anyhow::Result<()> {
    ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            eprintln!("quicksand: second signal, exiting without a checkpoint");
            std::process::exit(130);
        }
        eprintln!(
            "quicksand: stopping after this LBM step (checkpoint, then exit 3; during the set-up at once, \
             without one); signal again to abort"
        );
    })?;
    Ok(())
}

/// What `quicksand run` runs.
pub enum Target {
    /// A scenario by name or file, with overrides, into `out` (default runs/<name>).
    New {
        name: String,
        out: Option<PathBuf>,
        sets: Vec<String>,
    },
    /// The run directory to continue.
    Resume(PathBuf),
}

/// Runs one resolved scenario into `out`, not stoppable by signals (the entry point for
/// commands that run scenarios in turn, such as `quicksand study`).
#[allow(dead_code)]
pub fn run_one(cfg: &Config, out: &Path) -> anyhow::Result<ScenarioSummary> {
    run_one_with(cfg, out, &Control::default())
}

/// Runs one resolved scenario into `out`, stoppable through `control`.
pub fn run_one_with(
    cfg: &Config,
    out: &Path,
    control: &Control<'_>,
) -> anyhow::Result<ScenarioSummary> {
    let mut rep = Reporter::new(&cfg.name);
    let s = run::run_with_control(cfg, out, &mut |p| rep.report(p), control);
    rep.finish();
    Ok(s?)
}

pub fn run(target: Target, stop_after_steps: Option<u64>) -> anyhow::Result<()> {
    install_stop_handler()?;
    let control = Control {
        stop: Some(&STOP),
        stop_after_steps,
    };
    let (s, out) = match target {
        Target::New { name, out, sets } => {
            let cfg = super::scenario::resolve(&name, &sets)?;
            let out = run::default_out(&cfg.name, out.as_deref());
            (run_one_with(&cfg, &out, &control)?, out)
        }
        Target::Resume(dir) => {
            let name = dir
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| dir.display().to_string());
            let mut rep = Reporter::new(&name);
            let s = run::resume(&dir, &mut |p| rep.report(p), &control);
            rep.finish();
            (s?, dir)
        }
    };
    eprintln!(
        "{}: done in {:.0} s; outputs in {}",
        s.name,
        s.wall_s,
        out.display()
    );
    println!("{}", serde_json::to_string_pretty(&s)?);
    Ok(())
}
