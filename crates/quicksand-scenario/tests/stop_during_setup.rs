//! Invariant: a stop raised during the set-up (through [`Control::stop`], as SIGINT does)
//! ends the run promptly — inside the pluviation, or before the next equilibration step —
//! with [`RunError::Interrupted`] naming the phase and saying that nothing resumable was
//! written; no checkpoint or series exists, and a resume of the directory is refused with
//! a clear error rather than continuing from nothing.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::common::{tiny, tmp_dir};
use quicksand_scenario::run::{self, Control, RunError};

/// Runs the tiny scenario, raising the stop flag at the first progress report for which
/// `at` holds; returns the phase the run says it stopped in, and its message.
fn stop_at(name: &str, at: impl Fn(&run::Progress<'_>) -> bool + Sync) -> (String, String) {
    let dir = tmp_dir(name);
    let stop = AtomicBool::new(false);
    let r = run::run_with_control(
        &tiny(),
        &dir,
        &mut |p| {
            if at(&p) {
                stop.store(true, Ordering::Relaxed);
            }
        },
        &Control {
            stop: Some(&stop),
            stop_after_steps: None,
        },
    );
    let e = r.expect_err("stopped");
    let msg = e.to_string();
    let RunError::Interrupted {
        step: 0,
        checkpoint: None,
        phase,
        ..
    } = e
    else {
        panic!("expected a set-up stop, got {e:?}");
    };
    assert!(
        msg.contains("nothing resumable was written") && msg.contains("run the scenario again"),
        "{msg}"
    );
    assert!(
        !dir.join("checkpoints").exists(),
        "a checkpoint was written"
    );
    assert!(!dir.join("series").exists(), "series were written");
    let refused = run::resume(&dir, &mut |_| {}, &Control::default())
        .expect_err("nothing to resume")
        .to_string();
    assert!(refused.contains("no valid checkpoint"), "{refused}");
    let _ = std::fs::remove_dir_all(&dir);
    (phase, msg)
}

#[test]
fn a_stop_during_the_pluviation_ends_it_there() {
    // Raised just before the pluviation starts: only a pluviation that polls the flag
    // names itself; one that ran to its end would be caught after it.
    let (phase, msg) = stop_at("setup-pluviation", |p| {
        p.phase == "setup" && p.message.starts_with("pluviating")
    });
    assert_eq!(phase, "pluviation");
    assert!(
        msg.contains("stopped during the set-up (pluviation)"),
        "{msg}"
    );
}

#[test]
fn a_stop_during_the_equilibration_ends_it_before_the_next_step() {
    // The report of equilibration step 0 comes after that step: the stop is seen before
    // step 1 of the tiny scenario's 5.
    let (phase, _) = stop_at("setup-equilibration", |p| {
        p.phase == "equilibrate" && p.step == 0
    });
    assert_eq!(phase, "equilibration step 1 of 5");
}
