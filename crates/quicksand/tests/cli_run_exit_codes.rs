//! Invariant: `quicksand run` exits with its documented codes — 3 when stopped (SIGTERM,
//! or the step limit) after writing a checkpoint, which `--resume DIR` then continues to
//! the end (0); 4 when the simulation becomes unstable, naming step, place and quantity;
//! 2 for a directory that cannot be resumed, and for a run or resume into a directory
//! another run is writing (naming the holder's pid) — and never panics.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The demo's physics on a 22 × 22 × 48 lattice with 20 grains: about a second of set-up,
/// then ~150 LBM steps per second; `duration_s` prototype seconds of shaking (one LBM step
/// is 6.944e-4 s), checkpoints every 6 steps.
fn tiny(dir: &Path, duration_s: f64) -> Vec<String> {
    let mut v: Vec<String> = vec!["run".into(), "demo-s100".into(), "--out".into()];
    v.push(dir.display().to_string());
    for s in [
        "domain.nodes=[22,22,48]",
        "grains.count=20",
        "run.equilibration_steps=5",
        "probes.depths_m_prototype=[0.3]",
        "probes.interval_s_prototype=0.0014",
        "output.checkpoint_interval_s=0.004",
        "output.figures=false",
    ] {
        v.push("--set".into());
        v.push(s.into());
    }
    v.push("--set".into());
    v.push(format!("run.duration_s={duration_s}"));
    v
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qs-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn quicksand(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quicksand"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn code_and_stderr(o: &Output) -> (i32, String) {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    (o.status.code().unwrap_or(-1), err)
}

fn has_checkpoint(dir: &Path) -> bool {
    std::fs::read_dir(dir.join("checkpoints"))
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .any(|e| e.file_name().to_string_lossy().ends_with(".qsck"))
        })
        .unwrap_or(false)
}

#[test]
fn a_step_limit_stops_with_3_and_resume_finishes_with_0() {
    let dir = tmp_dir("limit");
    let mut args = tiny(&dir, 0.0125);
    args.extend(["--stop-after-steps".into(), "7".into()]);
    let (code, err) = code_and_stderr(&quicksand(&args));
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("stopped after LBM step 7 of 32") && err.contains("--resume"),
        "{err}"
    );
    let o = quicksand(&["run".into(), "--resume".into(), dir.display().to_string()]);
    let (code, err) = code_and_stderr(&o);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("resuming from"), "{err}");
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON summary");
    assert_eq!(summary["lbm_steps"], 32);
    assert!(dir.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_stops_after_the_step_with_a_checkpoint_and_3() {
    let dir = tmp_dir("sigterm");
    // 0.5 prototype seconds: 720 steps, far longer than the wait below.
    let mut child = Command::new(env!("CARGO_BIN_EXE_quicksand"))
        .args(tiny(&dir, 0.5))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    let t0 = Instant::now();
    // The first periodic checkpoint shows that the shaking has begun.
    while !has_checkpoint(&dir) {
        if t0.elapsed() > Duration::from_secs(60) || child.try_wait().unwrap().is_some() {
            let _ = child.kill();
            panic!("no checkpoint appeared: {:?}", child.wait_with_output());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let (code, err) = code_and_stderr(&out);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("stopping after this LBM step"), "{err}");
    let step: u64 = err
        .split("stopped after LBM step ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in {err}"));
    assert!(step < 720, "{err}");
    let ckpt = dir
        .join("checkpoints")
        .join(format!("ckpt_{step:012}.qsck"));
    assert!(ckpt.exists(), "{} missing: {err}", ckpt.display());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unstable_run_exits_4_naming_step_place_and_quantity() {
    let dir = tmp_dir("unstable");
    let mut args = tiny(&dir, 0.0125);
    args.extend(["--set".into(), "run.mach_limit=1e-9".into()]);
    let (code, err) = code_and_stderr(&quicksand(&args));
    assert_eq!(code, 4, "{err}");
    assert!(
        err.contains("unstable at LBM step")
            && err.contains("lattice Mach number")
            && err.contains("at node ("),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resuming_what_is_not_a_run_exits_2() {
    let dir = tmp_dir("not-a-run");
    std::fs::create_dir_all(&dir).unwrap();
    let (code, err) = code_and_stderr(&quicksand(&[
        "run".into(),
        "--resume".into(),
        dir.display().to_string(),
    ]));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("config.toml"), "{err}");
    let (code, err) = code_and_stderr(&quicksand(&[
        "run".into(),
        "demo-s100".into(),
        "--resume".into(),
        dir.display().to_string(),
    ]));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--resume"), "{err}");
}

#[test]
fn a_second_run_into_a_directory_in_use_exits_2_naming_the_holder() {
    let dir = tmp_dir("in-use");
    let mut first = Command::new(env!("CARGO_BIN_EXE_quicksand"))
        .args(tiny(&dir, 0.5))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    let holder = format!("pid {} on", first.id());
    let t0 = Instant::now();
    while !has_checkpoint(&dir) {
        if t0.elapsed() > Duration::from_secs(60) || first.try_wait().unwrap().is_some() {
            let _ = first.kill();
            panic!("no checkpoint appeared: {:?}", first.wait_with_output());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let (code, err) = code_and_stderr(&quicksand(&tiny(&dir, 0.0125)));
    let (resume_code, resume_err) = code_and_stderr(&quicksand(&[
        "run".into(),
        "--resume".into(),
        dir.display().to_string(),
    ]));
    // The first run is unharmed: it still stops cleanly with its checkpoint.
    let killed = Command::new("kill")
        .args(["-TERM", &first.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let (first_code, first_err) = code_and_stderr(&first.wait_with_output().unwrap());
    assert_eq!(code, 2, "{err}");
    assert_eq!(resume_code, 2, "{resume_err}");
    for e in [&err, &resume_err] {
        assert!(
            e.contains("is in use")
                && e.contains(&holder)
                && e.contains(&dir.display().to_string()),
            "{e}"
        );
    }
    assert_eq!(first_code, 3, "{first_err}");
    assert!(first_err.contains("stopped after LBM step"), "{first_err}");
    let _ = std::fs::remove_dir_all(&dir);
}
