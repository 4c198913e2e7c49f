//! Invariant: streaming and collision conserve mass and momentum exactly (to round-off)
//! in a periodic box, for every lattice, with BGK and TRT, in f64 and f32 storage; a
//! uniform body force adds exactly Σρ·g of momentum per step (Guo forcing).

use quicksand_lbm::lattice::Lattice;
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, Real, D3Q15, D3Q19, D3Q27};

fn noisy<L: Lattice, T: Real>(params: FluidParams) -> Fluid<L, T> {
    let grid = Grid::new(20, 5, 6);
    let mut fl = Fluid::<L, T>::new(grid, params).unwrap();
    // A deterministic, irregular state: densities 0.9–1.1, velocities up to 0.05.
    fl.init_with(|x, y, z| {
        let h = ((x * 7 + y * 13 + z * 29) % 17) as f64 / 17.0;
        (
            0.9 + 0.2 * h,
            [0.05 * (h - 0.5), 0.03 * (0.5 - h), 0.02 * h],
        )
    });
    fl
}

fn conserved<L: Lattice, T: Real>(collision: Collision, tol: f64) {
    let params = FluidParams {
        collision,
        ..FluidParams::bgk(0.8)
    };
    let mut fl = noisy::<L, T>(params);
    let m0 = fl.total_mass();
    let p0 = fl.total_momentum();
    for _ in 0..10 {
        fl.step();
    }
    let m1 = fl.total_mass();
    let p1 = fl.total_momentum();
    assert!(
        (m1 - m0).abs() < tol * m0,
        "{} {}: mass {m0} -> {m1}",
        L::NAME,
        T::NAME
    );
    for c in 0..3 {
        assert!(
            (p1[c] - p0[c]).abs() < tol * m0,
            "{} {}: momentum[{c}] {} -> {}",
            L::NAME,
            T::NAME,
            p0[c],
            p1[c]
        );
    }
}

// Tolerances: f64 sums over 600 nodes × 10 steps accumulate ~1e-13 relative round-off;
// f32 storage relaxes in f32 and rounds every population to 6e-8 relative each step (the
// rest population closes the mass, `Real::CLOSES_MASS`, but the stored values round),
// and rounding errors do not cancel exactly, so allow 1e-5 of the total mass.
#[test]
fn bgk_and_trt_conserve_mass_and_momentum_f64() {
    for c in [
        Collision::Bgk { tau: 0.7 },
        Collision::Trt {
            tau: 0.7,
            magic: 3.0 / 16.0,
        },
    ] {
        conserved::<D3Q15, f64>(c, 1e-12);
        conserved::<D3Q19, f64>(c, 1e-12);
        conserved::<D3Q27, f64>(c, 1e-12);
    }
}

#[test]
fn f32_storage_conserves_to_its_precision() {
    conserved::<D3Q15, f32>(Collision::Bgk { tau: 0.7 }, 1e-5);
    conserved::<D3Q19, f32>(
        Collision::Trt {
            tau: 0.9,
            magic: 0.25,
        },
        1e-5,
    );
}

#[test]
fn body_force_adds_its_impulse() {
    let g = [1e-5, -2e-5, 3e-5];
    for forcing in [Forcing::Guo, Forcing::Edm, Forcing::Shift] {
        let params = FluidParams {
            accel: g,
            forcing,
            ..FluidParams::bgk(0.9)
        };
        let mut fl = noisy::<D3Q15, f64>(params);
        let m = fl.total_mass();
        let p0 = fl.total_momentum();
        let steps = 20;
        for _ in 0..steps {
            fl.step();
        }
        let p1 = fl.total_momentum();
        for c in 0..3 {
            let expected = p0[c] + steps as f64 * m * g[c];
            // Every scheme transfers exactly F per step into Σ f e (post-collision).
            assert!(
                (p1[c] - expected).abs() < 1e-12 * m,
                "{forcing:?}[{c}]: {} vs {expected}",
                p1[c]
            );
        }
    }
}
