//! `quicksand study [NAME|FILE] [--out DIR] [--set k=v]...`: the members one after another,
//! each with the run command's progress reporting, then the study's summary, report and
//! figures (the logic is `quicksand_scenario::study`).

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
    let mut rep: Option<Reporter> = None;
    let outcome = study::run(&st, &out, &mut |ev| match ev {
        StudyEvent::Start {
            index,
            count,
            config,
            dir,
        } => {
            eprintln!(
                "[{}/{count}] {} → {}",
                index + 1,
                config.name,
                dir.display()
            );
            rep = Some(Reporter::new(&config.name));
        }
        StudyEvent::Progress(p) => {
            if let Some(r) = rep.as_mut() {
                r.report(p);
            }
        }
        StudyEvent::Done { outcome, .. } => {
            if let Some(r) = rep.take() {
                r.finish();
            }
            match &outcome.result {
                Ok(_) => eprintln!("{}: done in {:.0} s", outcome.config.name, outcome.wall_s),
                Err(e) => eprintln!(
                    "{}: FAILED after {:.0} s: {e} (continuing with the next scenario)",
                    outcome.config.name, outcome.wall_s
                ),
            }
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
