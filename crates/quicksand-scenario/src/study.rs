//! Studies (issue 6; SPEC §6.1): several scenarios, run side by side or one after another into
//! `DIR/<scenario>/`, compared in `DIR/summary.json`, `DIR/report.md` and `DIR/figures/`.
//!
//! A study is a built-in (`demo`, `paper`; [`builtin::STUDIES`]) or a TOML file:
//!
//! ```toml
//! name = "my-study"                 # optional; default: the file's stem
//! scenarios = [                     # built-in scenario names or scenario TOML files
//!     "demo-s100",                  # (paths relative to this file's directory)
//!     "variants/s92-stiff.toml",
//! ]
//! set = ["run.duration_s = 2.0"]    # optional: overrides applied to every member
//! ```
//!
//! Overrides given on the command line (`--set`) come after the file's `set`. Members run
//! side by side, sharing the cores, when none sets `run.threads`, else one after another
//! ([`Schedule`]). A member that fails (set-up error, instability) is recorded with its
//! error and the others still run; each time a member ends `summary.json` and
//! `report.md` are rewritten, so a study cut short keeps what it finished. The figures (the paper's Figures 7–16, one line per scenario) are drawn at
//! the end, from every member that wrote series, failed ones included (labelled so).

pub mod findings;
pub mod report;

pub use findings::{Finding, Verdict};

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Deserialize;
use thiserror::Error;

use crate::config::{builtin, load_str, Config, ConfigError};
use crate::output::{self, draw_study, OutputError};
use crate::run::{self, Progress, ScenarioSummary};

/// File names inside a study directory.
pub const SUMMARY_FILE: &str = "summary.json";
/// The Markdown report.
pub const REPORT_FILE: &str = "report.md";

/// Errors of loading or writing a study (a member's own failure is not one: it is
/// recorded in [`MemberOutcome::result`]).
#[derive(Debug, Error)]
pub enum StudyError {
    /// Neither a built-in study nor a file.
    #[error("no built-in study named {name:?} and no such file; built-in studies: {available}")]
    Unknown { name: String, available: String },
    /// A built-in scenario given where a study is expected.
    #[error(
        "{0:?} is a scenario, not a study: use `quicksand run {0}`, or list it in a study file"
    )]
    IsScenario(String),
    /// The study file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The study file is not valid TOML of the study format.
    #[error("{}: {why}", path.display())]
    Format { path: PathBuf, why: String },
    /// A member's configuration is invalid.
    #[error("scenario {member:?}: {source}")]
    Member {
        member: String,
        #[source]
        source: ConfigError,
    },
    /// Two members would write into the same directory.
    #[error("two members of the study are named {0:?}: give each scenario its own `name`")]
    DuplicateName(String),
    /// Writing the study's own outputs failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A resolved study: its name and its validated member configurations.
#[derive(Debug, Clone)]
pub struct Study {
    pub name: String,
    pub members: Vec<Config>,
}

/// The TOML form of a study file (see the module documentation).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: Option<String>,
    scenarios: Vec<String>,
    #[serde(default)]
    set: Vec<String>,
}

/// A built-in scenario by name, or a scenario TOML file (relative paths against `base`),
/// with `sets` applied; built-ins go through the same loader so overrides are checked
/// the same way.
fn member(entry: &str, base: &Path, sets: &[String]) -> Result<Config, StudyError> {
    let err = |source| StudyError::Member {
        member: entry.to_string(),
        source,
    };
    if let Some(cfg) = builtin::scenario(entry) {
        let text = toml::to_string(&cfg).expect("a config serialises");
        return load_str(&text, sets).map_err(err);
    }
    let path = base.join(entry);
    let text = std::fs::read_to_string(&path).map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => err(ConfigError::UnknownBuiltin {
            name: entry.to_string(),
            available: builtin::SCENARIOS
                .iter()
                .map(|s| s.0)
                .collect::<Vec<_>>()
                .join(", ")
                + " (or a scenario TOML file)",
        }),
        _ => StudyError::Io {
            path: path.clone(),
            source,
        },
    })?;
    load_str(&text, sets).map_err(err)
}

