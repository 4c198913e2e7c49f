//! Invariant: a short measured run of a scenario projects its wall time from what was
//! timed — ms per step × (shaking + equilibration steps) — at the scenario's own step
//! count, and scales the grain stages up when not every grain fits as a cloud.

use quicksand_scenario::config::{builtin, derived, Config};
use quicksand_scenario::run::measure::measure;

/// 30 grains fit as a cloud at solid fraction 0.3 below the fluid layer of 60 nodes.
fn tiny() -> Config {
    let mut c = builtin::demo(1.0);
    c.domain.nodes = [16, 16, 60];
    c.domain.dx_m = 0.0012;
    c.grains.count = 30;
    c.run.equilibration_steps = 20;
    c
}

#[test]
fn the_projection_is_the_measured_rate_times_the_runs_steps() {
    let cfg = tiny();
    let m = measure(&cfg, 2).unwrap();
    let d = derived::derive(&cfg).unwrap();
    assert_eq!(m.lbm_steps, d.lbm_steps);
    assert_eq!(m.equilibration_steps, 20);
    assert_eq!((m.grains, m.grains_placed), (30, 30));
    assert!(m.measured_ms_per_step > 0.0 && m.measured_ms_per_step.is_finite());
    assert!(
        (m.ms_per_step - m.measured_ms_per_step).abs() < 1e-12,
        "nothing scaled"
    );
    let want = m.ms_per_step * (m.lbm_steps + 20) as f64 / 3.6e6;
    assert!((m.projected_hours - want).abs() <= 1e-12 * want);
}

#[test]
fn grains_that_do_not_fit_scale_the_grain_stages() {
    let mut cfg = tiny();
    cfg.grains.count = 400;
    let m = measure(&cfg, 1).unwrap();
    assert!(
        m.grains_placed < 400 && m.grains_placed > 0,
        "{}",
        m.grains_placed
    );
    let s = m.split_ms;
    let grain = s.bounce_back + s.mapping + s.momentum_exchange + s.dem;
    let scale = 400.0 / m.grains_placed as f64;
    let want = m.measured_ms_per_step + grain * (scale - 1.0);
    assert!((m.ms_per_step - want).abs() <= 1e-9 * want);
    assert!(m.method.contains("scaled"));
}

#[test]
fn zero_steps_are_refused() {
    let e = measure(&tiny(), 0).unwrap_err().to_string();
    assert!(e.contains(">= 1"), "{e}");
}
