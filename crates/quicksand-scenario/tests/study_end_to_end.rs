//! Invariant: a study runs its members (side by side or one after another) into DIR/<scenario>/ and writes
//! DIR/summary.json, DIR/report.md and DIR/figures/; a member that fails is recorded with
//! its error and the others still run. A tiny two-saturation study (16 × 16 × 40 lattice,
//! 30 grains, a few tens of LBM steps) plus one member that fails at set-up.

use std::fs;

use quicksand_scenario::config::{builtin, Config};
use quicksand_scenario::study::{self, Study, StudyEvent};

/// The demo shrunk through its fields to seconds of work.
fn tiny(s: f64) -> Config {
    let mut c = builtin::demo(s);
    c.name = format!("tiny-s{}", (s * 100.0).round());
    c.domain.nodes = [16, 16, 40];
    c.domain.dx_m = 0.0012;
    c.grains.count = 30;
    // The study's machinery on the cheap vapour bubbles (the demo's gas needs bubbles
    // of ≥ 10 nodes: its tiny run is tests/gas_bubbles.rs).
    c.bubbles.kind = "vapour".into();
    c.bubbles.top_pressure = "laplace".into();
    c.bubbles.depths_m_prototype = Vec::new();
    c.bubbles.diameter_nodes = 8.0;
    c.probes.depths_m_prototype = vec![0.1, 0.25];
    c.run.duration_s = Some(0.04);
    c.run.equilibration_steps = 20;
    c.output.figures = false;
    c.validate().expect("a valid tiny scenario");
    c
}

#[test]
fn a_tiny_study_writes_its_outputs_and_survives_a_failed_member() {
    let out = std::env::temp_dir().join(format!("qs-study-e2e-{}", std::process::id()));
    let _ = fs::remove_dir_all(&out);
    let mut bad = tiny(0.82);
    bad.name = "tiny-bad".into();
    // Below the 30-grain deposit (~0.5 m prototype): refused at set-up, after pluviation.
    bad.probes.depths_m_prototype = vec![5.0];
    let st = Study::new("tiny".into(), vec![tiny(1.0), bad, tiny(0.92)]).unwrap();
    let mut started = Vec::new();
    let mut done = 0;
    let outcome = study::run(&st, &out, &mut |ev| match ev {
        StudyEvent::Start { config, .. } => started.push(config.name.clone()),
        StudyEvent::Done { .. } => done += 1,
        StudyEvent::Progress { .. } => {}
    })
    .unwrap();
    assert_eq!(started, ["tiny-s100", "tiny-bad", "tiny-s92"]);
    assert_eq!(done, 3);
    assert_eq!(outcome.failed(), ["tiny-bad"]);
    for m in ["tiny-s100", "tiny-s92"] {
        for f in ["config.toml", "run.json", "summary.json", "series/ru.csv"] {
            assert!(out.join(m).join(f).is_file(), "{m}/{f} missing");
        }
    }
    assert!(out.join("figures/fig08_ru.png").is_file());
    let v: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["study"], "tiny");
    let sc = v["scenarios"].as_array().unwrap();
    assert_eq!(sc.len(), 3);
    assert_eq!(sc[0]["status"], "ok");
    assert_eq!(sc[0]["probes"].as_array().unwrap().len(), 2);
    assert!(sc[0]["probes"][0]["peak_ru"].is_number());
    assert_eq!(sc[1]["status"], "failed");
    assert!(
        sc[1]["error"]
            .as_str()
            .unwrap()
            .contains("outside the deposit"),
        "{}",
        sc[1]["error"]
    );
    assert!(sc[2]["achieved_saturation"].as_f64().unwrap() < 1.0);
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("`tiny-s92`") && md.contains("**FAILED**"));
    assert!(md.contains("](figures/fig08_ru.png)"));
    assert!(
        md.contains("partial"),
        "a 0.04 s run is flagged as partial shaking"
    );
    let _ = fs::remove_dir_all(&out);
}

/// Members run side by side (each on a share of the cores) give the series they give one
/// after another with two threads each, byte for byte: the schedule changes only the
/// thread count, which the results do not depend on (SPEC §7), and the concurrent runs
/// share no state.
#[test]
fn side_by_side_members_give_the_one_after_another_results() {
    let base = std::env::temp_dir().join(format!("qs-study-sched-{}", std::process::id()));
    let _ = fs::remove_dir_all(&base);
    let members = vec![tiny(1.0), tiny(0.92)];
    let side = Study::new("tiny".into(), members.clone()).unwrap();
    assert_eq!(study::Schedule::of(&side, 2).at_once, 2);
    assert_eq!(study::Schedule::of(&side, 2).threads_each, 1);
    assert_eq!(study::Schedule::of(&side, 8).threads_each, 4);
    let fixed: Vec<Config> = members
        .into_iter()
        .map(|mut m| {
            m.run.threads = 2;
            m
        })
        .collect();
    let serial = Study::new("tiny".into(), fixed).unwrap();
    assert_eq!(study::Schedule::of(&serial, 2).at_once, 1);
    for (st, dir) in [(&side, "side"), (&serial, "serial")] {
        study::run(st, &base.join(dir), &mut |_| {}).unwrap();
    }
    for m in ["tiny-s100", "tiny-s92"] {
        for f in [
            "ru.csv",
            "pore_pressure.csv",
            "effective_stress.csv",
            "saturation.csv",
        ] {
            let read = |d: &str| fs::read(base.join(d).join(m).join("series").join(f)).unwrap();
            assert!(read("side") == read("serial"), "{m}/series/{f} differs");
        }
    }
    let _ = fs::remove_dir_all(&base);
}