impl Study {
    /// A built-in study by name, or a study TOML file, with `sets` applied to every member.
    pub fn load(name_or_path: &str, sets: &[String]) -> Result<Study, StudyError> {
        if let Some((name, _, members)) = builtin::STUDIES.iter().find(|s| s.0 == name_or_path) {
            let members = members
                .iter()
                .map(|m| member(m, Path::new("."), sets))
                .collect::<Result<Vec<_>, _>>()?;
            return Study::new(name.to_string(), members);
        }
        let path = Path::new(name_or_path);
        if !path.is_file() {
            if builtin::scenario(name_or_path).is_some() {
                return Err(StudyError::IsScenario(name_or_path.to_string()));
            }
            return Err(StudyError::Unknown {
                name: name_or_path.to_string(),
                available: builtin::STUDIES
                    .iter()
                    .map(|s| s.0)
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| StudyError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Study::from_toml(&text, path, sets)
    }

    /// Parses a study file's text; `path` names it in errors and anchors relative paths.
    pub fn from_toml(text: &str, path: &Path, sets: &[String]) -> Result<Study, StudyError> {
        let file: StudyFile = toml::from_str(text).map_err(|e| StudyError::Format {
            path: path.to_path_buf(),
            why: e.to_string(),
        })?;
        if file.scenarios.is_empty() {
            return Err(StudyError::Format {
                path: path.to_path_buf(),
                why: "`scenarios` is empty: list at least one scenario".into(),
            });
        }
        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "study".into())
        });
        let base = path.parent().unwrap_or(Path::new("."));
        let all_sets: Vec<String> = file.set.iter().chain(sets).cloned().collect();
        let members = file
            .scenarios
            .iter()
            .map(|m| member(m, base, &all_sets))
            .collect::<Result<Vec<_>, _>>()?;
        Study::new(name, members)
    }

    /// A study of already resolved configurations; names must differ (one directory each).
    pub fn new(name: String, members: Vec<Config>) -> Result<Study, StudyError> {
        for (i, m) in members.iter().enumerate() {
            if members[..i].iter().any(|o| o.name == m.name) {
                return Err(StudyError::DuplicateName(m.name.clone()));
            }
        }
        Ok(Study { name, members })
    }
}

/// What became of one member.
#[derive(Debug, Clone)]
pub struct MemberOutcome {
    /// The configuration it ran with.
    pub config: Config,
    /// Its directory, relative to the study directory.
    pub dir: String,
    /// Wall time of the member, s (also for a failure).
    pub wall_s: f64,
    /// Its summary, or the error that stopped it.
    pub result: Result<ScenarioSummary, String>,
}

impl MemberOutcome {
    /// The summary if the member finished.
    pub fn summary(&self) -> Option<&ScenarioSummary> {
        self.result.as_ref().ok()
    }
}

/// What happens during a study, for progress reporting.
#[derive(Debug)]
pub enum StudyEvent<'a> {
    /// Member `index` of `count` starts, into `dir`.
    Start {
        index: usize,
        count: usize,
        config: &'a Config,
        dir: &'a Path,
    },
    /// Progress of member `index` (members running side by side interleave theirs).
    Progress {
        index: usize,
        progress: Progress<'a>,
    },
    /// Member `index` ended.
    Done {
        index: usize,
        outcome: &'a MemberOutcome,
    },
}

/// The result of a whole study.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    pub name: String,
    pub members: Vec<MemberOutcome>,
    pub findings: Vec<Finding>,
    /// Figure files written, relative to the study directory (PNG and SVG).
    pub figures: Vec<String>,
    /// Problems that did not stop the study (figures that could not be drawn).
    pub warnings: Vec<String>,
}

impl StudyOutcome {
    /// Names of the members that failed.
    pub fn failed(&self) -> Vec<&str> {
        self.members
            .iter()
            .filter(|m| m.result.is_err())
            .map(|m| m.config.name.as_str())
            .collect()
    }
}

/// How a study's members share the machine ([`run`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// Members running at the same time.
    pub at_once: usize,
    /// `run.threads` given to each member run side by side (0: the member's own setting).
    pub threads_each: usize,
}

