//! Invariant: a fluid saved after A steps and loaded into a freshly constructed fluid
//! continues bit for bit like the original: after B more steps both hold the same
//! populations, owners, body motions, moments and ψ, byte for byte (Shan–Chen, a moving
//! solid that covers and uncovers nodes, f64 and f32 storage).

use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::equilibrium::feq;
use quicksand_lbm::lattice::Q_MAX;
use quicksand_lbm::{
    Collision, Fluid, FluidParams, Forcing, Grid, Lattice, Real, ShanChen, D3Q15, D3Q19,
};
use quicksand_report::codec::{Decoder, Encoder};

const N: usize = 16;

fn params() -> FluidParams {
    FluidParams {
        collision: Collision::Bgk { tau: 1.0 },
        forcing: Forcing::Guo,
        shan_chen: Some(ShanChen::exponential(-5.2, 1.5)),
        accel: [0.0, 0.0, -1e-5],
        top_density: None,
    }
}

fn fresh<L: Lattice, T: Real>() -> Fluid<L, T> {
    Fluid::new(Grid::new(N, N, N), params()).unwrap()
}

/// A droplet of liquid in vapour, a static wall slab and one moving body.
fn setup<L: Lattice, T: Real>() -> Fluid<L, T> {
    let mut f = fresh::<L, T>();
    let c = N as f64 / 2.0;
    f.init_with(|x, y, z| {
        let r2 = (x as f64 - c).powi(2) + (y as f64 - c).powi(2) + (z as f64 - c).powi(2);
        (if r2 < 16.0 { 2.0 } else { 0.15 }, [0.0; 3])
    });
    let g = f.grid();
    for x in 0..N {
        for y in 0..N {
            f.set_solid(g.idx(x, y, 0), 0);
        }
    }
    f.add_body(BodyMotion {
        velocity: [0.01, 0.0, 0.0],
        omega: [0.0; 3],
        center: [0.0; 3],
    });
    f
}

/// Moves the bar of body 1 one node along x every 3 steps (a deterministic drive, applied
/// identically in both runs): uncovered nodes are refilled at equilibrium.
fn drive<L: Lattice, T: Real>(f: &mut Fluid<L, T>) {
    let s = f.steps() as usize;
    if !s.is_multiple_of(3) {
        return;
    }
    let g = f.grid();
    let (old, new) = ((s / 3) % N, (s / 3 + 1) % N);
    let mut fe = [0.0; Q_MAX];
    feq::<L>(0.15, [0.0; 3], &mut fe);
    for y in 4..8 {
        for z in 4..8 {
            let id = g.idx(old, y, z);
            f.set_fluid(id);
            for i in 0..L::Q {
                f.set_population(i, id, fe[i]);
            }
        }
    }
    f.set_body_motion(
        1,
        BodyMotion {
            velocity: [0.01, 0.0, 0.0],
            omega: [0.0; 3],
            center: [new as f64, 5.5, 5.5],
        },
    );
    for y in 4..8 {
        for z in 4..8 {
            f.set_solid(g.idx(new, y, z), 1);
        }
    }
}

fn run<L: Lattice, T: Real>(f: &mut Fluid<L, T>, steps: usize) {
    for k in 0..steps {
        drive(f);
        if k % 2 == 0 {
            f.step_with_moments();
        } else {
            f.step();
        }
    }
}

fn bytes<L: Lattice, T: Real>(f: &Fluid<L, T>) -> Vec<u8> {
    let mut e = Encoder::new();
    f.save_state(&mut e);
    e.into_bytes()
}

fn check<L: Lattice, T: Real>() {
    let mut a = setup::<L, T>();
    run(&mut a, 25);
    let saved = bytes(&a);
    run(&mut a, 20);
    let x = bytes(&a);

    let mut b = fresh::<L, T>();
    let mut dec = Decoder::new(&saved);
    b.load_state(&mut dec).unwrap();
    dec.finish().unwrap();
    assert_eq!(b.steps(), 25);
    assert_eq!(b.node_flags(), {
        let mut c = setup::<L, T>();
        run(&mut c, 25);
        c.node_flags().to_vec()
    });
    run(&mut b, 20);
    let y = bytes(&b);
    assert_eq!(b.steps(), 45);
    assert!(x == y, "resumed fluid differs from the uninterrupted one");
    assert_eq!(a.node_flags(), b.node_flags());
    // The run is not trivial: a liquid and a vapour phase remain.
    let (lo, hi) = a
        .density()
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
    assert!(hi > 1.0 && lo < 0.5 && lo > 0.0, "densities {lo}..{hi}");
}

#[test]
fn resumed_fluid_is_bit_identical_d3q19_f64() {
    check::<D3Q19, f64>();
}

#[test]
fn resumed_fluid_is_bit_identical_d3q15_f32() {
    check::<D3Q15, f32>();
}
