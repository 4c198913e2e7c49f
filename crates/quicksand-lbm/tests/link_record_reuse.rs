//! Invariant: a staging that takes a plane's bounce-back links from the last staging's
//! record (`Fluid::set_link_record_reuse`, the default: rows whose nodes' flags did not
//! change) writes the bits a staging that decodes every plane's link masks and owners
//! afresh writes. Two identical fluids, one reusing and one not: a floor and a rod (body
//! 0), a static sphere (body 2) and a translating, spinning sphere (body 1) that moves by 0.4
//! node per step — nodes turn solid, turn fluid again (refilled at rest, ρ = 1) and pass
//! from one owner to the other, in the planes it spans only — while its motion changes
//! between each prepare and its step (so the step restages from the record). After every
//! step both fluids' populations (and the gas's) are identical, and the reusing fluid
//! reused some planes, staged others afresh and, in planes it reused, decoded the rows
//! the sphere's moves touched afresh (all three paths ran). Without Shan–Chen (the
//! standalone staging), with it (the staging fused with the ψ pass) and with gas.

use quicksand_lbm::boundary::{BodyMotion, FLUID};
use quicksand_lbm::fluid::Gas;
use quicksand_lbm::{
    Collision, Fluid, FluidParams, Forcing, Grid, Lattice, Real, ShanChen, D3Q15, D3Q19,
};

const N: usize = 16;

fn center(k: usize) -> [f64; 3] {
    [3.0 + 0.4 * k as f64, 8.0, 6.5]
}

fn motion(k: usize) -> BodyMotion {
    let s = 1.0 + k as f64;
    BodyMotion {
        velocity: [0.01 * s, -0.004, 0.002 * s],
        omega: [0.003, -0.002 * s, 0.005],
        center: center(k),
    }
}

/// A static rod of the wall (body 0) along x at y = 1, z = 6: its planes have links in
/// rows the sphere never reaches, so a staging reuses their rows while it decodes the
/// sphere's rows afresh.
fn on_rod(p: [usize; 3]) -> bool {
    p[1] == 1 && p[2] == 6
}

fn inside(p: [usize; 3], c: [f64; 3], r: f64) -> bool {
    let mut d2 = 0.0;
    for (a, q) in p.into_iter().enumerate() {
        let mut d = q as f64 - c[a];
        d -= N as f64 * (d / N as f64).round();
        d2 += d * d;
    }
    d2 < r * r
}

/// The moving sphere at its k-th place: nodes inside become body 1's (taken from the
/// static sphere where they overlap it), nodes it left become fluid at rest, ρ = 1, or
/// return to the static sphere.
fn place<L: Lattice, T: Real>(f: &mut Fluid<L, T>, k: usize) {
    let g = f.grid();
    let c = center(k);
    for id in 0..g.n() {
        let p = g.coords(id);
        if p[2] == 0 || on_rod(p) {
            continue;
        }
        let was = f.owner()[id];
        if inside(p, c, 3.0) {
            f.set_solid(id, 1);
        } else if inside(p, [10.0, 8.0, 6.0], 2.5) {
            f.set_solid(id, 2);
        } else if was != FLUID {
            f.set_fluid(id);
            for i in 0..L::Q {
                f.set_population(i, id, L::W[i]);
                if f.has_gas() {
                    f.set_gas_population(i, id, 0.01 * L::W[i]);
                }
            }
        }
    }
}

fn fluid<L: Lattice, T: Real>(shan_chen: Option<ShanChen>, reuse: bool) -> Fluid<L, T> {
    let gas = shan_chen.as_ref().is_some_and(|s| s.gas.is_some());
    let params = FluidParams {
        collision: Collision::Bgk { tau: 0.8 },
        forcing: Forcing::Guo,
        shan_chen,
        accel: [1e-5, 0.0, 0.0],
        top_density: None,
    };
    let mut f = Fluid::<L, T>::new(Grid::new(N, N, N), params).unwrap();
    f.set_link_record_reuse(reuse);
    f.init_with(|x, y, z| {
        let u = [0.01 * (y as f64 / N as f64), 0.002, -0.001];
        (
            1.0 + 0.01 * (z as f64 / N as f64) + 0.002 * (x % 3) as f64,
            u,
        )
    });
    if gas {
        f.init_gas_with(|x, _, _| (0.01 + 0.001 * (x % 2) as f64, [0.0; 3]));
    }
    let g = f.grid();
    for x in 0..N {
        for y in 0..N {
            f.set_solid(g.idx(x, y, 0), 0);
        }
        f.set_solid(g.idx(x, 1, 6), 0);
    }
    assert_eq!(f.add_body(motion(0)), 1);
    assert_eq!(
        f.add_body(BodyMotion {
            center: [10.0, 8.0, 6.0],
            ..BodyMotion::STATIC
        }),
        2
    );
    place(&mut f, 0);
    f
}

fn same_bits<T: Real>(a: &[T], b: &[T]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| x.to_f64().to_bits() == y.to_f64().to_bits())
}

fn check<L: Lattice, T: Real>(shan_chen: Option<ShanChen>, what: &str) {
    let mut a = fluid::<L, T>(shan_chen, true);
    let mut b = fluid::<L, T>(shan_chen, false);
    for k in 0..6 {
        for f in [&mut a, &mut b] {
            if k > 0 {
                place(f, k);
            }
            f.prepare();
            f.set_body_motion(1, motion(k + 1));
            f.step();
        }
        assert!(
            same_bits(a.populations(), b.populations()),
            "{} {what}, step {k}: populations differ",
            L::NAME
        );
        if a.has_gas() {
            let ga: Vec<f64> = (0..a.grid().n())
                .map(|id| a.gas_population(3, id))
                .collect();
            let gb: Vec<f64> = (0..b.grid().n())
                .map(|id| b.gas_population(3, id))
                .collect();
            assert!(
                same_bits(&ga, &gb),
                "{} {what}, step {k}: gas differs",
                L::NAME
            );
        }
    }
    let (staged, reused) = a.link_planes_staged();
    let rows = a.link_rows_redecoded();
    println!(
        "{} {what}: populations identical after 6 steps; {reused} of {staged} plane stagings reused, {rows} of their rows decoded afresh",
        L::NAME
    );
    assert!(
        reused > 0 && reused < staged && rows > 0,
        "{} {what}: {reused} of {staged} plane stagings reused, {rows} rows decoded afresh (all three paths must run)",
        L::NAME
    );
    assert_eq!(b.link_planes_staged().1, 0, "{what}: reuse was off");
}

#[test]
fn a_reused_link_record_stages_the_bits_of_a_fresh_one() {
    check::<D3Q15, f64>(None, "without Shan-Chen");
    check::<D3Q19, f32>(Some(ShanChen::exponential(-5.2, 1.0)), "Shan-Chen");
    let mut sc = ShanChen::exponential(-5.2, -1.0);
    sc.gas = Some(Gas { g_wg: 5.0 });
    check::<D3Q19, f64>(Some(sc), "Shan-Chen with gas");
}
