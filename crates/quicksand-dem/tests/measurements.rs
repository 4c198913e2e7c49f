//! Invariant: the slab measurements are exact where geometry is known — sphere–slab volumes
//! (whole sphere, hemisphere, cap), a simple-cubic lattice's porosity 1 − π/6 and its
//! coordination number 6 — and the Love–Weber stress and the traction through a plane of a
//! grain column at rest balance the weight above.

use quicksand_dem::measure::coordination::slab_coordination;
use quicksand_dem::measure::porosity::{slab_porosity, sphere_slab_volume};
use quicksand_dem::measure::stress::{plane_stress, slab_stress};
use quicksand_dem::{ContactParams, Dem, DemParams, Domain, Particles, Wall, G0};
use std::f64::consts::PI;

#[test]
fn sphere_slab_volumes() {
    let r = 2.0;
    let v = 4.0 / 3.0 * PI * r * r * r;
    assert!((sphere_slab_volume(0.0, r, -5.0, 5.0) - v).abs() < 1e-12);
    assert!((sphere_slab_volume(0.0, r, 0.0, 5.0) - 0.5 * v).abs() < 1e-12);
    // Cap of height h = 1: π h² (3r − h)/3.
    let cap = PI * 1.0 * (3.0 * r - 1.0) / 3.0;
    assert!((sphere_slab_volume(0.0, r, 1.0, 9.0) - cap).abs() < 1e-12);
    assert_eq!(sphere_slab_volume(0.0, r, 3.0, 4.0), 0.0);
}

#[test]
fn simple_cubic_lattice() {
    // 4 × 4 × 6 touching spheres (spacing 2r, overlap 1e-9 m so contacts count).
    let r = 3e-3;
    let a = 2.0 * r - 1e-9;
    let mut p = Particles::new();
    for k in 0..6 {
        for j in 0..4 {
            for i in 0..4 {
                let x = [
                    (i as f64 + 0.5) * a,
                    (j as f64 + 0.5) * a,
                    (k as f64 + 0.5) * a,
                ];
                p.push_sphere(x, [0.0; 3], r, 2650.0).unwrap();
            }
        }
    }
    let dom = Domain::periodic_xy(4.0 * a, 4.0 * a);
    // A slab of whole cells: porosity 1 − π/6 up to the 1e-9 m overlap.
    let n = slab_porosity(&p, &dom, a, 5.0 * a);
    assert!((n - (1.0 - PI / 6.0)).abs() < 1e-5, "{n}");
    let params = DemParams {
        gravity_m_s2: [0.0; 3],
        ..DemParams::default()
    };
    let mut dem = Dem::new(p, vec![], dom, params).unwrap();
    dem.step().unwrap();
    // Interior layers (away from the free top and bottom): 6 contacts each.
    let c = slab_coordination(&dem, 1.2 * a, 4.8 * a);
    assert_eq!(c.grains, 64);
    assert!((c.z - 6.0).abs() < 1e-12 && c.rattlers == 0, "{c:?}");
}

/// A 3 × 3 × 5 stack of spheres resting on the floor, settled with strong damping:
/// (the system, one grain's mass, the spacing, the box side).
fn settled_stack() -> (Dem, f64, f64, f64) {
    let r = 3e-3;
    let a = 2.0 * r;
    let mut p = Particles::new();
    for k in 0..5 {
        for j in 0..3 {
            for i in 0..3 {
                let x = [
                    (i as f64 + 0.5) * a,
                    (j as f64 + 0.5) * a,
                    (k as f64 + 0.5) * a,
                ];
                p.push_sphere(x, [0.0; 3], r, 2650.0).unwrap();
            }
        }
    }
    let m = p.mass[0];
    let l = 3.0 * a + 1e-7;
    let params = DemParams {
        contact: ContactParams {
            beta_n: 0.7,
            beta_s: 0.7,
            ..Default::default()
        },
        dt_s: 1e-6,
        ..DemParams::default()
    };
    let mut dem = Dem::new(p, vec![Wall::floor(0.0)], Domain::periodic_xy(l, l), params).unwrap();
    dem.step_n(20_000).unwrap();
    (dem, m, a, l)
}

#[test]
fn love_weber_balances_the_weight() {
    let (dem, m, a, l) = settled_stack();
    // Slab holding layers 1 and 2 (centres at 1.5a and 2.5a): Σ f l over the grains =
    // (weight carried below each grain) × branch length, per volume.
    let s = slab_stress(&dem, a, 3.0 * a);
    // Each grain of layer k carries the weight of itself and (4 − k) above, through
    // contacts above (m g (4 − k) over branch arm a/2) and below (m g (5 − k) over a/2).
    let per_grain = |k: f64| m * G0 * ((4.0 - k) + (5.0 - k)) * 0.5 * a;
    let expect = 9.0 * (per_grain(1.0) + per_grain(2.0)) / (l * l * 2.0 * a);
    assert!(
        (s[2][2] - expect).abs() < 1e-3 * expect,
        "{} vs {expect}",
        s[2][2]
    );
    assert!(s[0][2].abs() < 1e-6 * expect);
}

#[test]
fn plane_stress_carries_the_weight_above() {
    let (dem, m, a, l) = settled_stack();
    // Every plane between two layers, and the one between the floor and the first layer
    // (crossed by the floor contacts' branches), carries the weight of the layers above
    // it; the stack is at rest, so only the remaining damping of the settling is left:
    // 1e-3 of the weight, as the Love–Weber check above.
    for k in 0..5 {
        let z = k as f64 * a + 0.25 * a;
        let expect = 9.0 * (5 - k) as f64 * m * G0 / (l * l);
        let s = plane_stress(&dem, z);
        assert!(
            (s - expect).abs() < 1e-3 * expect,
            "plane {k}: {s} vs {expect}"
        );
    }
    // Above the stack nothing is carried.
    assert_eq!(plane_stress(&dem, 5.5 * a), 0.0);
}
