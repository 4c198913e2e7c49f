//! Invariant: a run whose state fails a health check stops with `RunError::Unstable`
//! naming the step, the time, the place and the quantity; no checkpoint of the bad state
//! (or after it) is written, and the last good one is named and kept, so the run can be
//! resumed from it (e.g. with a smaller time step).
//!
//! The failure is provoked through `run.mach_limit`: set between the largest Mach number
//! an uninterrupted run sampled up to step 12 and the largest after it, the limit is first
//! exceeded after the step-12 checkpoint (the fluid speeds up as the base motion ramps up).

use crate::common::{tiny, tmp_dir};
use quicksand_scenario::checkpoint::list_checkpoints;
use quicksand_scenario::output::series::names;
use quicksand_scenario::output::{Quantity, Series};
use quicksand_scenario::run::{self, RunError};

#[test]
fn mach_above_the_limit_stops_and_keeps_the_last_good_checkpoint() {
    // A strong motion at full amplitude almost at once, so the base wall's speed — growing
    // as a ω t²/2 over these first steps of the sine — sets the Mach number.
    let strong = || {
        let mut c = tiny();
        c.motion.scale = 5.0;
        c.motion.ramp_up_s_prototype = 1e-3;
        c
    };
    let reference = tmp_dir("unstable-reference");
    run::run(&strong(), &reference, &mut |_| {}).unwrap();
    let health = Series::read(&Quantity::Health.path(&reference)).unwrap();
    let mach = health.column(names::MACH_MAX).unwrap();
    // Rows are the samples at steps 2, 4, ...: rows 0..6 cover steps 2..12, the rest
    // steps 14..18. A limit between the two maxima is first exceeded after the step-12
    // checkpoint (the base motion ramps up, so the late maximum is the larger).
    let early = mach[..6].iter().cloned().fold(0.0, f64::max);
    let late = mach[6..].iter().cloned().fold(0.0, f64::max);
    assert!(
        late > early,
        "Mach maxima: steps 2–12 {early}, 14–18 {late}"
    );
    let limit = 0.5 * (early + late);

    let mut cfg = strong();
    cfg.run.mach_limit = limit;
    // Checked at the same (even) steps as the reference sampled: the Mach number of the
    // steps in between is not known from the reference and may be higher.
    cfg.run.health_interval_steps = 2;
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
