//! Invariants of the two-component (water + non-condensable gas) fluid,
//! `quicksand_lbm::binary` (docs/gas_component_plan.md, steps 1–2):
//! - each component's mass and the total momentum are conserved (the pair forces cancel),
//!   and a body force adds exactly M a per step;
//! - a gas bubble obeys Laplace's law (Δp linear in 1/R through the origin);
//! - under a constant-pressure top a gas bubble keeps its size while the single-component
//!   vapour bubble of the same set-up condenses (SPEC §9: the reason for the gas), and
//!   compressed by a higher top pressure it follows Boyle's law p_g V = const (the
//!   `verify gas-bubble` case, `quicksand_lbm::verify::gas_bubble`).
//!
//! The water is the paper's (ψ = 1 − e^(−ρ), G_ww = −5.2) at τ = 1, D3Q19; G_wg = 5
//! (measured at 32³, R ≈ 10: the gas dissolved in the liquid is 4.8·10⁻³ of the bubble's
//! density, spurious currents 0.028; G_wg = 6 leaves the far liquid's gas density
//! slightly negative, −1.6·10⁻⁴, 9 the water's inside the bubble; 3 lets a bubble of
//! R = 8 dissolve entirely into a 32³ box within 1800 steps).

use quicksand_lbm::binary::{BinaryFluid, BinaryParams, GAS, WATER};
use quicksand_lbm::collision::MAGIC_DEFAULT;
use quicksand_lbm::multiphase::coexistence::mechanical_stability;
use quicksand_lbm::verify::gas_bubble::{self, GasBubbleInput};
use quicksand_lbm::verify::laplace::fit_line;
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, ShanChen, D3Q19};

const G_WG: f64 = 5.0;

/// A bubble of radius `r0` centred at `c` ([`gas_bubble::place_bubble`]).
fn bubble(fl: &mut BinaryFluid<D3Q19>, c: [f64; 3], r0: f64, rho_gas: f64) {
    gas_bubble::place_bubble(fl, c, r0, rho_gas).unwrap();
}

/// Equivalent radius (3V/4π)^(1/3) of the bubble at `centre`, V its equimolar volume.
fn radius(fl: &BinaryFluid<D3Q19>, centre: usize, far: usize) -> f64 {
    gas_bubble::equivalent_radius(gas_bubble::equimolar_volume(fl, centre, far))
}

/// Steps `fl` and checks that each component's mass stays within `tol` (relative) of
/// what it was.
fn assert_masses_kept(fl: &mut BinaryFluid<D3Q19>, steps: usize, tol: f64) {
    let m0 = [fl.total_mass(WATER), fl.total_mass(GAS)];
    for _ in 0..steps {
        fl.step();
    }
    for s in [WATER, GAS] {
        let rel = fl.total_mass(s) / m0[s] - 1.0;
        assert!(rel.abs() < tol, "component {s}: mass drift {rel:e}");
    }
}

/// Without gas (ρ_g = 0, G_wg = 0) the model is the single-component Shan–Chen fluid:
/// the same populations as `Fluid` (exp ψ, G = −5.2, Guo, BGK or TRT, with gravity) to
/// round-off after 100 steps of a perturbed liquid — an independent implementation
/// (row kernel, its own force and TRT pairing) against the coupled runs' solver.
#[test]
fn without_gas_it_is_the_single_component_fluid() {
    let grid = Grid::new(12, 10, 8);
    let accel = [0.0, 0.0, -1e-5];
    let rho0 = |x: usize, y: usize, z: usize| {
        let (x, y, z) = (x as f64, y as f64, z as f64);
        2.0 + 0.05
            * (std::f64::consts::TAU * x / 12.0).sin()
            * (std::f64::consts::TAU * y / 10.0).cos()
            + 0.02 * (std::f64::consts::TAU * z / 8.0).sin()
    };
    for collision in [
        Collision::Bgk { tau: 1.0 },
        Collision::Trt {
            tau: 0.79,
            magic: MAGIC_DEFAULT,
        },
    ] {
        let mut single = Fluid::<D3Q19, f64>::new(
            grid,
            FluidParams {
                collision,
                forcing: Forcing::Guo,
                shan_chen: Some(ShanChen::exponential(-5.2, 1.0)),
                accel,
                top_density: None,
            },
        )
        .unwrap();
        single.init_with(|x, y, z| (rho0(x, y, z), [0.0; 3]));
        let p = BinaryParams {
            collision,
            accel,
            ..BinaryParams::paper_water(1.0, 0.0)
        };
        let mut binary = BinaryFluid::<D3Q19>::new(grid, p).unwrap();
        binary.init_with(|x, y, z| (rho0(x, y, z), 0.0, [0.0; 3]));
        for _ in 0..100 {
            single.step();
            binary.step();
        }
        let mut worst = 0.0f64;
        for id in 0..grid.n() {
            for i in 0..19 {
                let (a, b) = (single.population(i, id), binary.population(WATER, i, id));
                worst = worst.max((a - b).abs() / a.abs());
            }
        }
        // The two sum the force and the moments in different orders: round-off. Measured
        // 7.5e-16 (BGK) and 1.2e-15 (TRT); with ω⁻ replaced by ω⁺ in the binary kernel the
        // TRT case differs by 1.3e-5.
        eprintln!("{collision:?}: worst relative difference {worst:e}");
        assert!(
            worst < 1e-12,
            "{collision:?}: worst relative difference {worst:e}"
        );
        assert_eq!(binary.total_mass(GAS), 0.0);
    }
}

