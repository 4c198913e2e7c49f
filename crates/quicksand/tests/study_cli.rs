//! Invariant: `quicksand study FILE --out DIR` runs every member into DIR/<scenario>/,
//! writes DIR/summary.json, DIR/report.md and DIR/figures/, prints the summary as one JSON
//! object on stdout and exits 0 when every member finished; `show NAME --json` carries
//! `derived.projected_hours`: null with a note, or measured with `--measure`.

use std::fs;
use std::process::Command;

fn quicksand(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quicksand"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Shrinks the demo to a 16 × 16 × 40 lattice, 30 grains and a few tens of LBM steps.
const TINY: &[&str] = &[
    "domain.nodes = [16, 16, 40]",
    "domain.dx_m = 0.0012",
    "grains.count = 30",
    "bubbles.diameter_nodes = 8",
    // The cheap vapour bubbles (the demo's gas needs bubbles of >= 10 nodes).
    "bubbles.kind = \"vapour\"",
    "bubbles.top_pressure = \"laplace\"",
    "bubbles.depths_m_prototype = []",
    "probes.depths_m_prototype = [0.1, 0.25]",
    "run.duration_s = 0.04",
    "run.equilibration_steps = 20",
    "output.figures = false",
];

#[test]
fn a_tiny_study_file_runs_end_to_end() {
    let dir = std::env::temp_dir().join(format!("qs-study-cli-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let file = dir.join("tiny.toml");
    let sets: Vec<String> = TINY.iter().map(|s| format!("{s:?}")).collect();
    fs::write(
        &file,
        format!(
            "name = \"tiny\"\nscenarios = [\"demo-s100\", \"demo-s92\"]\nset = [{}]\n",
            sets.join(", ")
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let (code, stdout, stderr) = quicksand(&[
        "study",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "stderr: {stderr}");
    for p in [
        "summary.json",
        "report.md",
        "figures/fig08_ru.png",
        "demo-s100/summary.json",
        "demo-s92/series/ru.csv",
    ] {
        assert!(out.join(p).is_file(), "{p} missing; stderr: {stderr}");
    }
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON object");
    assert_eq!(v["study"], "tiny");
    assert_eq!(v["scenarios"].as_array().unwrap().len(), 2);
    assert_eq!(v["findings"].as_array().unwrap().len(), 4);
    let on_disk: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(on_disk, v);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn show_reports_the_projection_only_when_measured() {
    let (code, out, err) = quicksand(&["show", "paper-s100", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(v["derived"]["projected_hours"].is_null());
    assert!(v["derived"]["projection_note"]
        .as_str()
        .unwrap()
        .contains("--measure"));

    let mut args = vec![
        "show",
        "demo-s100",
        "--json",
        "--measure",
        "--measure-steps",
        "2",
    ];
    let sets: Vec<String> = TINY.iter().map(|s| s.replace(' ', "")).collect();
    for s in &sets {
        args.push("--set");
        args.push(s);
    }
    let (code, out, err) = quicksand(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let d = &v["derived"];
    let h = d["projected_hours"].as_f64().expect("measured hours");
    let ms = d["ms_per_step"].as_f64().unwrap();
    let steps = d["lbm_steps"].as_u64().unwrap() + 20;
    assert!(h > 0.0 && ms > 0.0);
    assert!((h - ms * steps as f64 / 3.6e6).abs() <= 1e-9 * h);
    assert_eq!(d["measurement"]["steps"], 2);
}
