//! Invariant: body-force-driven channel flow between halfway bounce-back walls is the
//! parabola — exactly (round-off) with TRT at Λ = 3/16 for any τ, and with second-order
//! convergence for BGK. With f32 storage TRT stops short of the parabola, at an error
//! below the stagnation bound 3ε H²/(32π² ν u_max) (`poiseuille::stagnation_bound`).

use quicksand_lbm::verify::poiseuille::{l2_error, run, stagnation_bound, PoiseuilleInput};
use quicksand_lbm::{Collision, LatticeKind, Precision, D3Q15, D3Q19};

#[test]
fn trt_magic_is_exact_at_any_tau() {
    for tau in [0.9, 2.0] {
        let inp = PoiseuilleInput {
            collision: Collision::Trt {
                tau,
                magic: 3.0 / 16.0,
            },
            n: 8,
            lattice: LatticeKind::D3Q15,
            precision: Precision::F64,
            u_max: 0.01,
        };
        // 1e-10: the bound; the steady state is exact up to f64 round-off (~1e-14).
        let (e, _) = l2_error::<D3Q15, f64>(&inp).unwrap();
        assert!(e < 1e-10, "tau {tau}: l2 {e}");
        let (e19, _) = l2_error::<D3Q19, f64>(&inp).unwrap();
        assert!(e19 < 1e-10, "d3q19 tau {tau}: l2 {e19}");
    }
}

/// f32 cannot reach the f64 bound 1e-10: the flow freezes once its per-step change is
/// below half the spacing of the stored populations (derivation at `stagnation_bound`:
/// 5.4e-5 at H = 8, τ = 0.9 and 1.4e-5 at τ = 2; 2.9e-4 at H = 16, τ = 0.8). Measured
/// with the f32 relaxation (session 21): 1.6e-6 / 3.1e-7 (D3Q15 / D3Q19) at τ = 0.9,
/// 1.5e-6 / 1.8e-6 at τ = 2, 8.8e-6 at H = 16, τ = 0.8: 0.006–0.12 of the bound (relaxing
/// in f64: 2.4e-5 / 2.8e-5, 4.0e-6 / 4.5e-6, 9.8e-5). The lower bound 1e-8 guards
/// against f64 storage slipping in (f64 reaches ~1e-14).
#[test]
fn trt_f32_stops_within_the_stagnation_bound() {
    for (n, tau) in [(8, 0.9), (8, 2.0), (16, 0.8)] {
        let inp = PoiseuilleInput {
            collision: Collision::Trt {
                tau,
                magic: 3.0 / 16.0,
            },
            n,
            lattice: LatticeKind::D3Q15,
            precision: Precision::F32,
            u_max: 0.01,
        };
        let bound = stagnation_bound(Precision::F32, n, tau, inp.u_max);
        let (e, _) = l2_error::<D3Q15, f32>(&inp).unwrap();
        assert!(
            e < bound && e > 1e-8,
            "n {n} tau {tau}: l2 {e}, bound {bound}"
        );
        if n == 8 {
            let (e19, _) = l2_error::<D3Q19, f32>(&inp).unwrap();
            assert!(
                e19 < bound && e19 > 1e-8,
                "d3q19 tau {tau}: l2 {e19}, bound {bound}"
            );
        } else {
            // The case as `verify poiseuille --precision f32` runs it by default.
            let r = run(&inp).unwrap();
            assert!(r.pass, "{}", r.to_text());
            assert_eq!(r.inputs["precision"], "f32");
        }
    }
}

#[test]
fn bgk_converges_at_second_order() {
    let inp = PoiseuilleInput {
        collision: Collision::Bgk { tau: 1.2 },
        n: 8,
        lattice: LatticeKind::D3Q15,
        precision: Precision::F64,
        u_max: 0.01,
    };
    let r = run(&inp).unwrap();
    assert!(r.pass, "{}", r.to_text());
    let order = r.metrics["order"].as_f64().unwrap();
    assert!((order - 2.0).abs() < 0.2, "order {order}");
}

#[test]
fn trt_with_another_magic_is_not_exact() {
    // Guards the test above against a comparison that cannot fail: Λ = 1/4 places the
    // wall slightly off the midpoint, so the error is visible (> 1e-6).
    let inp = PoiseuilleInput {
        collision: Collision::Trt {
            tau: 2.0,
            magic: 0.25,
        },
        n: 8,
        lattice: LatticeKind::D3Q15,
        precision: Precision::F64,
        u_max: 0.01,
    };
    let (e, _) = l2_error::<D3Q15, f64>(&inp).unwrap();
    assert!(e > 1e-6, "l2 {e}");
}
