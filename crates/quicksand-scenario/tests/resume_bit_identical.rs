//! Invariant: a run stopped after some step (by its stop flag or a step limit) and
//! continued with `run::resume` writes series and VTK files byte-identical to an
//! uninterrupted run of the same configuration — also when output was written after the
//! checkpoint it resumes from (a crash: those rows are cut, without duplicates or gaps), and
//! when the newest checkpoint is corrupted (the older valid one is used, and the refused one
//! reported and set aside).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

use crate::common::{
    assert_same_outputs, flip_a_bit, rows, tiny, tiny_stopped_after, tmp_dir, TINY_STEPS,
};
use quicksand_scenario::checkpoint::{checkpoint_path, list_checkpoints};
use quicksand_scenario::run::{self, Control, RunError};

/// The uninterrupted run, made once for every test of this file.
fn reference() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = tmp_dir("reference");
        let s = run::run(&tiny(), &d, &mut |_| {}).expect("the tiny run finishes");
        assert_eq!(s.lbm_steps, TINY_STEPS);
        d
    })
}

fn steps_on_disk(dir: &Path) -> Vec<u64> {
    let mut v: Vec<u64> = list_checkpoints(dir).unwrap().iter().map(|c| c.0).collect();
    v.sort();
    v
}

fn stopped_at(r: Result<run::ScenarioSummary, RunError>) -> (u64, PathBuf) {
    match r {
        Err(RunError::Interrupted {
            step,
            checkpoint: Some(c),
            ..
        }) => (step, c),
        other => panic!("expected a stop with a checkpoint, got {other:?}"),
    }
}

#[test]
fn stopped_by_the_flag_and_resumed_equals_uninterrupted() {
    let dir = tmp_dir("flag");
    let stop = AtomicBool::new(false);
    // Raised from the progress callback at the sample of step 8: the runner sees it before
    // step 9, finishes that step and stops.
    let r = run::run_with_control(
        &tiny(),
        &dir,
        &mut |p| {
            if p.phase == "shake" && p.step >= 8 {
                stop.store(true, Ordering::Relaxed);
            }
        },
        &Control {
            stop: Some(&stop),
            stop_after_steps: None,
        },
    );
    let (step, ckpt) = stopped_at(r);
    assert_eq!(step, 9);
    assert_eq!(ckpt, checkpoint_path(&dir, 9));
    assert_eq!(steps_on_disk(&dir), [6, 9]);
    assert_eq!(rows(&dir, "ru"), 4, "samples at steps 2, 4, 6, 8");
    assert!(!dir.join("summary.json").exists());

    let s = run::resume(&dir, &mut |_| {}, &Control::default()).unwrap();
    assert_eq!(s.lbm_steps, TINY_STEPS);
    assert_same_outputs(reference(), &dir);
    let record: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["resumed_from_steps"], serde_json::json!([9]));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn output_written_after_the_checkpoint_is_cut_on_resume() {
    let dir = tmp_dir("crash");
    let r = tiny_stopped_after(&dir, 11);
    assert_eq!(stopped_at(r).0, 11);
    // As if the process had died after step 11, before its checkpoint: the newest is then
    // step 6's (3 rows), and the series hold 5 rows.
    fs::remove_file(checkpoint_path(&dir, 11)).unwrap();
    assert_eq!(rows(&dir, "settlement"), 5);
    let mut resumed_from = String::new();
    run::resume(
        &dir,
        &mut |p| {
            if p.phase == "setup" {
                resumed_from = p.message.clone();
            }
        },
        &Control::default(),
    )
    .unwrap();
    assert!(resumed_from.contains("ckpt_000000000006"), "{resumed_from}");
    assert_same_outputs(reference(), &dir);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_corrupted_newest_checkpoint_falls_back_to_the_older_one() {
    let dir = tmp_dir("corrupt");
    let r = tiny_stopped_after(&dir, 13);
    let (_, newest) = stopped_at(r);
    assert_eq!(steps_on_disk(&dir), [6, 12, 13]);
    flip_a_bit(&newest);
    let mut warnings = Vec::new();
    run::resume(
        &dir,
        &mut |p| {
            if p.phase == "warning" {
                warnings.push(p.message.clone());
            }
        },
        &Control::default(),
    )
    .unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("ckpt_000000000013.qsck") && warnings[0].contains("checksum"),
        "{}",
        warnings[0]
    );
    let aside = newest.with_extension("qsck.rejected");
    assert!(aside.exists(), "the refused checkpoint is kept aside");
    assert_same_outputs(reference(), &dir);
    // The resumed run's own checkpoints replace it; the end's is the newest.
    assert_eq!(*steps_on_disk(&dir).last().unwrap(), TINY_STEPS);
    let _ = fs::remove_dir_all(&dir);
}
