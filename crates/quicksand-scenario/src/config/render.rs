//! `quicksand show NAME`: a complete, commented TOML file to copy and edit.

use toml::Value;

use super::Config;

/// One comment per key (units and meaning); a test checks that every key has one.
pub(crate) const KEY_DOCS: &[(&str, &str)] = &[
    ("name", "scenario name (output directories, legends)"),
    (
        "domain",
        "the box and its lattice; z is vertical (up), shaking along x, x and y periodic",
    ),
    (
        "domain.g_level",
        "centrifuge g-level N: model acceleration = N g; prototype = model × N in length and time",
    ),
    ("domain.dx_m", "lattice spacing δx, model metres"),
    ("domain.nodes", "lattice nodes [nx, ny, nz]"),
    (
        "fluid",
        "the pore liquid and its lattice Boltzmann discretisation",
    ),
    ("fluid.density_kg_m3", "liquid density, kg/m³"),
    (
        "fluid.viscosity_pa_s",
        "dynamic viscosity at the model scale, Pa·s (paper: 5.0 at 30 g)",
    ),
    (
        "fluid.tau",
        "relaxation time τ > 0.5; δt = c_s²(τ − ½) δx²/ν. Larger τ: cheaper, softer fluid",
    ),
    ("fluid.lattice", "d3q15 (paper) | d3q19 | d3q27"),
    (
        "fluid.collision",
        "bgk (paper) | trt (two relaxation times; wall placed exactly)",
    ),
    (
        "fluid.magic",
        "TRT magic parameter Λ (3/16: exact Poiseuille walls)",
    ),
    (
        "fluid.forcing",
        "guo | shift (original Shan–Chen) | edm (exact difference)",
    ),
    ("fluid.precision", "f64 | f32 storage of the populations"),
    (
        "fluid.fluid_gravity",
        "false: weightless fluid, buoyant grains (paper); true: body force ρ g on the fluid",
    ),
    (
        "multiphase",
        "Shan–Chen single-component multiphase (liquid + vapour bubbles)",
    ),
    (
        "multiphase.potential",
        "exp: ψ = 1 − e^(−ρ) (paper) | vdw | cs | pr (EOS-based ψ, Yuan & Schaefer 2006)",
    ),
    (
        "multiphase.g",
        "interaction strength G < 0 (paper −5.2; exp needs G < −4)",
    ),
    (
        "multiphase.t_over_tc",
        "temperature T/T_c of the EOS-based potentials, in (0, 1)",
    ),
    (
        "multiphase.wetting",
        "grain wettability: liquid (ρ_w = ρ_l, wetted grains; default) | neutral (virtual density, 90°) | fixed",
    ),
    ("multiphase.wall_density", "wall pseudo-density ρ_w (lattice units) for wetting = \"fixed\""),
    ("grains", "the grains"),
    ("grains.count", "number of grains"),
    ("grains.d_min_m", "smallest diameter, m (paper 4.8 mm)"),
    (
        "grains.d_max_m",
        "largest diameter, m (paper 7.2 mm); sizes uniform in between",
    ),
    (
        "grains.density_kg_m3",
        "solid density ρ_s, kg/m³ (inertia always uses ρ_s)",
    ),
    ("contact", "PFC linear contact (paper Eqs. 18–20)"),
    ("contact.kn_n_m", "normal stiffness K_n, N/m"),
    ("contact.ks_n_m", "shear stiffness K_s, N/m"),
    (
        "contact.damping_normal",
        "normal critical damping ratio β_n",
    ),
    ("contact.damping_shear", "shear critical damping ratio β_s"),
    ("contact.friction", "Coulomb friction coefficient μ"),
    ("deposit", "deposit generation by pluviation under gravity"),
    (
        "deposit.seed",
        "random seed of grain sizes and drop positions",
    ),
    (
        "deposit.pluviation_friction",
        "friction while pluviating (lower: denser deposit)",
    ),
    (
        "deposit.settle_ke_ratio",
        "settled when kinetic energy per grain < this × m g d",
    ),
    (
        "bubbles",
        "gas (vapour) bubbles that desaturate the deposit",
    ),
    (
        "bubbles.target_saturation",
        "target degree of saturation S (1: no bubbles)",
    ),
    (
        "bubbles.diameter_nodes",
        "bubble diameter in lattice nodes (paper: 60; smaller ones were unstable)",
    ),
    (
        "bubbles.depths_m_prototype",
        "prototype depths (m) of the bubbles, one at each, all of one radius sized to the target S; empty: full bubbles spread through the deposit, the last shrunk",
    ),
    (
        "bubbles.top_pressure",
        "top face's liquid pressure with bubbles: laplace (in equilibrium with a bubble of diameter_nodes) | coexistence (flat interface; bubbles condense) | compressed (coexistence + top_overpressure_lu, with or without bubbles; the water's vapour condenses, gas bubbles hold)",
    ),
    (
        "bubbles.top_overpressure_lu",
        "liquid pressure above coexistence with top_pressure = compressed, lattice units (0 to 0.05)",
    ),
    (
        "bubbles.kind",
        "what the bubbles hold: vapour (the liquid's own; no stable size at a constant-pressure top) | gas (a non-condensable ideal gas, second component; needs neutral wetting)",
    ),
    (
        "bubbles.gas_repulsion",
        "water-gas cross repulsion G_wg with kind = gas (5: verified; 3 to 6)",
    ),
    (
        "bubbles.gas_surface_tension_lu",
        "water-gas surface tension (lattice units) setting a gas bubble's initial Laplace pressure (measured 0.100)",
    ),
    (
        "motion",
        "base motion along x, applied to the base wall (grains and fluid)",
    ),
    (
        "motion.kind",
        "ramped-sine (paper Fig. 7) | record (PEER NGA .AT2/.VT2) | multisine (broadband, for f_0)",
    ),
    (
        "motion.peak_accel_g_prototype",
        "peak acceleration of the ramped sine, g (prototype)",
    ),
    (
        "motion.frequency_hz_prototype",
        "frequency of the ramped sine, Hz (prototype)",
    ),
    (
        "motion.band_hz_prototype",
        "lowest and highest line of the multisine, Hz (prototype)",
    ),
    (
        "motion.ramp_up_s_prototype",
        "ramp-up time to the peak, s (prototype; paper 4.5)",
    ),
    (
        "motion.hold_s_prototype",
        "time at the peak, s (prototype; paper 7.5)",
    ),
    (
        "motion.ramp_down_s_prototype",
        "ramp-down time, s (prototype; paper ~13)",
    ),
    (
        "motion.record",
        "PEER NGA .AT2 or .VT2 file for kind = \"record\" (builtin:elcentro-1940-180 is embedded)",
    ),
    ("motion.scale", "factor on the motion's amplitude"),
    (
        "coupling",
        "fluid–grain coupling (momentum exchange, sub-cycling)",
    ),
    (
        "coupling.dem_substeps",
        "DEM steps per LBM step; 0: automatic (δt_DEM ≤ 0.2 sqrt(m_min/K_n))",
    ),
    (
        "coupling.galilean_correction",
        "Galilean-invariant momentum exchange (Wen et al. 2014)",
    ),
    (
        "coupling.virtual_mass_coefficient",
        "added-mass stabilisation C_v (Schwarz et al. 2015): each grain's inertia is raised by C_v ρ_f V and the force C_v ρ_f V a_prev added; 0 = off (the explicit coupling, unstable for grains caged a few nodes apart)",
    ),
    (
        "coupling.implicit_drag",
        "apply the momentum exchange's drag on each grain implicitly in the DEM (Ladd & Verberg 2001); off: the explicit force, unstable for light grains a few nodes across",
    ),
    (
        "probes",
        "measurement slabs (paper §4): pore pressure, stresses, strain, saturation, ...",
    ),
    (
        "probes.depths_m_prototype",
        "prototype depths below the deposit surface, m",
    ),
    (
        "probes.interval_s_prototype",
        "sampling interval, prototype s (paper 0.0048)",
    ),
    (
        "probes.slab_diameters",
        "slab thickness in mean grain diameters (1–2)",
    ),
    ("output", "outputs of a run directory"),
    (
        "output.vtk_interval_s",
        "VTK snapshot interval, prototype s (0: none)",
    ),
    (
        "output.checkpoint_interval_s",
        "checkpoint interval, prototype s (0: only at the end)",
    ),
    (
        "output.checkpoints_kept",
        "checkpoints kept in checkpoints/ (>= 1; older ones are deleted, so keep 2 for a fallback)",
    ),
    ("output.figures", "draw the figures when the run ends"),
    ("run", "the run"),
    (
        "run.duration_s",
        "prototype seconds of shaking to simulate (absent: the whole motion)",
    ),
    (
        "run.equilibration_steps",
        "LBM steps of fluid equilibration before shaking",
    ),
    ("run.threads", "worker threads (0: all cores)"),
    (
        "run.health_interval_steps",
        "instability checks (NaN, ρ ≤ 0, Mach, grains leaving the box, kinetic energy) every this many LBM steps",
    ),
    (
        "run.mach_limit",
        "largest lattice Mach number |u|/c_s before the run stops as unstable, in (0, 1]",
    ),
];