/// f32 storage (f64 arithmetic; `Fluid` relaxes f32 storage in f32): a gas bubble in a periodic box
/// follows the f64 run. Measured after 400 steps: densities within 4.8e-8 of the maximum
/// density, the f32 run's gas mass drift −3.2e-8 (f64: ~1e-14).
#[test]
fn f32_storage_follows_f64() {
    let grid = Grid::new(16, 16, 16);
    let p = BinaryParams::paper_water(1.0, G_WG);
    let mut a = BinaryFluid::<D3Q19, f64>::new(grid, p).unwrap();
    let mut b = BinaryFluid::<D3Q19, f32>::new(grid, p).unwrap();
    let init = |x: usize, y: usize, z: usize| {
        let d =
            ((x as f64 - 7.5).powi(2) + (y as f64 - 7.5).powi(2) + (z as f64 - 7.5).powi(2)).sqrt();
        let out = 0.5 * (1.0 + ((d - 4.5) / 1.5).tanh());
        (0.13 + (2.09 - 0.13) * out, 0.15 * (1.0 - out), [0.0; 3])
    };
    a.init_with(init);
    b.init_with(init);
    let m0 = b.total_mass(GAS);
    for _ in 0..400 {
        a.step();
        b.step();
    }
    a.refresh();
    b.refresh();
    let mut worst = 0.0f64;
    for s in [WATER, GAS] {
        let scale = a.density(s).iter().cloned().fold(0.0, f64::max);
        for (x, y) in a.density(s).iter().zip(b.density(s)) {
            worst = worst.max((x - y).abs() / scale);
        }
    }
    let drift = b.total_mass(GAS) / m0 - 1.0;
    eprintln!(
        "f32 vs f64: worst density difference {worst:e} of the maximum; f32 gas drift {drift:e}"
    );
    // f32 keeps 2⁻²⁴ ≈ 6e-8 per stored value, and the stored rounding does not
    // accumulate coherently; 1e-6 leaves a 20× margin over the measured 4.8e-8 and fails
    // any conversion that loses more than f32's precision.
    assert!(worst < 1e-6, "worst {worst:e}");
    assert!(drift.abs() < 1e-6, "f32 gas drift {drift:e}");
}

#[test]
fn masses_and_momentum_are_conserved() {
    let grid = Grid::new(12, 12, 12);
    let mut fl = BinaryFluid::<D3Q19>::new(grid, BinaryParams::paper_water(1.0, G_WG)).unwrap();
    bubble(&mut fl, [5.5, 6.0, 6.5], 3.5, 0.15);
    // Streaming and collision conserve each component's populations' sum exactly in
    // arithmetic; 300 steps of sums over 3·10⁴ values in f64 drift by ~10⁻¹³ (measured
    // ~5·10⁻¹⁴ per 1000 steps at 32³): 10⁻¹¹ is round-off with a margin.
    assert_masses_kept(&mut fl, 300, 1e-11);
    // The pair forces cancel in sum (x ↔ x + e_i), so the total momentum stays at zero
    // up to round-off against the ~10⁻² momenta of the spurious currents.
    let m = fl.total_momentum();
    assert!(m.iter().all(|c| c.abs() < 1e-10), "momentum {m:?}");

    // A body force adds Σ_σ M_σ a each step.
    let a = [1e-6, -2e-6, 3e-6];
    let mut p = *fl.params();
    p.accel = a;
    let mut fl2 = BinaryFluid::<D3Q19>::new(grid, p).unwrap();
    bubble(&mut fl2, [5.5, 6.0, 6.5], 3.5, 0.15);
    let mass = fl2.total_mass(WATER) + fl2.total_mass(GAS);
    let steps = 50;
    for _ in 0..steps {
        fl2.step();
    }
    let m = fl2.total_momentum();
    for c in 0..3 {
        let expect = steps as f64 * mass * a[c];
        assert!(
            (m[c] - expect).abs() < 1e-9 * expect.abs(),
            "momentum {c}: {} vs {expect}",
            m[c]
        );
    }
}

