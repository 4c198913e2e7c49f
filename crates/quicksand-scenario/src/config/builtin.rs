//! Built-in scenarios and studies, embedded in the binary (`quicksand list`).
//!
//! - `paper-s100|s92|s82`: the paper's model at full scale (Nateghi & El Shamy 2023 §4):
//!   50 × 50 × 190 mm deposit of ~3100 grains of 4.8–7.2 mm on a 103 × 103 × 480 lattice,
//!   30 g, fluid 1000 kg/m³ and 5.0 Pa·s, the ramped-sine motion.
//! - `demo-s100|s92|s82`: the same physics reduced to finish in minutes (see [`demo`]).
//! - `resonance`: 0.01 g at 3 Hz on the paper's deposit (paper §4.1).
//! - `resonance-broadband`, `demo-resonance`: a broadband multisine on the paper's and the
//!   demo's deposit, for f_0 from the transfer function (the K_n calibration, issue 5).
//! - `elcentro`: the paper's deposit under El Centro 1940 (NGA RSN6, component 180).

use super::*;

/// The El Centro 1940 record (PEER NGA-West2 RSN6, El Centro Array #9, 180°), embedded.
pub const ELCENTRO_AT2: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/motions/RSN6_IMPVALL.I_I-ELC180.AT2"
));
/// The `motion.record` value that names the embedded El Centro record.
pub const ELCENTRO_NAME: &str = "builtin:elcentro-1940-180";
/// PGA of the embedded record, g (computed from the file by `quicksand motion`).
pub const ELCENTRO_PGA_G: f64 = 0.28080;
/// PGA the `elcentro` scenario is scaled to, g (the paper's default peak).
pub const ELCENTRO_TARGET_PGA_G: f64 = 0.2;

/// Names and one-line descriptions of the built-in scenarios.
pub const SCENARIOS: &[(&str, &str)] = &[
    (
        "paper-s100",
        "the paper's deposit at full scale, 100 % saturated, ramped sine 0.2 g / 2 Hz",
    ),
    (
        "paper-s92",
        "the paper's deposit at full scale, desaturated to S = 92 %",
    ),
    (
        "paper-s82",
        "the paper's deposit at full scale, desaturated to S = 82 %",
    ),
    (
        "demo-s100",
        "reduced deposit (fewer grains, coarser lattice), 100 % saturated",
    ),
    ("demo-s92", "reduced deposit, desaturated to S = 92 %"),
    ("demo-s82", "reduced deposit, desaturated to S = 82 %"),
    (
        "resonance",
        "paper deposit, 0.01 g at 3 Hz: low-strain G_0, V_s and f_0",
    ),
    (
        "resonance-broadband",
        "paper deposit, multisine 0.05 g peak, 3–30 Hz: f_0, V_s, G_0 from the transfer function",
    ),
    (
        "demo-resonance",
        "reduced deposit, the same multisine: the K_n calibration run",
    ),
    (
        "elcentro",
        "paper deposit under El Centro 1940 (RSN6, 180°) scaled to PGA 0.2 g",
    ),
];

/// Names, descriptions and members of the built-in studies.
pub const STUDIES: &[(&str, &str, &[&str])] = &[
    (
        "demo",
        "reduced study: 100 % vs 92 % vs 82 % saturation (the default of `quicksand study`)",
        &["demo-s100", "demo-s92", "demo-s82"],
    ),
    (
        "paper",
        "the paper's study at full scale: 100 %, 92 %, 82 % saturation",
        &["paper-s100", "paper-s92", "paper-s82"],
    ),
];

fn saturation_suffix(s: f64) -> String {
    format!("s{}", (s * 100.0).round() as u32)
}