pub(crate) fn doc(key: &str) -> Option<&'static str> {
    KEY_DOCS.iter().find(|(k, _)| *k == key).map(|(_, d)| *d)
}

/// Renders `cfg` as a complete TOML document with a comment on every key. Keys with no
/// value (optional ones left at their default) are shown commented out.
pub fn render_commented(cfg: &Config) -> String {
    let v = Value::try_from(cfg).expect("a config serialises");
    let Value::Table(t) = v else {
        unreachable!("a config is a table")
    };
    let mut s =
        String::from("# quicksand scenario — model SI units unless a key says prototype.\n");
    s.push_str("# Load it with `quicksand run FILE.toml`; override any key with --set section.key=value.\n\n");
    for (k, val) in t.iter().filter(|(_, v)| !v.is_table()) {
        s.push_str(&format!("# {}\n{k} = {val}\n\n", doc(k).unwrap_or("")));
    }
    for (sec, val) in t.iter().filter(|(_, v)| v.is_table()) {
        s.push_str(&format!("# {}\n[{sec}]\n", doc(sec).unwrap_or("")));
        if let Value::Table(st) = val {
            for (k, kv) in st {
                s.push_str(&format!(
                    "# {}\n{k} = {kv}\n",
                    doc(&format!("{sec}.{k}")).unwrap_or("")
                ));
            }
        }
        if sec == "run" && cfg.run.duration_s.is_none() {
            s.push_str(&format!(
                "# {}\n# duration_s = 10.0\n",
                doc("run.duration_s").unwrap_or("")
            ));
        }
        s.push('\n');
    }
    s
}
