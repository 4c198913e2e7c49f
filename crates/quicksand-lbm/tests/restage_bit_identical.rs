//! Invariant: when a body's motion changes between `Fluid::prepare` and the step, the
//! step's restaging (which replays the links the first staging recorded) writes the
//! bounce-back slots a fresh staging with the new motion would have written, bit for
//! bit. Two identical fluids with a translating and spinning sphere next to a static
//! wall: one is prepared with motion M1 and then given M2, the other steps with M2 from
//! the start; after the step (and two more, the motion changing again after each
//! prepare) their populations are identical. A second sphere keeps one moving motion
//! throughout, so the restaging skips its links (and the wall's) as unchanged since the
//! staging: the test fails if it skips a changed body or rewrites an unchanged one
//! wrongly. Without Shan–Chen, so that ψ — which keeps the densities of the prepare —
//! plays no part.

use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::{
    Collision, Fluid, FluidParams, Forcing, Grid, Lattice, Real, D3Q15, D3Q19, D3Q27,
};

const N: usize = 14;

fn motion(k: usize) -> BodyMotion {
    let s = 1.0 + k as f64;
    BodyMotion {
        velocity: [0.01 * s, -0.004, 0.002 * s],
        omega: [0.003, -0.002 * s, 0.005],
        // Near the x seam, so that some levers take the minimum image.
        center: [0.7 + 0.1 * s, 7.0, 7.5],
    }
}

fn fluid<L: Lattice, T: Real>() -> Fluid<L, T> {
    let params = FluidParams {
        collision: Collision::Bgk { tau: 0.8 },
        forcing: Forcing::Guo,
        shan_chen: None,
        accel: [1e-5, 0.0, 0.0],
        top_density: None,
    };
    let mut f = Fluid::<L, T>::new(Grid::new(N, N, N), params).unwrap();
    f.init_with(|x, y, z| {
        let u = [
            0.01 * (y as f64 / N as f64),
            0.002,
            -0.001 * (x as f64 / N as f64),
        ];
        (1.0 + 0.01 * (z as f64 / N as f64), u)
    });
    let g = f.grid();
    for x in 0..N {
        for y in 0..N {
            f.set_solid(g.idx(x, y, 0), 0);
        }
    }
    let b = f.add_body(motion(0));
    add_sphere(&mut f, b, motion(0).center, 3.0);
    let steady = BodyMotion {
        center: [8.0, 3.5, 11.0],
        ..motion(6)
    };
    let s = f.add_body(steady);
    add_sphere(&mut f, s, steady.center, 2.0);
    f
}

fn add_sphere<L: Lattice, T: Real>(f: &mut Fluid<L, T>, b: u32, c: [f64; 3], r: f64) {
    let g = f.grid();
    for z in 0..N {
        for y in 0..N {
            for x in 0..N {
                let mut d2 = 0.0;
                for (a, p) in [x, y, z].into_iter().enumerate() {
                    let mut d = p as f64 - c[a];
                    d -= N as f64 * (d / N as f64).round();
                    d2 += d * d;
                }
                if d2 < r * r {
                    f.set_solid(g.idx(x, y, z), b);
                }
            }
        }
    }
}

fn check<L: Lattice, T: Real>() {
    let mut a = fluid::<L, T>();
    let mut b = fluid::<L, T>();
    for k in 0..3 {
        // a: staged with the old motion, then restaged with the new one.
        a.prepare();
        a.set_body_motion(1, motion(k + 1));
        a.step();
        // b: staged once, with the new motion.
        b.set_body_motion(1, motion(k + 1));
        b.step();
        let (pa, pb) = (a.populations(), b.populations());
        let same = pa
            .iter()
            .zip(pb)
            .all(|(x, y)| x.to_f64().to_bits() == y.to_f64().to_bits());
        assert!(same, "{} step {k}: restaged populations differ", L::NAME);
    }
}

#[test]
fn restaging_equals_a_fresh_staging() {
    check::<D3Q15, f64>();
    check::<D3Q19, f64>();
    check::<D3Q27, f32>();
}
