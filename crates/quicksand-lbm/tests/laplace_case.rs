//! Invariant: vapour bubbles in a periodic box obey Laplace's law ΔP = 2σ/R (R² ≥ 0.99 of
//! ΔP against 1/R), with σ from the slope close to σ from the flat interface's Shan 2008
//! pressure tensor; inputs that cannot work (box too small for a radius, too few radii, a
//! radius below the closed-box stability limit) are errors naming the parameter. The same
//! holds, with the same tolerances, with f32 storage.
//!
//! Small: 32³, R0 = 9, 10, 11 (G = −5.2, Guo, τ = 1), about 7 s per precision in release
//! on 2 cores.

use quicksand_lbm::verify::laplace::{run, LaplaceInput};
use quicksand_lbm::{LbmError, Precision};

fn small() -> LaplaceInput {
    LaplaceInput {
        n: 32,
        radii: vec![9.0, 10.0, 11.0],
        slab_nz: 64,
        ..Default::default()
    }
}

/// Tolerances: R² ≥ 0.99 as in the full case. σ: 15 % here, not the full case's 10 %:
/// at R ≈ 9–11 with an interface 3 nodes wide the O(width/R) curvature correction and
/// the thin liquid shell of a 32³ box are ~10 % (measured +13 %); the 100³ default run
/// checks 10 %.
#[test]
fn small_bubbles_follow_laplace() {
    check_small(Precision::F64);
}

/// f32 storage, the same tolerances. Measured (session 21, the f32 relaxation): R² 0.99996,
/// σ +13.3 % of σ_flat, as f64; σ from the slope 0.0534696 / 0.0534697, σ_flat 0.0471930
/// for both (relaxing in f64, session 18: 0.05343 vs f64 0.05347, 0.04734 vs 0.04719).
/// ΔP ≈ 0.01 is far above f32's resolution of the densities (ρ ε ≈ 2e-7).
#[test]
fn f32_small_bubbles_follow_laplace() {
    check_small(Precision::F32);
}

fn check_small(precision: Precision) {
    let r = run(&LaplaceInput {
        precision,
        ..small()
    })
    .unwrap();
    assert_eq!(r.inputs["precision"], precision.name());
    eprintln!("{}", r.to_text());
    let m = |k: &str| r.metrics[k].as_f64().unwrap();
    assert!(m("r2") >= 0.99, "{}", r.to_text());
    let (s, f) = (m("surface_tension"), m("flat_surface_tension"));
    assert!((s / f - 1.0).abs() < 0.15, "σ_Laplace {s} vs σ_flat {f}");
    assert!(m("slope") > 0.0 && m("density_ratio") > 15.0);
    assert!(
        r.metrics["all_converged"].as_bool().unwrap(),
        "{}",
        r.to_text()
    );
}

fn key_of(e: LbmError) -> String {
    match e {
        LbmError::Invalid { key, .. } => key,
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn bad_input_is_an_error() {
    let too_big = LaplaceInput {
        radii: vec![9.0, 10.0, 12.0],
        ..small()
    };
    assert_eq!(key_of(run(&too_big).unwrap_err()), "n");
    let two = LaplaceInput {
        radii: vec![9.0, 10.0],
        ..small()
    };
    assert_eq!(key_of(run(&two).unwrap_err()), "radii");
    // R0 = 5 in 32³ is below the stability radius (≈ 8.5): rejected after the slab run.
    let unstable = LaplaceInput {
        radii: vec![5.0, 10.0, 11.0],
        ..small()
    };
    assert_eq!(key_of(run(&unstable).unwrap_err()), "radii");
}
