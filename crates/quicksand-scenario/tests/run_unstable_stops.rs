//! Invariant: a run whose state fails a health check stops with `RunError::Unstable`
//! naming the step, the time, the place and the quantity; no checkpoint of the bad state
//! (or after it) is written, and the last good one is named and kept, so the run can be
//! resumed from it (e.g. with a smaller time step).
//!
//! The failure is provoked through `run.mach_limit`: set to the largest Mach number an
//! uninterrupted run sampled up to step 14, the limit is first exceeded after the step-12
//! checkpoint (the fluid speeds up as the base motion ramps up).

mod common;

use common::{tiny, tmp_dir};
use quicksand_scenario::checkpoint::list_checkpoints;
use quicksand_scenario::output::series::names;
use quicksand_scenario::output::{Quantity, Series};
use quicksand_scenario::run::{self, RunError};

#[test]
fn mach_above_the_limit_stops_and_keeps_the_last_good_checkpoint() {
    let reference = tmp_dir("unstable-reference");
    run::run(&tiny(), &reference, &mut |_| {}).unwrap();
    let health = Series::read(&Quantity::Health.path(&reference)).unwrap();
    let mach = health.column(names::MACH_MAX).unwrap();
    // Rows are the samples at steps 2, 4, ...: rows 0..7 cover steps 2..14.
    let limit = mach[..7].iter().cloned().fold(0.0, f64::max);

    let mut cfg = tiny();
    cfg.run.mach_limit = limit;
    cfg.run.health_interval_steps = 1;
    let dir = tmp_dir("unstable");
    let e = run::run(&cfg, &dir, &mut |_| {}).unwrap_err();
    let msg = e.to_string();
    let RunError::Unstable {
        step,
        time_s,
        what,
        checkpoint,
    } = e
    else {
        panic!("expected Unstable, got {msg}");
    };
    assert!(step > 6, "{msg}");
    assert!(
        (time_s - step as f64 * 30.0 * cfg_dt()).abs() < 1e-12,
        "{msg}"
    );
    assert!(
        what.contains("lattice Mach number") && what.contains("at node ("),
        "{what}"
    );
    let kept: Vec<u64> = list_checkpoints(&dir)
        .unwrap()
        .iter()
        .map(|c| c.0)
        .collect();
    assert!(kept.iter().all(|&k| k < step), "{kept:?} vs step {step}");
    let newest = list_checkpoints(&dir).unwrap()[0].1.clone();
    assert_eq!(checkpoint.as_ref(), Some(&newest), "{msg}");
    assert!(msg.contains("last good checkpoint"), "{msg}");
    assert!(!dir.join("summary.json").exists());
    for d in [reference, dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The tiny scenario's LBM step, model seconds (δt = c_s²(τ − ½) δx²/ν).
fn cfg_dt() -> f64 {
    let c = tiny();
    let nu = c.fluid.viscosity_pa_s / c.fluid.density_kg_m3;
    (c.fluid.tau - 0.5) / 3.0 * c.domain.dx_m.powi(2) / nu
}
