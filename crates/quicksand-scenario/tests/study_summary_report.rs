//! Invariant: a study's summary.json parses back with the documented shape — `study`, and
//! per scenario `name`, `target_saturation`, `achieved_saturation`, `wall_s` and `probes`
//! with `depth_m`, `peak_ru`, `min_effective_stress_ratio`, `min_coordination_number`,
//! `final_settlement_m`, `peak_accel_g` — failed scenarios included (with their error);
//! report.md holds every scenario's settings, the key numbers, the verdicts and relative
//! links to the figures.

use crate::common::{done, failed, DEPTHS};
use quicksand_scenario::study::{findings, report, summary_json, StudyOutcome};

fn outcome() -> StudyOutcome {
    let members = vec![
        done(1.0, [0.93, 0.9, 0.8], 0.05),
        done(0.92, [0.37, 0.3, 0.2], 0.045),
        failed(0.82),
    ];
    StudyOutcome {
        name: "synthetic".into(),
        findings: findings::evaluate(&members),
        members,
        figures: vec![
            "figures/fig08_ru.png".into(),
            "figures/fig08_ru.svg".into(),
            "figures/fig12_settlement.png".into(),
        ],
        warnings: vec![],
    }
}

#[test]
fn summary_json_parses_back_with_the_documented_fields() {
    let text = serde_json::to_string_pretty(&summary_json(&outcome())).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["study"], "synthetic");
    let sc = v["scenarios"].as_array().expect("scenarios is an array");
    assert_eq!(sc.len(), 3);
    for s in sc {
        for k in [
            "name",
            "target_saturation",
            "achieved_saturation",
            "wall_s",
            "probes",
            "status",
        ] {
            assert!(s.get(k).is_some(), "scenario lacks {k}: {s}");
        }
    }
    assert_eq!(sc[0]["name"], "demo-s100");
    assert_eq!(sc[1]["target_saturation"], 0.92);
    assert_eq!(sc[1]["achieved_saturation"], 0.92);
    let probes = sc[0]["probes"].as_array().unwrap();
    assert_eq!(probes.len(), DEPTHS.len());
    for (p, d) in probes.iter().zip(DEPTHS) {
        for k in [
            "depth_m",
            "peak_ru",
            "min_effective_stress_ratio",
            "min_coordination_number",
            "final_settlement_m",
            "peak_accel_g",
        ] {
            assert!(p[k].is_number(), "probe lacks number {k}: {p}");
        }
        assert_eq!(p["depth_m"], d);
    }
    assert_eq!(probes[0]["peak_ru"], 0.93);
    // The failed scenario: its error, no summary numbers, the others still there.
    assert_eq!(sc[2]["status"], "failed");
    assert!(sc[2]["achieved_saturation"].is_null());
    assert_eq!(sc[2]["probes"].as_array().unwrap().len(), 0);
    assert!(sc[2]["error"].as_str().unwrap().contains("unstable"));
    assert_eq!(v["failed"], serde_json::json!(["demo-s82"]));
    let f = v["findings"].as_array().unwrap();
    assert_eq!(f.len(), 4);
    assert_eq!(f[0]["id"], "a");
    assert_eq!(f[0]["verdict"], "REPRODUCED");
    assert_eq!(f[2]["verdict"], "NOT_APPLICABLE", "82 % failed");
}

#[test]
fn report_has_settings_key_numbers_verdicts_and_relative_figure_links() {
    let md = report::render(&outcome());
    for needle in [
        "# Study `synthetic`",
        "## Settings",
        "| grains | 450, 4.8–7.2 mm",
        "36 × 36 × 150, d3q15, f64",
        "| δx | 0.8333 mm",
        "δt LBM (model)",
        "δt DEM (model)",
        "| τ, collision, forcing | 0.79, trt, guo",
        "S target / achieved",
        "ramped sine 0.2 g, 2 Hz",
        "duration (prototype)",
        "K_f, Skempton B",
        "## Key results",
        "| `demo-s100` | 1.00 | 0.6 m | 6.00 | 0.930 | 0.070 | 4.50 | 0.200 | 5.000e-2 |",
        "**FAILED**: unstable at LBM step 7",
        "### (a) the fully saturated deposit liquefies — **REPRODUCED**",
        "— **NOT APPLICABLE**",
        "(figures/fig08_ru.png)",
        "![Fig. 12 — settlement](figures/fig12_settlement.png)",
        "Nateghi",
    ] {
        assert!(md.contains(needle), "report lacks {needle:?}:\n{md}");
    }
    // SVGs are not embedded, and no link is absolute.
    assert!(!md.contains("](figures/fig08_ru.svg)"));
    assert!(!md.contains("](/"));
}

#[test]
fn report_before_figures_says_so() {
    let mut o = outcome();
    o.figures.clear();
    assert!(report::render(&o).contains("No figures yet"));
}
