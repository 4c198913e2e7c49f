//! Invariant: `run::resume` refuses what it cannot continue exactly, with an error that
//! names the file and the reason, and leaves the run directory's outputs as they were: a
//! run whose only checkpoint is corrupted, one whose `config.toml` was edited since its
//! checkpoints were written, and a directory that is not a run.

use std::fs;

use crate::common::{flip_a_bit, stopped_after_3_steps, tmp_dir};
use quicksand_scenario::checkpoint::{checkpoint_path, CheckpointError};
use quicksand_scenario::run::{self, Control, RunError};

/// A tiny run stopped after 3 shaking steps (one checkpoint, one sample row).
fn stopped_run(name: &str) -> std::path::PathBuf {
    let dir = stopped_after_3_steps(name);
    assert!(checkpoint_path(&dir, 3).exists());
    dir
}

#[test]
fn an_only_checkpoint_that_is_corrupted_is_refused_naming_the_reason() {
    let dir = stopped_run("only-corrupt");
    flip_a_bit(&checkpoint_path(&dir, 3));
    let ru = fs::read(dir.join("series/ru.csv")).unwrap();
    let e = run::resume(&dir, &mut |_| {}, &Control::default()).unwrap_err();
    assert!(
        matches!(e, RunError::Checkpoint(CheckpointError::NoValid { .. })),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("no valid checkpoint")
            && msg.contains("ckpt_000000000003.qsck")
            && msg.contains("checksum"),
        "{msg}"
    );
    assert_eq!(fs::read(dir.join("series/ru.csv")).unwrap(), ru);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn an_edited_configuration_is_refused_naming_the_line() {
    let dir = stopped_run("edited");
    let path = dir.join("config.toml");
    let text = fs::read_to_string(&path).unwrap();
    assert!(text.contains("mach_limit = 0.5"));
    fs::write(&path, text.replace("mach_limit = 0.5", "mach_limit = 0.4")).unwrap();
    let msg = run::resume(&dir, &mut |_| {}, &Control::default())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("another configuration") && msg.contains("mach_limit = 0.4"),
        "{msg}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_directory_that_is_not_a_run_is_refused() {
    let dir = tmp_dir("not-a-run");
    fs::create_dir_all(&dir).unwrap();
    let msg = run::resume(&dir, &mut |_| {}, &Control::default())
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("config.toml") && msg.contains("run directory"),
        "{msg}"
    );
}
