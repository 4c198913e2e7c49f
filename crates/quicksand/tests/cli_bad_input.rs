//! Invariant: bad flags give a clear error naming the flag, the value and the allowed
//! range, exit with code 2, and never panic; `--json` output is one JSON object.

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

fn refused(args: &[&str], must_mention: &[&str]) {
    let (code, _, err) = quicksand(args);
    assert_eq!(code, 2, "{args:?}: exit {code}, stderr {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for m in must_mention {
        assert!(
            err.contains(m),
            "{args:?}: stderr {err:?} does not mention {m:?}"
        );
    }
}

#[test]
fn tau_not_above_half_is_refused() {
    refused(
        &["verify", "poiseuille", "--tau", "0.5"],
        &["--tau", "0.5", "> 0.5"],
    );
    refused(
        &["verify", "taylor-green", "--tau", "-1"],
        &["--tau", "> 0.5"],
    );
}

#[test]
fn unknown_lattice_is_refused() {
    refused(
        &["verify", "poiseuille", "--lattice", "d3q99"],
        &["--lattice", "d3q99", "d3q15, d3q19, d3q27"],
    );
}

#[test]
fn small_boxes_are_refused() {
    refused(&["verify", "poiseuille", "--n", "2"], &["--n", ">= 4"]);
    refused(&["bench", "lbm", "--n", "4"], &["--n", ">= 8"]);
    refused(
        &["bench", "lbm", "--precision", "f16"],
        &["--precision", "f32, f64"],
    );
}

#[test]
fn unknown_precision_is_refused() {
    for case in ["coexistence", "laplace", "poiseuille", "taylor-green"] {
        refused(
            &["verify", case, "--precision", "f16"],
            &["--precision", "\"f16\"", "f32, f64"],
        );
    }
}

#[test]
fn unknown_studies_are_refused() {
    refused(&["study", "nosuch"], &["nosuch", "demo", "paper"]);
    refused(
        &["study", "demo-s100"],
        &["scenario", "quicksand run demo-s100"],
    );
    refused(
        &["study", "demo", "--set", "grains.cont=3"],
        &["grains.cont", "grains.count"],
    );
}

#[test]
fn json_output_is_one_object() {
    let (code, out, _) = quicksand(&["verify", "poiseuille", "--n", "4", "--tau", "1.0", "--json"]);
    assert_eq!(code, 0, "{out}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    for k in [
        "case",
        "pass",
        "metrics",
        "reference",
        "tolerance",
        "inputs",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["inputs"]["precision"], "f64", "the default storage");
}
