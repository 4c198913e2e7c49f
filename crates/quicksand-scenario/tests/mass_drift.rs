//! Invariant: a run's reported mass drift measures what the dynamics do to the fluid's
//! mass, not the liquid that the set-up replaces by vapour on purpose when it places the
//! bubbles. A tiny desaturated run: its first health sample, a few LBM steps after the
//! placement, must show a drift far below the bubbles' own mass deficit.

use std::fs;

use crate::common::{tiny, tmp_dir};
use quicksand_scenario::run;

#[test]
fn placing_bubbles_is_not_counted_as_mass_drift() {
    let mut cfg = tiny();
    cfg.name = "tiny-s85".into();
    cfg.bubbles.target_saturation = 0.85;
    cfg.bubbles.diameter_nodes = 10.0;
    cfg.multiphase.wetting = "neutral".into();
    cfg.validate().expect("a valid tiny desaturated scenario");
    let dir = tmp_dir("mass-drift");
    let s = run::run(&cfg, &dir, &mut |_| {}).expect("the tiny run finishes");
    assert!(s.bubbles > 0 && s.achieved_saturation < 0.95, "{s:?}");
    let health = fs::read_to_string(dir.join("series/health.csv")).unwrap();
    let first: Vec<f64> = health
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // Bound on what the dynamics can do by the first sample (5 equilibration and a few
    // shaking steps): mass enters or leaves only through the pressure face, 22 × 22 nodes
    // at ρ ≈ 2 and |u| ≲ 0.01 (lattice Mach ≪ 1), ≲ 10 mass units per step, against a
    // fluid mass of ≈ 3·10⁴ (≈ 80 % of 22 × 22 × 48 nodes at ρ ≈ 2): ≲ 0.3 % in 7 steps.
    // Counting the placement's vapour as drift gave −3.0 % here (the bubbles' deficit).
    assert!(
        first[1].abs() < 0.005,
        "mass drift at the first sample {}",
        first[1]
    );
    let _ = fs::remove_dir_all(&dir);
}