/// Static solids (a sphere and the floor) bounce both components back: each component's
/// mass stays to round-off, and a solid node never holds fluid.
#[test]
fn solids_conserve_both_components() {
    let grid = Grid::new(12, 12, 14);
    let mut p = BinaryParams::paper_water(1.0, G_WG);
    p.bottom_wall = true;
    let mut fl = BinaryFluid::<D3Q19>::new(grid, p).unwrap();
    let mut solids = Vec::new();
    for id in 0..grid.n() {
        let [x, y, z] = grid.coords(id);
        let d2 = (x as f64 - 3.0).powi(2) + (y as f64 - 3.0).powi(2) + (z as f64 - 4.0).powi(2);
        if d2 < 6.25 {
            fl.set_solid(id);
            solids.push(id);
        }
    }
    // The bubble touches the sphere (centre distance 5.1 against radii 2.5 + 3.5).
    bubble(&mut fl, [6.0, 6.0, 6.0], 3.5, 0.15);
    // As in the periodic case: round-off, 10⁻¹¹ relative (the floor's and the sphere's
    // bounce-back returns every population that meets them).
    assert_masses_kept(&mut fl, 300, 1e-11);
    for &id in solids.iter().chain(&[grid.idx(5, 5, 0)]) {
        assert!(fl.is_solid(id));
        for i in 0..19 {
            assert_eq!(fl.population(WATER, i, id), 0.0);
            assert_eq!(fl.population(GAS, i, id), 0.0);
        }
    }
    assert!(fl
        .velocity()
        .iter()
        .all(|u| u.iter().all(|c| c.is_finite())));
}

/// A flat water–gas interface (a slab of gas across a periodic 4 × 4 × 64 box): the two
/// bulk phases are in mechanical equilibrium under the model's pressure
/// p = c_s²(ρ_w + ρ_g) + (c_s² G_ww/2) ψ_w² + c_s² G_wg ψ_w ρ_g (the probes' pore
/// pressure once coupled), and the gas dissolves in the liquid as Henry's law.
///
/// Measured (6000 steps): p_l 0.062878, p_g 0.062879; the dissolved gas ratio
/// ρ_g,l/ρ_g,g = 4.36·10⁻³ against the mean field's exp(−G_wg (ψ_w,l − ψ_w,g)) = 1.22·10⁻²
/// (the discrete interface excludes the gas more: 0.88 / 0.68 / 0.36 of the mean field at
/// G_wg = 3 / 4 / 5; at ρ_g 0.056 the ratio is 8.5·10⁻³). Air's Ostwald coefficient in
/// water is ~0.02: the model's gas is of the same order of solubility.
#[test]
fn flat_interface_balances_pressure_and_dissolves_gas_per_henry() {
    let grid = Grid::new(4, 4, 64);
    let mut fl = BinaryFluid::<D3Q19>::new(grid, BinaryParams::paper_water(1.0, G_WG)).unwrap();
    fl.init_with(|_, _, z| {
        let out = 0.5 * (1.0 + (((z as f64 - 31.5).abs() - 16.0) / 1.5).tanh());
        (0.13 + (2.09 - 0.13) * out, 0.15 * (1.0 - out), [0.0; 3])
    });
    for _ in 0..6000 {
        fl.step();
    }
    fl.refresh();
    let (gas, liquid) = (grid.idx(0, 0, 32), grid.idx(0, 0, 0));
    let (pl, pg) = (fl.pressure_at(liquid), fl.pressure_at(gas));
    // Mechanical equilibrium of the bulk phases: measured 1.8e-5 relative; 1e-4 allows
    // the residual of the slow (diffusive) approach at 6000 steps, while the pressure
    // without its cross term c_s² G_wg ψ_w ρ_g (1.0e-3 in the liquid, 4.4e-3 in the gas)
    // would differ by 5 % between the phases.
    assert!((pl - pg).abs() < 1e-4 * pl, "p_l {pl} vs p_g {pg}");
    let psi = |r: f64| 1.0 - (-r).exp();
    let (rw, rg) = (fl.density(WATER), fl.density(GAS));
    let ratio = rg[liquid] / rg[gas];
    let mean_field = (-G_WG * (psi(rw[liquid]) - psi(rw[gas]))).exp();
    eprintln!("p_l {pl} p_g {pg}; Henry ratio {ratio:e}, mean field {mean_field:e}");
    // The gas stays mostly out of the liquid (the bubble is non-condensable): below 1 %
    // of the gas phase's density, and not above the mean field's exclusion.
    assert!(
        ratio > 0.0 && ratio < 1e-2 && ratio < mean_field,
        "ratio {ratio:e}"
    );
}