/// The paper's scenario at degree of saturation `s`. Grain count: the paper says "about
/// 3100", but 3100 grains of U(4.8, 7.2) mm (mean volume 117.6 mm³) would fill 77 % of a
/// 50 × 50 × 190 mm deposit; at the paper's porosity 0.41 the deposit holds 2380, so 2400
/// are used (the physics, porosity and height, take precedence over the count).
pub fn paper(s: f64) -> Config {
    Config {
        name: format!("paper-{}", saturation_suffix(s)),
        domain: Domain {
            g_level: 30.0,
            dx_m: 0.05 / 103.0,
            nodes: [103, 103, 480],
        },
        fluid: Fluid {
            density_kg_m3: 1000.0,
            viscosity_pa_s: 5.0,
            tau: 1.0,
            lattice: "d3q15".into(),
            collision: "trt".into(),
            magic: 3.0 / 16.0,
            forcing: "guo".into(),
            precision: "f64".into(),
            fluid_gravity: false,
        },
        multiphase: Multiphase {
            potential: "exp".into(),
            g: -5.2,
            t_over_tc: 0.7,
            wetting: "liquid".into(),
            wall_density: 0.0,
        },
        grains: Grains {
            count: 2400,
            d_min_m: 0.0048,
            d_max_m: 0.0072,
            density_kg_m3: 2650.0,
        },
        // K_n = K_s calibrated to the paper's G_0 ≈ 70 MPa (§4.1) from the transfer
        // function of `demo-resonance` (README, "Small-strain stiffness"): 7·10⁶ N/m.
        contact: Contact {
            kn_n_m: 7e6,
            ks_n_m: 7e6,
            damping_normal: 0.1,
            damping_shear: 0.1,
            friction: 0.5,
        },
        deposit: Deposit {
            seed: 1,
            pluviation_friction: 0.5,
            settle_ke_ratio: 1e-6,
        },
        bubbles: Bubbles {
            target_saturation: s,
            diameter_nodes: 60.0,
            depths_m_prototype: Vec::new(),
            top_pressure: "laplace".into(),
            top_overpressure_lu: 0.02,
            kind: "vapour".into(),
            gas_repulsion: 5.0,
            gas_surface_tension_lu: 0.1,
        },
        motion: Motion {
            kind: "ramped-sine".into(),
            peak_accel_g_prototype: 0.2,
            frequency_hz_prototype: 2.0,
            band_hz_prototype: [2.0, 40.0],
            ramp_up_s_prototype: 4.5,
            hold_s_prototype: 7.5,
            ramp_down_s_prototype: 13.0,
            record: String::new(),
            scale: 1.0,
        },
        coupling: Coupling {
            dem_substeps: 0,
            galilean_correction: false,
            implicit_drag: true,
            virtual_mass_coefficient: 1.0,
        },
        probes: Probes {
            depths_m_prototype: vec![0.6, 2.7, 4.8],
            interval_s_prototype: 0.0048,
            slab_diameters: 1.5,
        },
        output: Output {
            vtk_interval_s: 0.0,
            checkpoint_interval_s: 1.0,
            checkpoints_kept: 2,
            figures: true,
        },
        run: Run {
            duration_s: None,
            equilibration_steps: 2000,
            threads: 0,
            health_interval_steps: 50,
            mach_limit: 0.5,
        },
    }
}

/// The demo at saturation `s`: the paper's physics (30 g, the same grains, fluid, contact
/// law and motion shape) on a smaller, coarser model so that three scenarios finish in
/// minutes on 2 cores. Reduced: the box (30 × 30 mm lateral, a deposit about 100 mm deep
/// (3 m prototype) of 430 grains instead of 2400),
/// the resolution (about 7 nodes per grain diameter instead of 12.4), and the motion
/// (a shorter ramped sine). Bubbles scale with the lattice (30 nodes across).
///
/// Kept from the paper where the reduction would change the physics (session 4,
/// `docs/demo_exploration.md`): the porosity — pluviation friction 1.0 gives 0.408 against the
/// paper's 0.41 (0.390 at 0.5, with 450 grains; 430 fit at 1.0); the fluid's bulk
/// modulus — τ = 0.79 on the coarser lattice gives the paper case's K_f = 0.56 MPa (SPEC
/// §9; τ = 1 here gives 0.19 MPa); and grains without fluid adhesion — neutral wetting,
/// as the paper neglects "the adhesive force between solid particles due to the presence
/// of the fluids" (§4); with fully wetted grains the lattice's surface tension (300–1000×
/// water's) drives grains at a bubble unstable within 50–130 steps.
pub fn demo(s: f64) -> Config {
    let mut c = paper(s);
    c.name = format!("demo-{}", saturation_suffix(s));
    let dx = 0.03 / 36.0;
    c.domain = Domain {
        g_level: 30.0,
        dx_m: dx,
        nodes: [36, 36, 150],
    };
    c.grains.count = 430;
    c.deposit.pluviation_friction = 1.0;
    c.fluid.tau = 0.79;
    c.multiphase.wetting = "neutral".into();
    c.bubbles.diameter_nodes = 30.0;
    // Gas bubbles (a non-condensable second component) in a liquid held above its vapour
    // pressure, one at each probe depth as the paper's Fig. 6, all of one size; the
    // saturated member has the same compressed liquid (docs/gas_component_plan.md,
    // session 14).
    c.bubbles.kind = "gas".into();
    c.bubbles.top_pressure = "compressed".into();
    c.bubbles.depths_m_prototype = vec![0.6, 1.5, 2.4];
    c.motion.ramp_up_s_prototype = 1.0;
    c.motion.hold_s_prototype = 3.0;
    c.motion.ramp_down_s_prototype = 1.0;
    c.probes.depths_m_prototype = vec![0.6, 1.5, 2.4];
    c.run.equilibration_steps = 1000;
    c.output.checkpoint_interval_s = 0.0;
    c
}

