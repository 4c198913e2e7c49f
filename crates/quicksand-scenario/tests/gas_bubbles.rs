//! `bubbles.kind = "gas"`: the scenarios' bubbles filled with a non-condensable gas (the
//! two-component fluid inside the coupled solver, docs/gas_component_plan.md step 3).
//! - A tiny desaturated run with gas bubbles finishes, desaturated, and a run stopped
//!   after 3 shaking steps and resumed writes the same series and VTK files as the
//!   uninterrupted one (the checkpoint carries the gas populations).
//! - `series/bubbles.csv` (the bubbles' budget): the bands' gas shares are positive and
//!   sum to at most the fluid's gas (the bands are disjoint), each band holds gas, and
//!   its capillary pressure is its gas pressure less its liquid pressure, and positive
//!   (Laplace: the gas inside a bubble stands above the liquid around it); the run's
//!   figures include the bubbles' two, one panel per band.
//! - The keys it needs are checked, each error naming its key.

use crate::common::{assert_same_outputs, tiny, tmp_dir};
use quicksand_scenario::config::Config;
use quicksand_scenario::output::{draw_run, Series};
use quicksand_scenario::run::{self, Control, RunError};

fn tiny_gas() -> Config {
    let mut cfg = tiny();
    cfg.name = "tiny-gas".into();
    cfg.bubbles.target_saturation = 0.85;
    cfg.bubbles.diameter_nodes = 10.0;
    cfg.bubbles.kind = "gas".into();
    cfg.bubbles.top_pressure = "coexistence".into();
    cfg.multiphase.wetting = "neutral".into();
    cfg
}

#[test]
fn a_gas_run_finishes_desaturated_and_resumes_bit_for_bit() {
    let cfg = tiny_gas();
    cfg.validate().expect("a valid tiny gas scenario");
    let whole = tmp_dir("gas-whole");
    let s = run::run(&cfg, &whole, &mut |_| {}).expect("the tiny gas run finishes");
    assert!(s.bubbles > 0, "{s:?}");
    // Placed to the target (the last bubble shrunk by bisection), then a few steps.
    assert!((s.achieved_saturation - 0.85).abs() < 0.01, "{s:?}");
    assert!(s.final_saturation < 0.95, "the gas is still there: {s:?}");
    let run_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("run.json")).unwrap()).unwrap();
    assert!(
        run_json.to_string().contains("gas"),
        "run.json records the gas"
    );
    bubbles_budget_is_consistent(&whole);

    let part = tmp_dir("gas-part");
    let stop = Control {
        stop: None,
        stop_after_steps: Some(3),
    };
    let r = run::run_with_control(&cfg, &part, &mut |_| {}, &stop);
    assert!(
        matches!(r, Err(RunError::Interrupted { step: 3, .. })),
        "{r:?}"
    );
    run::resume(&part, &mut |_| {}, &Control::default()).expect("the resumed gas run finishes");
    assert_same_outputs(&whole, &part);
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&part);
}

#[test]
fn gas_keys_name_themselves() {
    let err = |c: &Config| c.validate().unwrap_err().to_string();
    let mut c = tiny_gas();
    c.bubbles.kind = "air".into();
    assert!(err(&c).contains("bubbles.kind"), "{}", err(&c));
    let mut c = tiny_gas();
    c.multiphase.wetting = "liquid".into();
    assert!(err(&c).contains("multiphase.wetting"), "{}", err(&c));
    let mut c = tiny_gas();
    c.bubbles.top_pressure = "laplace".into();
    assert!(err(&c).contains("bubbles.top_pressure"), "{}", err(&c));
    let mut c = tiny_gas();
    c.fluid.forcing = "shift".into();
    assert!(err(&c).contains("fluid.forcing"), "{}", err(&c));
    let mut c = tiny_gas();
    c.bubbles.gas_repulsion = 9.0;
    assert!(err(&c).contains("bubbles.gas_repulsion"), "{}", err(&c));
    for dp in [-0.01, 0.08, f64::NAN] {
        let mut c = tiny_gas();
        c.bubbles.top_pressure = "compressed".into();
        c.bubbles.top_overpressure_lu = dp;
        assert!(
            err(&c).contains("bubbles.top_overpressure_lu"),
            "{}",
            err(&c)
        );
    }
}