/// Neutral wetting with both components: a gas bubble placed as a hemisphere on the floor
/// (32² × 24 column, top face at p0) settles as a hemisphere, height/base radius = 1 for
/// a 90° contact angle (a spherical cap has h/a = tan(θ/2)). Measured 0.991 after 2000
/// steps (θ = 89.5°; height 12.33, base radius 12.44 at z = 1; 0.989 with the plain
/// rather than the w-weighted mean of the neighbours, before session 13). With the floor's
/// neutral value averaged across the periodic z seam (the top layer's liquid counted) it
/// is 2.10 here (1.73 without the top face): a water-wetting floor. Tolerance 0.1 in h/a, ±6°, as the
/// single-component case's half node (`neutral_wetting.rs`).
#[test]
fn a_bubble_on_the_floor_meets_it_at_90_degrees() {
    let grid = Grid::new(32, 32, 24);
    let mut p = BinaryParams::paper_water(1.0, G_WG);
    let co = mechanical_stability(&p.water, p.g_ww).unwrap();
    p.bottom_wall = true;
    p.top_water_density = Some(co.rho_liquid);
    let mut fl = BinaryFluid::<D3Q19>::new(grid, p).unwrap();
    bubble(&mut fl, [15.5, 15.5, 0.5], 9.0, 0.15);
    for _ in 0..2000 {
        fl.step();
    }
    fl.refresh();
    let rho = fl.density(WATER);
    let mid = 0.5 * (rho[grid.idx(0, 0, 12)] + rho[grid.idx(15, 15, 1)]);
    // Where a run of densities crosses `mid`, by linear interpolation, from `start`.
    let cross = |v: &[f64], start: f64| {
        (1..v.len())
            .find(|&k| (v[k - 1] - mid) * (v[k] - mid) <= 0.0)
            .map(|k| start + (k - 1) as f64 + (mid - v[k - 1]) / (v[k] - v[k - 1]))
            .unwrap()
    };
    let column: Vec<f64> = (1..grid.nz).map(|z| rho[grid.idx(15, 15, z)]).collect();
    let row: Vec<f64> = (16..grid.nx).map(|x| rho[grid.idx(x, 15, 1)]).collect();
    // The wall lies halfway between z = 0 and 1; the bubble's axis between x = 15 and 16.
    let (h, a) = (cross(&column, 1.0) - 0.5, cross(&row, 16.0) - 15.5);
    eprintln!("height {h}, base radius {a}, ratio {}", h / a);
    assert!(a > 5.0 && (h / a - 1.0).abs() < 0.1, "h {h} a {a}");
}

#[test]
fn gas_bubbles_follow_laplace() {
    let n = 32;
    let grid = Grid::new(n, n, n);
    let c = n as f64 / 2.0 - 0.5;
    let mut inv_r = Vec::new();
    let mut dp = Vec::new();
    for r0 in [7.0, 9.0, 11.0] {
        let mut fl = BinaryFluid::<D3Q19>::new(grid, BinaryParams::paper_water(1.0, G_WG)).unwrap();
        bubble(&mut fl, [c, c, c], r0, 0.15);
        for _ in 0..1200 {
            fl.step();
        }
        fl.refresh();
        let centre = grid.idx(n / 2, n / 2, n / 2);
        let corner = grid.idx(0, 0, 0);
        inv_r.push(1.0 / radius(&fl, centre, corner));
        dp.push(fl.pressure_at(centre) - fl.pressure_at(corner));
    }
    let (slope, intercept, r2) = fit_line(&inv_r, &dp);
    eprintln!(
        "1/R {inv_r:?} dp {dp:?} sigma {} intercept {intercept} r2 {r2}",
        slope / 2.0
    );
    // Laplace: Δp = 2σ/R. Measured σ = 0.100, intercept 2.3·10⁻⁴ (1.3 % of the smallest
    // Δp), R² 0.9989 (at 24³ with R = 5–8 the intercept was −36 %: the liquid shell is
    // too thin). R² ≥ 0.99 as for the vapour bubbles (tests/laplace_case.rs);
    // the intercept within 15 % of the smallest Δp (the interface is ~3 nodes wide at
    // R = 5–8, an O(width/R) correction the vapour case also shows).
    assert!(r2 >= 0.99, "R² {r2}");
    assert!(slope > 0.0);
    assert!(
        intercept.abs() < 0.15 * dp[2],
        "intercept {intercept} vs Δp {dp:?}"
    );
}

