//! Synthetic study members shared by the study tests.
#![allow(dead_code)]

use quicksand_scenario::config::builtin;
use quicksand_scenario::run::{FluidState, ProbeSummary, ScenarioSummary};
use quicksand_scenario::study::MemberOutcome;

pub const DEPTHS: [f64; 3] = [0.6, 1.5, 2.4];

/// A finished scenario at target saturation `s` with peak r_u `ru` per depth and a final
/// settlement (m).
pub fn done(s: f64, ru: [f64; 3], settlement_m: f64) -> MemberOutcome {
    let config = builtin::demo(s);
    let summary = ScenarioSummary {
        name: config.name.clone(),
        target_saturation: s,
        achieved_saturation: s,
        saturation_drift_before_shaking: 0.0,
        final_saturation: s,
        wall_s: 1.0,
        lbm_steps: 100,
        probes: DEPTHS
            .iter()
            .zip(ru)
            .map(|(&d, r)| ProbeSummary {
                depth_m: d,
                peak_ru: r,
                min_effective_stress_ratio: 1.0 - r,
                min_coordination_number: 4.5,
                final_settlement_m: settlement_m,
                peak_accel_g: 0.2,
                initial_effective_stress_kpa: 10.0 * d,
            })
            .collect(),
        final_settlement_m: settlement_m,
        mass_drift: 0.0,
        forcing: "guo".into(),
        collision: "trt".into(),
        fluid: FluidState {
            rho_liquid: 2.0,
            rho_vapor: 0.1,
            surface_tension_lu: 0.05,
            rho_top: 2.0,
            rho_wall: 2.0,
        },
        bubbles: usize::from(s < 1.0),
        grains: 450,
    };
    MemberOutcome {
        dir: config.name.clone(),
        config,
        wall_s: 1.0,
        result: Ok(summary),
    }
}

pub fn failed(s: f64) -> MemberOutcome {
    let config = builtin::demo(s);
    MemberOutcome {
        dir: config.name.clone(),
        config,
        wall_s: 0.5,
        result: Err("unstable at LBM step 7 (prototype t = 0.0100 s): test".into()),
    }
}
