//! `quicksand study [NAME|FILE] [--out DIR] [--set k=v]...`: the members side by side or
//! one after another (`quicksand_scenario::study::Schedule`), each with the run command's
//! progress reporting, then the study's summary, report and figures (the logic is
//! `quicksand_scenario::study`).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use quicksand_scenario::run::default_out;
use quicksand_scenario::study::{self, Study, StudyEvent, REPORT_FILE, SUMMARY_FILE};

use super::run::Reporter;

/// Exit code when the study ran to its end but one or more scenarios failed.
pub const EXIT_MEMBER_FAILED: u8 = 5;

pub fn study(name: &str, out: Option<PathBuf>, sets: &[String]) -> anyhow::Result<ExitCode> {
    let st = Study::load(name, sets)?;
    let out = default_out(&st.name, out.as_deref());
    eprintln!(
        "study {}: {} scenario(s) [{}] into {}",
        st.name,
        st.members.len(),
        st.members
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        out.display()
    );
    // One reporter per running member (they may run side by side: study::Schedule).
    let bars = indicatif::MultiProgress::new();
    let terminal = std::io::stderr().is_terminal();
    let say = |line: &str| {
        if !terminal || bars.println(line).is_err() {
            eprintln!("{line}");
        }
    };
    let mut reps: Vec<Option<Reporter>> = (0..st.members.len()).map(|_| None).collect();
    let outcome = study::run(&st, &out, &mut |ev| match ev {
        StudyEvent::Start {
            index,
            count,
            config,
            dir,
        } => {
            let line = format!(
                "[{}/{count}] {} → {}",
                index + 1,
                config.name,
                dir.display()
            );
            say(&line);
            reps[index] = Some(Reporter::with_bars(&config.name, Some(&bars)));
        }
        StudyEvent::Progress { index, progress } => {
            if let Some(r) = reps[index].as_mut() {
                r.report(progress);
            }
        }
        StudyEvent::Done { index, outcome } => {
            if let Some(r) = reps[index].take() {
                r.finish();
            }
            let line = match &outcome.result {
                Ok(_) => format!("{}: done in {:.0} s", outcome.config.name, outcome.wall_s),
                Err(e) => format!(
                    "{}: FAILED after {:.0} s: {e} (the other scenarios go on)",
                    outcome.config.name, outcome.wall_s
                ),
            };
            say(&line);
        }
    })?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    for f in &outcome.findings {
        eprintln!("({}) {}: {}", f.id, f.claim, f.verdict);
    }
    eprintln!(
        "study {}: {} and {} in {}",
        outcome.name,
        SUMMARY_FILE,
        REPORT_FILE,
        out.display()
    );
    println!(
        "{}",
        serde_json::to_string_pretty(&study::summary_json(&outcome))?
    );
    let failed = outcome.failed();
    if failed.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "study {}: {} scenario(s) failed: {}",
            outcome.name,
            failed.len(),
            failed.join(", ")
        );
        Ok(ExitCode::from(EXIT_MEMBER_FAILED))
    }
}