/// The `verify gas-bubble` case at a small size: 16 × 16 × 32, R = 5, 2400 steps per
/// phase (the default is 24² × 48, R = 7, 4000 steps).
fn small() -> GasBubbleInput {
    GasBubbleInput {
        nx: 16,
        nz: 32,
        radius: 5.0,
        steps: 2400,
        ..Default::default()
    }
}

/// Under a constant-pressure top the gas bubble keeps its size and its gas, the vapour
/// bubble of the same column condenses, and the compressed gas bubble follows Boyle.
/// Measured (this size): R 6.50 → 6.54 over the second half (+0.65 %; tolerance 2 %:
/// it settles within ~600 steps); the vapour bubble gone (R = 0) by step 1200; gas mass
/// to round-off; with the top density 0.035 higher (Δp_out ≈ 0.005 against p_g ≈ 0.06)
/// V 1171 → 942 (−20 %), p_g 0.0582 → 0.0754, p_g V +4.2 % (tolerance 8 %: V is the
/// water's equimolar volume, and at R ≈ 6 the 2–3-node interface shell holds ~10 % of
/// the gas). Twice that top rise compresses the gas to ρ_g ≈ 0.28, where the repulsion
/// drives the water inside negative (−0.0025): `rho_gas` is limited to 0.25.
#[test]
fn gas_bubble_holds_condenses_without_gas_and_follows_boyle() {
    let r = gas_bubble::run(&small()).unwrap();
    let m = |k: &str| r.metrics[k].as_f64().unwrap();
    eprintln!("{}", r.to_text());
    assert!(r.pass, "{}", r.to_text());
    assert!(m("gas_radius_half") > 4.0);
    assert!(m("vapour_radius_end") < 0.5 * m("gas_radius_end"));
    assert!(m("volume_after") < 0.9 * m("volume_before"));
    assert!((m("boyle_ratio") - 1.0).abs() < 0.08);
}

#[test]
fn gas_bubble_inputs_name_their_key() {
    let key = |inp: GasBubbleInput| match gas_bubble::run(&inp) {
        Err(quicksand_lbm::LbmError::Invalid { key, .. }) => key,
        other => panic!("expected an Invalid error, got {:?}", other.map(|_| ())),
    };
    assert_eq!(key(GasBubbleInput { nx: 10, ..small() }), "nx");
    assert_eq!(key(GasBubbleInput { nz: 20, ..small() }), "nz");
    assert_eq!(
        key(GasBubbleInput {
            radius: 2.0,
            ..small()
        }),
        "radius"
    );
    assert_eq!(
        key(GasBubbleInput {
            rho_gas: 0.3,
            ..small()
        }),
        "rho_gas"
    );
    assert_eq!(
        key(GasBubbleInput {
            steps: 10,
            ..small()
        }),
        "steps"
    );
    assert_eq!(
        key(GasBubbleInput {
            top_rise: 0.0,
            ..small()
        }),
        "top_rise"
    );
    assert_eq!(
        key(GasBubbleInput {
            tau: 0.4,
            ..small()
        }),
        "tau"
    );
}

#[test]
fn bad_parameters_name_their_key() {
    let key = |p: BinaryParams| match BinaryFluid::<D3Q19>::new(Grid::new(4, 4, 4), p) {
        Err(quicksand_lbm::LbmError::Invalid { key, .. }) => key,
        other => panic!("expected an Invalid error, got {:?}", other.map(|_| ())),
    };
    let ok = BinaryParams::paper_water(1.0, G_WG);
    assert_eq!(
        key(BinaryParams {
            collision: Collision::Bgk { tau: 0.5 },
            ..ok
        }),
        "tau"
    );
    assert_eq!(
        key(BinaryParams {
            collision: Collision::Trt {
                tau: 0.8,
                magic: 0.0
            },
            ..ok
        }),
        "magic"
    );
    assert_eq!(key(BinaryParams { g_wg: -1.0, ..ok }), "g_wg");
    assert_eq!(key(BinaryParams { g_ww: 0.0, ..ok }), "g_ww");
    assert_eq!(
        key(BinaryParams {
            top_water_density: Some(2.0),
            ..ok
        }),
        "bottom_wall"
    );
    assert_eq!(
        key(BinaryParams {
            accel: [f64::NAN, 0.0, 0.0],
            ..ok
        }),
        "accel"
    );
}