/// The small-amplitude test of the paper §4.1: 0.01 g at 3 Hz.
pub fn resonance() -> Config {
    let mut c = paper(1.0);
    c.name = "resonance".into();
    c.motion.peak_accel_g_prototype = 0.01;
    c.motion.frequency_hz_prototype = 3.0;
    c.motion.ramp_up_s_prototype = 1.0;
    c.motion.hold_s_prototype = 8.0;
    c.motion.ramp_down_s_prototype = 1.0;
    c
}

/// The broadband input for f_0 from the transfer function (`run::transfer`): a
/// multisine of 0.05 g peak with lines 3–30 Hz (f_0 of the paper's deposit, 8.2 Hz, and of
/// the 3 m demo deposit, 10–20 Hz, inside), 0.25 s cosine ramps around 2.25 s, and 0.25 s
/// of rest after it for the response to decay. The paper's 3 Hz sine has no energy near
/// f_0, so `resonance` reports f_0 from its τ–γ fit only.
fn broadband(c: &mut Config) {
    c.motion.kind = "multisine".into();
    c.motion.peak_accel_g_prototype = 0.05;
    c.motion.band_hz_prototype = [3.0, 30.0];
    c.motion.ramp_up_s_prototype = 0.25;
    c.motion.hold_s_prototype = 2.25;
    c.motion.ramp_down_s_prototype = 0.25;
    c.run.duration_s = Some(3.0);
}

/// `resonance` with the broadband input ([`broadband`]).
pub fn resonance_broadband() -> Config {
    let mut c = paper(1.0);
    c.name = "resonance-broadband".into();
    broadband(&mut c);
    c
}

/// The demo deposit under the broadband input: the K_n calibration run (README,
/// "Small-strain stiffness").
pub fn demo_resonance() -> Config {
    let mut c = demo(1.0);
    c.name = "demo-resonance".into();
    broadband(&mut c);
    c
}

/// The paper's deposit under El Centro 1940, scaled to PGA 0.2 g.
pub fn elcentro() -> Config {
    let mut c = paper(1.0);
    c.name = "elcentro".into();
    c.motion.kind = "record".into();
    c.motion.record = ELCENTRO_NAME.into();
    c.motion.scale = ELCENTRO_TARGET_PGA_G / ELCENTRO_PGA_G;
    c
}

/// A built-in scenario by name.
pub fn scenario(name: &str) -> Option<Config> {
    Some(match name {
        "paper-s100" => paper(1.0),
        "paper-s92" => paper(0.92),
        "paper-s82" => paper(0.82),
        "demo-s100" => demo(1.0),
        "demo-s92" => demo(0.92),
        "demo-s82" => demo(0.82),
        "resonance" => resonance(),
        "resonance-broadband" => resonance_broadband(),
        "demo-resonance" => demo_resonance(),
        "elcentro" => elcentro(),
        _ => return None,
    })
}

/// The member scenarios of a built-in study.
pub fn study(name: &str) -> Option<Vec<Config>> {
    STUDIES.iter().find(|s| s.0 == name).map(|s| {
        s.2.iter()
            .map(|m| scenario(m).expect("member exists"))
            .collect()
    })
}

/// Every built-in name, for error messages.
pub fn all_names() -> String {
    let mut v: Vec<&str> = STUDIES.iter().map(|s| s.0).collect();
    v.extend(SCENARIOS.iter().map(|s| s.0));
    v.join(", ")
}