/// With `bubbles.depths_m_prototype` given, one bubble at each depth, all of one radius
/// (the paper's §2.5), placed to the target by bisection; bubbles too small for the
/// target are refused, naming the key, before anything is written.
#[test]
fn explicit_depths_get_one_bubble_each_of_one_radius() {
    let mut cfg = tiny_gas();
    cfg.bubbles.top_pressure = "compressed".into();
    cfg.bubbles.target_saturation = 0.9;
    cfg.bubbles.depths_m_prototype = vec![0.2, 0.35];
    cfg.run.duration_s = Some(0.002);
    let dir = tmp_dir("gas-depths");
    let s = run::run(&cfg, &dir, &mut |_| {}).expect("the tiny run finishes");
    let run_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let radii: Vec<f64> = run_json["bubbles"]
        .as_array()
        .expect("run.json lists the bubbles")
        .iter()
        .map(|b| b["radius_lu"].as_f64().unwrap())
        .collect();
    assert_eq!(radii.len(), 2, "{run_json}");
    assert_eq!(radii[0], radii[1], "one radius for all: {radii:?}");
    assert!(
        radii[0] <= 5.0,
        "at most the configured diameter's half: {radii:?}"
    );
    // The bisection (30 halvings of the radius) lands S on the target to within a node
    // shell's share of the pore space, ~1/(pore nodes) per node.
    assert!((s.achieved_saturation - 0.9).abs() < 0.01, "{s:?}");
    let _ = std::fs::remove_dir_all(&dir);

    cfg.bubbles.diameter_nodes = 4.0;
    cfg.bubbles.target_saturation = 0.5;
    let dir = tmp_dir("gas-depths-small");
    let e = run::run(&cfg, &dir, &mut |_| {}).unwrap_err().to_string();
    assert!(
        e.contains("bubbles.target_saturation") && e.contains("bubbles.diameter_nodes"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The checks of `series/bubbles.csv` named in the module comment.
fn bubbles_budget_is_consistent(dir: &std::path::Path) {
    let b = Series::read(&dir.join("series").join(run::bubbles::FILE)).expect("bubbles.csv");
    assert!(
        !b.time_s.is_empty() && b.columns.len().is_multiple_of(5),
        "{:?}",
        b.columns
    );
    let col = |prefix: &str, band: usize| -> &Vec<f64> {
        let c = b
            .columns
            .iter()
            .enumerate()
            .filter(|(_, c)| c.name.starts_with(prefix))
            .nth(band)
            .unwrap_or_else(|| panic!("{prefix} column {band}"));
        &b.values[c.0]
    };
    let bands = b.columns.len() / 5;
    for row in 0..b.time_s.len() {
        let shares: Vec<f64> = (0..bands).map(|k| col("gas_share", k)[row]).collect();
        // Disjoint bands of one fluid: the shares cannot exceed the whole (round-off of a
        // sum of ~10³ densities against the populations' sum: 1e-9).
        assert!(
            shares.iter().all(|&x| x > 0.0) && shares.iter().sum::<f64>() <= 1.0 + 1e-9,
            "row {row}: {shares:?}"
        );
        for k in 0..bands {
            assert!(
                col("gas_volume", k)[row] > 0.0,
                "band {k} row {row} holds no gas"
            );
            let (g, l, c) = (
                col("gas_kpa", k)[row],
                col("liquid_kpa", k)[row],
                col("capillary_kpa", k)[row],
            );
            assert!(
                (g - l - c).abs() <= 1e-9 * g.abs(),
                "band {k} row {row}: {g} {l} {c}"
            );
            // Laplace: the gas inside a bubble stands above the liquid around it.
            assert!(c > 0.0, "band {k} row {row}: capillary pressure {c} kPa");
        }
    }
    // `quicksand plot` draws them: one panel per band in each of the two figures.
    let files = draw_run(dir, "S = 85 %").expect("the figures draw");
    for stem in ["bubbles_capillary", "bubbles_gas_volume"] {
        let svg = dir.join("figures").join(format!("{stem}.svg"));
        assert!(files.contains(&svg), "{stem}: {files:?}");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert_eq!(
            text.matches("D = ").count(),
            bands,
            "{stem}: one panel title per band"
        );
    }
}
