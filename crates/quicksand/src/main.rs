//! `quicksand`: the command-line front end. It parses flags, validates them into the
//! objects the libraries need, runs, and prints. All physics lives in the library crates.
//!
//! Exit codes:
//! - 0: success (a verify case within tolerance);
//! - 1: a verify case outside its tolerance;
//! - 2: bad input or a failure (the message names the cause), including a `run` or
//!   `--resume` into a directory that another run is writing (it holds `DIR/.lock`; the
//!   message names its pid; nothing in the directory is touched);
//! - 3: `run` stopped by SIGINT/SIGTERM (Ctrl-C) after finishing its step, with a
//!   checkpoint written and outputs flushed: continue with `quicksand run --resume DIR`
//!   (a second signal exits at once with 130, without a checkpoint); a stop during the
//!   set-up (pluviation, equilibration) also exits with 3, promptly, but writes nothing
//!   resumable and says so: run the scenario again;
//! - 4: `run` stopped because the simulation became unstable (NaN, negative density, Mach
//!   above `run.mach_limit`, grains leaving the box, runaway kinetic energy); the message
//!   names the step, time, place and quantity, and the last good checkpoint is kept.
//! - 5: `study` ran to its end with one or more failed scenarios (their errors are in its
//!   summary.json and report.md).

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use quicksand_report::Report;

#[derive(Parser)]
#[command(
    name = "quicksand",
    version,
    about = "Pore-scale earthquake liquefaction: Shan–Chen LBM fluid + DEM grains"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a study (several scenarios) and write a comparison report. Default: `demo`.
    Study {
        /// Built-in study name (demo, paper) or study TOML file (default: demo).
        name: Option<String>,
        /// Output directory (default: runs/<study>); each scenario in DIR/<scenario>/.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Override a key of every scenario: section.key=value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Run one scenario (Ctrl-C: checkpoint and exit 3; `--resume DIR` continues).
    Run {
        /// Built-in scenario name or TOML file (default: demo-s100).
        #[arg(conflicts_with = "resume")]
        name: Option<String>,
        /// Output directory (default: runs/<name>).
        #[arg(long, conflicts_with = "resume")]
        out: Option<std::path::PathBuf>,
        /// Override a key: section.key=value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "resume")]
        sets: Vec<String>,
        /// Continue the run in DIR from its newest valid checkpoint, with DIR/config.toml.
        #[arg(long, value_name = "DIR")]
        resume: Option<std::path::PathBuf>,
        /// Stop (as on Ctrl-C: checkpoint, exit 3) once this many shaking steps are done.
        #[arg(long, value_name = "STEPS", hide = true)]
        stop_after_steps: Option<u64>,
    },
    /// List the built-in scenarios and studies.
    List,
    /// Print a built-in scenario as a complete, commented TOML file (or JSON with derived values).
    Show {
        /// Built-in scenario name or TOML file.
        name: String,
        /// Override a key: section.key=value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Print the resolved configuration and derived quantities as one JSON object.
        #[arg(long)]
        json: bool,
        /// Time a few coupled steps of this scenario and project its wall time
        /// (derived.ms_per_step, derived.projected_hours).
        #[arg(long)]
        measure: bool,
        /// Timed steps for --measure.
        #[arg(long, default_value_t = 5, requires = "measure")]
        measure_steps: usize,
    },
    /// Redraw the figures of a run or study directory (finished or running).
    Plot {
        /// Run directory (with series/) or study directory (subdirectories with series/).
        dir: std::path::PathBuf,
    },
    /// Summarise a PEER NGA earthquake record (.AT2 / .VT2).
    Motion(cli::motion::MotionArgs),
    /// Verification cases against theory (SPEC §5).
    Verify {
        #[command(subcommand)]
        case: VerifyCase,
        /// Print exactly one JSON object on stdout.
        #[arg(long, global = true)]
        json: bool,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        kind: BenchKind,
        /// Print exactly one JSON object on stdout.
        #[arg(long, global = true)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum VerifyCase {
    #[command(flatten)]
    Fluid(cli::fluid::FluidCase),
    #[command(flatten)]
    Dem(cli::dem::DemCase),
    #[command(flatten)]
    Coupling(cli::coupling::CouplingCase),
}

#[derive(Subcommand)]
enum BenchKind {
    #[command(flatten)]
    Fluid(cli::fluid::FluidBench),
    #[command(flatten)]
    Dem(cli::dem::DemBench),
    #[command(flatten)]
    Coupling(cli::coupling::CouplingBench),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            let code = exit_code(&e);
            // A requested stop is not a failure: say what was kept and how to continue.
            let prefix = if code == 3 { "quicksand" } else { "error" };
            eprintln!("{prefix}: {}", chain_message(&e));
            ExitCode::from(code)
        }
    }
}

/// The documented exit code of an error (see the crate doc).
fn exit_code(e: &anyhow::Error) -> u8 {
    use quicksand_scenario::run::RunError;
    match e.downcast_ref::<RunError>() {
        Some(RunError::Interrupted { .. }) => 3,
        Some(RunError::Unstable { .. }) => 4,
        _ => 2,
    }
}

/// The error and its causes, each once: library errors often show their source in their
/// own message as well, so a cause already contained in the text is not repeated.
fn chain_message(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let t = cause.to_string();
        if !msg.contains(&t) {
            if !msg.is_empty() {
                msg.push_str(": ");
            }
            msg.push_str(&t);
        }
    }
    msg
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Run {
            name,
            out,
            sets,
            resume,
            stop_after_steps,
        } => {
            let target = match resume {
                Some(dir) => cli::run::Target::Resume(dir),
                None => cli::run::Target::New {
                    name: name.unwrap_or_else(|| "demo-s100".into()),
                    out,
                    sets,
                },
            };
            cli::run::run(target, stop_after_steps)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Study { name, out, sets } => {
            cli::study::study(name.as_deref().unwrap_or("demo"), out, &sets)
        }
        Command::List => {
            cli::scenario::list();
            Ok(ExitCode::SUCCESS)
        }
        Command::Show {
            name,
            sets,
            json,
            measure,
            measure_steps,
        } => {
            let measure = measure.then_some(measure_steps);
            cli::scenario::show(&name, &sets, json, measure)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot { dir } => {
            cli::plot::plot(&dir)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Motion(args) => {
            let json = args.json;
            let report = cli::motion::motion(args)?;
            Ok(emit(&report, json))
        }
        Command::Verify { case, json } => {
            let report = match case {
                VerifyCase::Fluid(c) => cli::fluid::verify(c)?,
                VerifyCase::Dem(c) => cli::dem::verify(c)?,
                VerifyCase::Coupling(c) => cli::coupling::verify(c)?,
            };
            Ok(emit(&report, json))
        }
        Command::Bench { kind, json } => {
            let report = match kind {
                BenchKind::Fluid(b) => cli::fluid::bench(b)?,
                BenchKind::Dem(b) => cli::dem::bench(b)?,
                BenchKind::Coupling(b) => cli::coupling::bench(b)?,
            };
            Ok(emit(&report, json))
        }
    }
}

/// Prints a report (JSON on stdout, or text) and maps `pass` to the exit code.
fn emit(report: &Report, json: bool) -> ExitCode {
    if json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.to_text());
    }
    if report.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
