//! Velocity Verlet (kick–drift–kick), the central-difference scheme of PFC (paper ref. 65):
//! v(t+δt/2) = v(t) + δt/2 a(t); x(t+δt) = x(t) + δt v(t+δt/2); forces at t+δt from x(t+δt)
//! and v(t+δt/2); v(t+δt) = v(t+δt/2) + δt/2 a(t+δt). The same for ω with I = 2/5 m R²
//! (spheres: no gyroscopic term).
//!
//! a = (F_contact + F_ext − ζ v)/m + g (1 − ρ_f/ρ_s): buoyant weight, full inertia. The
//! linear drag ζ of the external slot ([`Particles::drag`]) is implicit in each half kick:
//! v' = (v + h a_rest)/(1 + h ζ/m), h = δt/2 — exact multiplication by 1 when ζ = 0.

use rayon::prelude::*;

use crate::particles::Particles;

/// Per-grain constants of the integrator (derived once from the grains and parameters).
#[derive(Debug, Clone, Default)]
pub(crate) struct Inverse {
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    /// 1 − ρ_f/ρ_s: the weight as a fraction of m g.
    pub weight_factor: Vec<f64>,
}

impl Inverse {
    /// Appends grain i's constants: 1/(m + m_v), 1/(I + I_v) and the weight
    /// (1 − ρ_f/ρ_s) m/(m + m_v) as a fraction of (m + m_v) g.
    pub(crate) fn push(&mut self, p: &Particles, i: usize, rho_f: f64) {
        let [mv, iv] = p.virtual_mass[i];
        let m = p.mass[i] + mv;
        self.inv_mass.push(1.0 / m);
        self.inv_inertia.push(1.0 / (p.inertia[i] + iv));
        let wf = 1.0 - rho_f / p.density[i];
        // Exactly the old factor when m_v = 0.
        self.weight_factor
            .push(if mv == 0.0 { wf } else { wf * p.mass[i] / m });
    }
}

/// Grains per parallel task.
const MIN_LEN: usize = 512;

/// First half: half kick, then drift. Returns the largest squared displacement since the
/// last neighbour build (infinite when a grain is not finite or there was no build), so the
/// rebuild check costs no extra pass over the grains.
pub(crate) fn kick_drift(
    p: &mut Particles,
    inv: &Inverse,
    g: [f64; 3],
    dt: f64,
    x_build: &[[f64; 3]],
) -> f64 {
    let h = 0.5 * dt;
    if x_build.len() != p.x.len() {
        kick_drift_only(p, inv, g, dt);
        return f64::INFINITY;
    }
    let (f, t, fe, te, dg) = (&p.force, &p.torque, &p.f_ext, &p.t_ext, &p.drag);
    p.x.par_chunks_mut(MIN_LEN)
        .zip(p.v.par_chunks_mut(MIN_LEN))
        .zip(p.w.par_chunks_mut(MIN_LEN))
        .enumerate()
        .map(|(c, ((xs, vs), ws))| {
            // Slice every input to the chunk so the loop runs without bounds checks.
            let len = xs.len();
            let r = c * MIN_LEN..c * MIN_LEN + len;
            let (f, t, fe, te) = (&f[r.clone()], &t[r.clone()], &fe[r.clone()], &te[r.clone()]);
            let dg = &dg[r.clone()];
            let (im, ii, wf) = (
                &inv.inv_mass[r.clone()],
                &inv.inv_inertia[r.clone()],
                &inv.weight_factor[r.clone()],
            );
            let xb = &x_build[r];
            let (vs, ws) = (&mut vs[..len], &mut ws[..len]);
            let mut worst: f64 = 0.0;
            for q in 0..len {
                let mut d2 = 0.0;
                let (ct, cr) = implicit_factors(dg[q], im[q], ii[q], h);
                for d in 0..3 {
                    vs[q][d] = (vs[q][d] + h * ((f[q][d] + fe[q][d]) * im[q] + g[d] * wf[q])) * ct;
                    xs[q][d] += dt * vs[q][d];
                    ws[q][d] = (ws[q][d] + h * (t[q][d] + te[q][d]) * ii[q]) * cr;
                    // Positions are wrapped only at a rebuild: this is the true displacement.
                    let s = xs[q][d] - xb[q][d];
                    d2 += s * s;
                }
                // A non-finite grain forces a rebuild, whose check reports it.
                worst = if d2.is_nan() {
                    f64::INFINITY
                } else {
                    worst.max(d2)
                };
            }
            worst
        })
        .reduce(|| 0.0, f64::max)
}

fn kick_drift_only(p: &mut Particles, inv: &Inverse, g: [f64; 3], dt: f64) {
    let h = 0.5 * dt;
    let (f, t, fe, te, dg) = (&p.force, &p.torque, &p.f_ext, &p.t_ext, &p.drag);
    p.x.par_iter_mut()
        .zip(p.v.par_iter_mut())
        .zip(p.w.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, ((x, v), w))| {
            let im = inv.inv_mass[i];
            let ii = inv.inv_inertia[i];
            let wf = inv.weight_factor[i];
            let (ct, cr) = implicit_factors(dg[i], im, ii, h);
            for d in 0..3 {
                v[d] = (v[d] + h * ((f[i][d] + fe[i][d]) * im + g[d] * wf)) * ct;
                x[d] += dt * v[d];
                w[d] = (w[d] + h * (t[i][d] + te[i][d]) * ii) * cr;
            }
        });
}

/// Second half kick of one grain (fused into the force reduction, which owns the grain).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn kick_one(
    v: &mut [f64; 3],
    w: &mut [f64; 3],
    f: [f64; 3],
    t: [f64; 3],
    fe: [f64; 3],
    te: [f64; 3],
    drag: [f64; 2],
    im: f64,
    ii: f64,
    wf: f64,
    g: [f64; 3],
    h: f64,
) {
    let (ct, cr) = implicit_factors(drag, im, ii, h);
    for d in 0..3 {
        v[d] = (v[d] + h * ((f[d] + fe[d]) * im + g[d] * wf)) * ct;
        w[d] = (w[d] + h * (t[d] + te[d]) * ii) * cr;
    }
}

/// The backward-Euler factors 1/(1 + h ζ/m) and 1/(1 + h ζ_r/I) of a half kick.
#[inline(always)]
fn implicit_factors(drag: [f64; 2], im: f64, ii: f64, h: f64) -> (f64, f64) {
    (
        1.0 / (1.0 + h * drag[0] * im),
        1.0 / (1.0 + h * drag[1] * ii),
    )
}