impl Schedule {
    /// Side by side when every member leaves `run.threads` at its default (0) and there
    /// are at least two: all members at once, the `cores` shared out among them (at least
    /// one thread each, so more members than cores share the cores). Otherwise one after
    /// another, each with its own `run.threads`.
    ///
    /// Why: the members' lattices are small next to the cores' caches and a coupled step
    /// has serial stretches (force assembly, DEM, output), so one run does not keep two
    /// cores busy. Measured on the 2-core machine of the README (demo-s100 and demo-s92,
    /// 200 equilibration steps and 0.25 s of shaking each): one after another with 2
    /// threads each 29.4 + 29.2 = 58.6 s, side by side with 1 thread each 41.2 s; the whole
    /// `study demo` 12 min 25 s one after another (session 7), 10 min 20 s side by side
    /// (session 8, by the members' monotonic clocks). The results do not depend on the
    /// thread count (bit for bit: `tests/study_end_to_end.rs`).
    pub fn of(study: &Study, cores: usize) -> Schedule {
        let n = study.members.len();
        if n >= 2 && study.members.iter().all(|m| m.run.threads == 0) {
            Schedule {
                at_once: n,
                threads_each: (cores / n).max(1),
            }
        } else {
            Schedule {
                at_once: 1,
                threads_each: 0,
            }
        }
    }
}

/// What the members' threads share while a study runs.
struct Shared<'a, 'b> {
    on_event: &'a mut (dyn FnMut(StudyEvent<'_>) + Send + 'b),
    /// Finished members, by index.
    done: Vec<Option<MemberOutcome>>,
    /// The first failure to write the study's own files.
    error: Option<StudyError>,
}

/// Runs every member of `study` into `out/<name>/` ([`Schedule::of`] the available
/// cores: side by side or one after another), then writes `out/summary.json`,
/// `out/report.md` and `out/figures/`. Only failures to write the study's own files are
/// errors; a member's failure is recorded and the others run. The summary and report
/// are rewritten each time a member ends, listing the members finished so far in the
/// study's order.
pub fn run(
    study: &Study,
    out: &Path,
    on_event: &mut (dyn FnMut(StudyEvent<'_>) + Send),
) -> Result<StudyOutcome, StudyError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::Io {
        path: out.to_path_buf(),
        source: e,
    })?;
    let count = study.members.len();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let plan = Schedule::of(study, cores);
    let shared = std::sync::Mutex::new(Shared {
        on_event,
        done: vec![None; count],
        error: None,
    });
    let lock = || shared.lock().unwrap_or_else(|e| e.into_inner());
    let run_member = |index: usize, cfg: &Config| {
        let dir = out.join(&cfg.name);
        let wall = Instant::now();
        let result = run::run(cfg, &dir, &mut |p| {
            (lock().on_event)(StudyEvent::Progress { index, progress: p })
        })
        .map_err(|e| e.to_string());
        let member = MemberOutcome {
            config: cfg.clone(),
            dir: cfg.name.clone(),
            wall_s: wall.elapsed().as_secs_f64(),
            result,
        };
        let mut sh = lock();
        (sh.on_event)(StudyEvent::Done {
            index,
            outcome: &member,
        });
        sh.done[index] = Some(member);
        let members: Vec<MemberOutcome> = sh.done.iter().flatten().cloned().collect();
        let so_far = StudyOutcome {
            name: study.name.clone(),
            findings: findings::evaluate(&members),
            members,
            figures: Vec::new(),
            warnings: Vec::new(),
        };
        if let Err(e) = write(out, &so_far) {
            sh.error.get_or_insert(e);
        }
    };
    let start = |index: usize, cfg: &Config| {
        let dir = out.join(&cfg.name);
        (lock().on_event)(StudyEvent::Start {
            index,
            count,
            config: cfg,
            dir: &dir,
        });
    };
    if plan.at_once > 1 {
        let members: Vec<Config> = study
            .members
            .iter()
            .map(|m| {
                let mut m = m.clone();
                m.run.threads = plan.threads_each;
                m
            })
            .collect();
        std::thread::scope(|s| {
            for (index, cfg) in members.iter().enumerate() {
                start(index, cfg);
                let run_member = &run_member;
                s.spawn(move || run_member(index, cfg));
            }
        });
    } else {
        for (index, cfg) in study.members.iter().enumerate() {
            start(index, cfg);
            run_member(index, cfg);
        }
    }
    let shared = shared.into_inner().unwrap_or_else(|e| e.into_inner());
    if let Some(e) = shared.error {
        return Err(e);
    }
    let mut outcome = StudyOutcome {
        name: study.name.clone(),
        members: shared.done.into_iter().flatten().collect(),
        findings: Vec::new(),
        figures: Vec::new(),
        warnings: Vec::new(),
    };
    let runs = figure_runs(out, &outcome.members);
    if !runs.is_empty() {
        match draw_study(&runs, &out.join(output::FIGURES_DIR)) {
            Ok(files) => {
                outcome.figures = files
                    .iter()
                    .filter_map(|f| f.strip_prefix(out).ok())
                    .map(|f| f.to_string_lossy().replace('\\', "/"))
                    .collect()
            }
            Err(e) => outcome.warnings.push(format!("figures: {e}")),
        }
    }
    outcome.findings = findings::evaluate(&outcome.members);
    write(out, &outcome)?;
    Ok(outcome)
}

