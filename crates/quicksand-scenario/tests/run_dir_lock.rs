//! Invariant: one process at a time writes into a run directory. While a run (or resume)
//! holds `DIR/.lock`, a second run or resume into `DIR` is refused with
//! [`RunError::Locked`], naming the directory and the holder, and changes no byte of
//! anything in it; once the holder is gone, the `.lock` file it left behind blocks nothing.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::common::{stopped_after_3_steps, tiny, tmp_dir};
use quicksand_scenario::run::{self, Control, RunError, LOCK_FILE};

/// Every file under `dir`, by relative path, with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, d: &Path, m: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, m);
            } else {
                m.insert(p.strip_prefix(root).unwrap().into(), fs::read(&p).unwrap());
            }
        }
    }
    let mut m = BTreeMap::new();
    walk(dir, dir, &mut m);
    m
}

/// Holds `dir`'s lock as another quicksand process would (an own open file: `flock`
/// locks of two open files conflict even within one process).
fn hold_lock(dir: &Path) -> File {
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(dir.join(LOCK_FILE))
        .unwrap();
    // The run that stopped released it: no run spawns a child process any more (one
    // that did held a copy of the lock's open file until it executed: `run::lock`).
    f.try_lock().expect("nobody else holds it");
    f.set_len(0).unwrap();
    f.write_all(b"pid 4242 on elsewhere\n").unwrap();
    f
}

fn assert_locked(r: Result<run::ScenarioSummary, RunError>, dir: &Path) {
    let e = r.expect_err("refused");
    let msg = e.to_string();
    assert!(matches!(e, RunError::Locked { .. }), "{e:?}");
    assert!(
        msg.contains(&dir.display().to_string())
            && msg.contains("in use")
            && msg.contains("pid 4242 on elsewhere"),
        "{msg}"
    );
}

#[test]
fn a_locked_directory_refuses_a_run_and_a_resume_and_keeps_every_byte() {
    let dir = stopped_after_3_steps("lock-held");
    let lock = hold_lock(&dir);
    let before = snapshot(&dir);
    assert!(before.len() > 10, "{:?}", before.keys());
    assert_locked(run::run(&tiny(), &dir, &mut |_| {}), &dir);
    assert_locked(run::resume(&dir, &mut |_| {}, &Control::default()), &dir);
    assert_eq!(
        snapshot(&dir),
        before,
        "a refused run changed the directory"
    );
    // The holder ends (as a crashed one would): its lock file is left, and blocks nothing.
    drop(lock);
    let s = run::resume(&dir, &mut |_| {}, &Control::default()).unwrap();
    assert_eq!(s.lbm_steps, crate::common::TINY_STEPS);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_run_in_progress_holds_its_directory() {
    let dir = tmp_dir("lock-running");
    let mut second: Option<Result<run::ScenarioSummary, RunError>> = None;
    // A second run into the same directory, started while the first is shaking.
    let first = run::run(&tiny(), &dir, &mut |p| {
        if p.phase == "shake" && second.is_none() {
            second = Some(run::run(&tiny(), &dir, &mut |_| {}));
        }
    });
    let e = second.expect("the first run reached shaking").unwrap_err();
    assert!(matches!(e, RunError::Locked { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains(&format!("pid {} on", std::process::id())),
        "{e}"
    );
    assert_eq!(first.unwrap().lbm_steps, crate::common::TINY_STEPS);
    let _ = fs::remove_dir_all(&dir);
}
