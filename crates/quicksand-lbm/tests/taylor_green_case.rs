//! Invariant: the 3-D Taylor–Green vortex decays with the viscosity ν = c_s² (τ − ½).
//! BGK's effective viscosity carries an O((k δx)²) dispersion error whose coefficient
//! grows with τ − ½: at n = 32 (k δx ≈ 0.2) it is below 1 % for τ ≤ 0.8 (the issue's
//! tolerance applies there), and at larger τ it must fall at second order with n. f32
//! storage keeps the 1 %.

use quicksand_lbm::verify::taylor_green::{measured_nu, run, TaylorGreenInput};
use quicksand_lbm::{LatticeKind, Precision, D3Q15};

#[test]
fn viscosity_within_one_percent() {
    for (tau, lattice) in [
        (0.6, LatticeKind::D3Q15),
        (0.8, LatticeKind::D3Q15),
        (0.8, LatticeKind::D3Q19),
    ] {
        let r = run(&TaylorGreenInput {
            tau,
            n: 32,
            lattice,
            precision: Precision::F64,
            u0: 0.01,
        })
        .unwrap();
        assert!(r.pass, "{}", r.to_text());
    }
}

/// f32 storage: the same 1 %. Measured ν = 0.1000457 (f64: 0.1000456) at τ = 0.8; the
/// amplitude's rounding (ε/u0 ≈ 1e-5 relative) is far below the dispersion error.
#[test]
fn f32_viscosity_within_one_percent() {
    let r = run(&TaylorGreenInput {
        tau: 0.8,
        n: 32,
        lattice: LatticeKind::D3Q15,
        precision: Precision::F32,
        u0: 0.01,
    })
    .unwrap();
    assert!(r.pass, "{}", r.to_text());
    assert_eq!(r.inputs["precision"], "f32");
}

#[test]
fn viscosity_error_falls_at_second_order_for_large_tau() {
    let tau = 1.4;
    let nu = (tau - 0.5) / 3.0;
    let err = |n| {
        let m = measured_nu::<D3Q15, f64>(&TaylorGreenInput {
            tau,
            n,
            lattice: LatticeKind::D3Q15,
            precision: Precision::F64,
            u0: 0.01,
        })
        .unwrap();
        (m - nu).abs() / nu
    };
    let (e1, e2) = (err(32), err(64));
    let order = (e1 / e2).log2();
    // Measured 3.0 % → 0.72 %: order ≈ 2; allow ±0.3 for the decay fit.
    assert!(
        (order - 2.0).abs() < 0.3 && e2 < 0.01,
        "errors {e1} {e2}, order {order}"
    );
}
