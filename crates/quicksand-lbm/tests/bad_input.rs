//! Invariant: invalid parameters are refused with an error naming the parameter and the
//! allowed range, never a panic.

use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::{Collision, Fluid, FluidParams, Grid, LbmError, ShanChen, D3Q15};

fn err(params: FluidParams) -> String {
    match Fluid::<D3Q15, f64>::new(Grid::new(8, 8, 8), params) {
        Err(LbmError::Invalid { key, allowed, .. }) => format!("{key}: {allowed}"),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn tau_at_or_below_half_is_refused() {
    for tau in [0.5, 0.3, f64::NAN] {
        let m = err(FluidParams::bgk(tau));
        assert!(m.starts_with("tau") && m.contains("0.5"), "{m}");
    }
    let m = err(FluidParams {
        collision: Collision::Trt {
            tau: 0.8,
            magic: -1.0,
        },
        ..FluidParams::bgk(0.8)
    });
    assert!(m.starts_with("magic"), "{m}");
}

#[test]
fn non_negative_g_is_refused() {
    for g in [0.0, 1.0] {
        let sc = ShanChen {
            g,
            potential: Potential::exponential(),
            rho_wall: 1.0,
            gas: None,
        };
        let m = err(FluidParams {
            shan_chen: Some(sc),
            ..FluidParams::bgk(1.0)
        });
        assert!(m.starts_with("g:") && m.contains("< 0"), "{m}");
    }
}

#[test]
fn tiny_grid_is_refused() {
    assert!(Fluid::<D3Q15, f64>::new(Grid::new(2, 4, 4), FluidParams::bgk(1.0)).is_err());
}
