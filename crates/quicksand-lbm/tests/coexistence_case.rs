//! Invariant: a flat Shan–Chen slab run to equilibrium has the bulk densities of the
//! mean-field mechanical-stability construction (computed by the crate) — within 3 %
//! (liquid) and 10 % (vapour) for the velocity shift at τ = 1 and for the exact difference
//! method, whose densities also do not depend on τ; Guo forcing keeps the liquid within
//! 3 %. With f32 storage (moments and forces in f64, the relaxation in f32) the same
//! tolerances hold, the densities agree with f64 storage's and the mass is kept. Bad input
//! is an error naming the parameter, never a panic.
//!
//! Box 3 × 1 × 64 (the problem is 1-D): each case runs in a few seconds in release.

use quicksand_lbm::multiphase::coexistence::mechanical_stability;
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::verify::coexistence::{run, CoexistenceInput};
use quicksand_lbm::{Forcing, LbmError, Precision};
use quicksand_report::Report;

fn case(forcing: Forcing, tau: f64) -> CoexistenceInput {
    CoexistenceInput {
        forcing,
        tau,
        nz: 64,
        ..Default::default()
    }
}

fn metric(r: &Report, k: &str) -> f64 {
    r.metrics[k].as_f64().unwrap()
}

fn mean_field() -> (f64, f64) {
    let c = mechanical_stability(&Potential::exponential(), -5.2).unwrap();
    (c.rho_liquid, c.rho_vapor)
}

/// Measured at G = −5.2: ρ_l −0.04 %, ρ_v −0.6 % (nz = 128); the 3 %/10 % bounds of the
/// issue leave room for lattice corrections at other G and lattices.
#[test]
fn velocity_shift_at_tau_one_matches_mean_field() {
    let r = run(&case(Forcing::Shift, 1.0)).unwrap();
    let (rl, rv) = mean_field();
    assert!(r.pass, "{}", r.to_text());
    assert!((metric(&r, "rho_liquid") / rl - 1.0).abs() < 0.03);
    assert!((metric(&r, "rho_vapor") / rv - 1.0).abs() < 0.10);
}

/// EDM: the equilibrium does not depend on τ (Kupershtokh 2009). Between τ = 0.7 and 1.3
/// the bulk densities agree to 1e-4 (measured ~1e-6; the convergence test stops at a
/// relative change of 1e-7 per 1000 steps).
#[test]
fn exact_difference_is_tau_independent_and_matches_mean_field() {
    let a = run(&case(Forcing::Edm, 0.7)).unwrap();
    let b = run(&case(Forcing::Edm, 1.3)).unwrap();
    assert!(a.pass && b.pass, "{}\n{}", a.to_text(), b.to_text());
    for k in ["rho_liquid", "rho_vapor"] {
        let (x, y) = (metric(&a, k), metric(&b, k));
        assert!(
            (x / y - 1.0).abs() < 1e-4,
            "{k}: τ = 0.7 gives {x}, τ = 1.3 gives {y}"
        );
    }
}

/// Guo at τ = 1: the liquid is within 3 % (measured −2.4 %); the vapour is reported
/// (measured −32 %: Guo's τ-dependent pressure-tensor term) and must be below mean field.
#[test]
fn guo_keeps_the_liquid_within_three_percent() {
    let r = run(&case(Forcing::Guo, 1.0)).unwrap();
    let (rl, rv) = mean_field();
    assert!(r.pass, "{}", r.to_text());
    assert!((metric(&r, "rho_liquid") / rl - 1.0).abs() < 0.03);
    let v = metric(&r, "rho_vapor");
    assert!(v > 0.0 && v < rv, "ρ_v = {v}");
    assert!(
        r.tolerance["rho_vapor"].is_string(),
        "vapour is reported, not checked"
    );
}

/// f32 storage, velocity shift at τ = 1 and EDM at τ = 0.7: the f64 tolerances against
/// mean field (3 %, 10 %), and the shift's densities within 1e-4 of f64 storage's. That
/// bound: each run stops once the bulk densities change by less than 1e-7 per 1000 steps,
/// and the f32 densities differ from f64's by up to 2e-5 in the longer 128-node runs
/// (EDM at τ = 0.7); 1e-4 covers both with room. Measured at nz = 64: ρ_l 2.0868518 (f32)
/// vs 2.0868517 (f64); ρ_v equal to 1e-8.
///
/// Mass: the f32 relaxation closes it in the rest population (`Real::CLOSES_MASS`), which
/// leaves only the unbiased rounding of each stored population; measured drift −1.2e-7
/// (shift) and −4.8e-7 (EDM) over the runs. Without the closure the f32 equilibria's
/// rounding, the same at every step of a nearly steady node, drifted it by 1.8e-4 (Guo)
/// and 5.3e-4 (EDM τ = 0.7) over 128-node runs: 5e-6 separates the two with room.
#[test]
fn f32_storage_matches_mean_field_and_f64() {
    let (rl, rv) = mean_field();
    let f32_case = |forcing, tau| CoexistenceInput {
        precision: Precision::F32,
        ..case(forcing, tau)
    };
    let shift = run(&f32_case(Forcing::Shift, 1.0)).unwrap();
    let edm = run(&f32_case(Forcing::Edm, 0.7)).unwrap();
    for r in [&shift, &edm] {
        assert!(r.pass, "{}", r.to_text());
        assert_eq!(r.inputs["precision"], "f32");
        assert!((metric(r, "rho_liquid") / rl - 1.0).abs() < 0.03);
        assert!((metric(r, "rho_vapor") / rv - 1.0).abs() < 0.10);
        let drift = metric(r, "mass_drift");
        assert!(drift.abs() < 5e-6, "mass drift {drift}");
    }
    let f64_shift = run(&case(Forcing::Shift, 1.0)).unwrap();
    assert_eq!(f64_shift.inputs["precision"], "f64");
    for k in ["rho_liquid", "rho_vapor"] {
        let (a, b) = (metric(&shift, k), metric(&f64_shift, k));
        assert!((a / b - 1.0).abs() < 1e-4, "{k}: f32 {a}, f64 {b}");
    }
}

fn key_of(e: LbmError) -> String {
    match e {
        LbmError::Invalid { key, .. } => key,
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn bad_input_is_an_error() {
    let pos = CoexistenceInput {
        g: 1.0,
        ..case(Forcing::Shift, 1.0)
    };
    assert_eq!(key_of(run(&pos).unwrap_err()), "g");
    let super_critical = CoexistenceInput {
        g: -3.5,
        ..case(Forcing::Shift, 1.0)
    };
    let e = run(&super_critical).unwrap_err();
    assert!(e.to_string().contains("-4"), "{e}");
    assert_eq!(key_of(e), "g");
    assert_eq!(key_of(run(&case(Forcing::Edm, 0.5)).unwrap_err()), "tau");
    let short = CoexistenceInput {
        nz: 16,
        ..case(Forcing::Edm, 1.0)
    };
    assert_eq!(key_of(run(&short).unwrap_err()), "nz");
}