/// The members that wrote series, with legend labels: "S = 92 %" (from their resolved
/// config), the scenario name added where labels coincide, "(failed)" for failures.
fn figure_runs(out: &Path, members: &[MemberOutcome]) -> Vec<(PathBuf, String)> {
    let present: Vec<(&MemberOutcome, PathBuf)> = members
        .iter()
        .map(|m| (m, out.join(&m.dir)))
        .filter(|(_, d)| output::is_run_dir(d))
        .collect();
    let labels: Vec<String> = present.iter().map(|(_, d)| output::run_label(d)).collect();
    present
        .iter()
        .zip(&labels)
        .map(|((m, d), l)| {
            let mut label = if labels.iter().filter(|o| *o == l).count() > 1 {
                format!("{}, {l}", m.config.name)
            } else {
                l.clone()
            };
            if m.result.is_err() {
                label.push_str(" (failed)");
            }
            (d.clone(), label)
        })
        .collect()
}

/// `summary.json` of a study: `{"study", "scenarios": [...], "findings", "failed",
/// "figures", "warnings"}`. A finished scenario is its [`ScenarioSummary`] plus
/// `status = "ok"` and `dir`; a failed one has `name`, `target_saturation`,
/// `achieved_saturation = null`, `wall_s`, `probes = []`, `status = "failed"`, `error`.
pub fn summary_json(outcome: &StudyOutcome) -> serde_json::Value {
    let scenarios: Vec<serde_json::Value> = outcome
        .members
        .iter()
        .map(|m| match &m.result {
            Ok(s) => {
                let mut v = serde_json::to_value(s).expect("plain data");
                v["status"] = "ok".into();
                v["error"] = serde_json::Value::Null;
                v["dir"] = m.dir.clone().into();
                v
            }
            Err(e) => serde_json::json!({
                "name": m.config.name,
                "target_saturation": m.config.bubbles.target_saturation,
                "achieved_saturation": null,
                "wall_s": m.wall_s,
                "probes": [],
                "status": "failed",
                "error": e,
                "dir": m.dir,
            }),
        })
        .collect();
    serde_json::json!({
        "study": outcome.name,
        "scenarios": scenarios,
        "findings": outcome.findings,
        "failed": outcome.failed(),
        "figures": outcome.figures,
        "warnings": outcome.warnings,
    })
}

fn write(out: &Path, outcome: &StudyOutcome) -> Result<(), StudyError> {
    let json = serde_json::to_string_pretty(&summary_json(outcome)).expect("plain data");
    output::write_atomic(&out.join(SUMMARY_FILE), json.as_bytes())?;
    let md = report::render(outcome);
    output::write_atomic(&out.join(REPORT_FILE), md.as_bytes())?;
    Ok(())
}
