//! The grain solver: state, validated parameters and scratch, and the step, written once:
//! half kick + drift (with the rebuild check) → walls advance → neighbour rebuild if needed →
//! pair forces (in parallel by owner grain i: i's share summed in slot order, the partner's
//! share stored per pair) → per-grain reduction of the partners' shares in a fixed order,
//! wall contacts, and the second half kick, in one pass.
//! No atomics, no allocation in a step without a rebuild; results are bit-identical for any
//! thread count (each sum runs in the same order whatever the split).

use std::time::Instant;

use rayon::prelude::*;

use crate::contact::{cross, dot, ContactLaw, ContactModel, Kinematics};
use crate::domain::Domain;
use crate::error::DemError;
use crate::integrate::{self, Inverse};
use crate::neighbor::{self, NeighborScratch, PairHistory};
use crate::params::{DemParams, TimeStepCheck};
use crate::particles::Particles;
use crate::wall::Wall;

mod checkpoint;

/// Everything a checkpoint saves.
#[derive(Debug, Clone, PartialEq)]
pub struct DemState {
    /// The grains.
    pub particles: Particles,
    /// The walls (position advanced by their velocity).
    pub walls: Vec<Wall>,
    /// Grain–grain shear histories.
    pub(crate) pairs: PairHistory,
    /// Grain–wall shear histories, `stride` per grain (stride = max(walls, 1)).
    pub(crate) wall_shear: Vec<[f64; 3]>,
    /// Simulated time, s.
    pub time_s: f64,
    /// Steps taken.
    pub step: u64,
}

impl DemState {
    /// Grain–grain shear histories (i, j, shear force on i in N), i < j, in the
    /// deterministic storage order (by i, then j); pairs in the neighbour list that are not
    /// touching carry zero.
    pub fn pair_histories(&self) -> impl Iterator<Item = (usize, usize, [f64; 3])> + '_ {
        (0..self.particles.len()).flat_map(move |i| {
            let (a, b) = (
                self.pairs.start[i] as usize,
                self.pairs.start[i + 1] as usize,
            );
            (a..b).map(move |s| (i, self.pairs.j[s] as usize, self.pairs.shear[s]))
        })
    }

    /// Grain–wall shear history of grain i against wall k, N.
    pub fn wall_history(&self, i: usize, k: usize) -> Option<[f64; 3]> {
        if k >= self.walls.len() || i >= self.particles.len() {
            return None;
        }
        let stride = self.walls.len().max(1);
        Some(self.wall_shear[i * stride + k])
    }
}

/// The partner's share of a pair force: the force on i (j gets its negative), j's torque
/// l_j (n × F), and half the overlap (all zero when the pair is not touching; the lever
/// arms are r − δ/2).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PairOut {
    pub f: [f64; 3],
    pub tj: [f64; 3],
    pub half_overlap: f64,
}

impl PairOut {
    /// Touching pairs have a positive overlap.
    #[inline(always)]
    pub fn touching(&self) -> bool {
        self.half_overlap > 0.0
    }
}

/// Which velocity updates follow the force evaluation in the same pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kick {
    /// None (initial force evaluation).
    None,
    /// The second half kick of the step.
    Half,
    /// The second half kick, then the next step's first half kick and drift.
    HalfThenNext,
}

/// The other side of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Other {
    /// Grain index j.
    Grain(usize),
    /// Wall index k.
    Wall(usize),
}

/// One active contact, for measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    /// Grain index i.
    pub i: usize,
    /// Grain j (> i) or a wall.
    pub other: Other,
    /// Force on i, N (the force on j is its negative).
    pub force_on_i: [f64; 3],
    /// Unit normal from i towards j (or the wall).
    pub normal: [f64; 3],
    /// Distance from i's centre to the contact point, m.
    pub lever_i: f64,
    /// Distance from j's centre to the contact point, m (0 for a wall).
    pub lever_j: f64,
    /// Overlap, m.
    pub overlap: f64,
}

/// Wall-clock seconds spent in each stage of the step, accumulated since construction.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Kicks and drift.
    pub integrate_s: f64,
    /// Displacement checks and neighbour-list rebuilds.
    pub neighbor_s: f64,
    /// Grain–grain pair forces.
    pub pairs_s: f64,
    /// Per-grain reduction and wall contacts.
    pub reduce_s: f64,
}

/// The grain solver.
#[derive(Debug, Clone)]
pub struct Dem {
    times: StageTimes,
    state: DemState,
    params: DemParams,
    model: ContactModel,
    domain: Domain,
    dt_check: TimeStepCheck,
    inv: Inverse,
    nb: NeighborScratch,
    pair_out: Vec<PairOut>,
    wall_force: Vec<[f64; 3]>,
    wall_stride: usize,
    forces_valid: bool,
}

/// The external force, torque and drag slots of every grain, for bulk writes.
pub type ExternalSlots<'a> = (&'a mut [[f64; 3]], &'a mut [[f64; 3]], &'a mut [[f64; 2]]);

impl Dem {
    /// Validates everything and builds the neighbour list. Fails on bad parameters, a time
    /// step above the critical one, or a periodic box too small for the grains.
    pub fn new(
        particles: Particles,
        walls: Vec<Wall>,
        domain: Domain,
        params: DemParams,
    ) -> Result<Self, DemError> {
        params.validate()?;
        let model = ContactModel::linear(&params.contact)?;
        let n = particles.len();
        let dt_check = if n > 0 {
            params.check_time_step(particles.min_mass())?
        } else {
            TimeStepCheck {
                critical_s: f64::INFINITY,
                ratio: 0.0,
                warn: false,
            }
        };
        let rmax = particles.max_radius();
        let skin = params
            .skin_m
            .unwrap_or(if rmax > 0.0 { 0.4 * rmax } else { 1e-3 });
        for d in 0..3 {
            if domain.periodic[d] {
                let needed = 2.0 * (2.0 * rmax + skin);
                let l = domain.length(d);
                if !(l.is_finite() && l >= needed) {
                    return Err(DemError::DomainTooSmall {
                        axis: ['x', 'y', 'z'][d],
                        length: l,
                        needed,
                    });
                }
            }
        }
        let rho_f = params.buoyancy_fluid_density_kg_m3;
        let mut inv = Inverse::default();
        for i in 0..n {
            if rho_f >= particles.density[i] {
                return Err(DemError::OutOfRange {
                    name: "buoyancy_fluid_density_kg_m3",
                    value: rho_f,
                    allowed: "below the grain density ρ_s (grains would float)",
                });
            }
            inv.push(&particles, i, rho_f);
        }
        let wall_stride = walls.len().max(1);
        let state = DemState {
            particles,
            walls,
            pairs: PairHistory::empty(n),
            wall_shear: vec![[0.0; 3]; n * wall_stride],
            time_s: 0.0,
            step: 0,
        };
        let mut dem = Self {
            times: StageTimes::default(),
            state,
            params,
            model,
            domain,
            dt_check,
            inv,
            nb: NeighborScratch {
                skin,
                ..Default::default()
            },
            pair_out: Vec::new(),
            wall_force: vec![[0.0; 3]; n * wall_stride],
            wall_stride,
            forces_valid: false,
        };
        dem.rebuild()?;
        Ok(dem)
    }

    /// The parameters in use.
    pub fn params(&self) -> &DemParams {
        &self.params
    }

    /// The box.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// Time step δt, s.
    pub fn dt(&self) -> f64 {
        self.params.dt_s
    }

    /// The critical-step check made at construction (`warn` above 0.2 of it).
    pub fn time_step_check(&self) -> TimeStepCheck {
        self.dt_check
    }

    /// Verlet skin, m.
    pub fn skin(&self) -> f64 {
        self.nb.skin
    }

    /// Number of neighbour-list builds so far.
    pub fn rebuilds(&self) -> u64 {
        self.nb.builds
    }

    /// Read access to the state.
    pub fn state(&self) -> &DemState {
        &self.state
    }

    /// Write access to the state (positions, velocities, walls). Forces and the neighbour
    /// list are refreshed at the next step; histories are kept.
    pub fn state_mut(&mut self) -> &mut DemState {
        self.forces_valid = false;
        self.nb.x_build.clear();
        &mut self.state
    }

    /// The grains.
    pub fn particles(&self) -> &Particles {
        &self.state.particles
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.state.particles.len()
    }

    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.state.particles.is_empty()
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.state.time_s
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.state.walls
    }

    /// Sets wall k's velocity (m/s), e.g. the base motion along x.
    pub fn set_wall_velocity(&mut self, k: usize, v: [f64; 3]) -> Result<(), DemError> {
        let len = self.state.walls.len();
        let w = self.state.walls.get_mut(k).ok_or(DemError::BadIndex {
            what: "wall",
            index: k,
            len,
        })?;
        w.velocity = v;
        Ok(())
    }

    /// Sets the external force (N) and torque (N·m) on grain i, held until changed.
    pub fn set_external(&mut self, i: usize, f: [f64; 3], t: [f64; 3]) -> Result<(), DemError> {
        let len = self.len();
        if i >= len {
            return Err(DemError::BadIndex {
                what: "grain",
                index: i,
                len,
            });
        }
        self.state.particles.f_ext[i] = f;
        self.state.particles.t_ext[i] = t;
        Ok(())
    }

    /// The external force and torque slots, for bulk writes by the coupling.
    pub fn external_mut(&mut self) -> (&mut [[f64; 3]], &mut [[f64; 3]]) {
        let p = &mut self.state.particles;
        (&mut p.f_ext, &mut p.t_ext)
    }

    /// Sets the virtual mass and inertia of every grain ([`Particles::virtual_mass`]),
    /// kg and kg·m², each finite and ≥ 0.
    pub fn set_virtual_mass(&mut self, mv: &[[f64; 2]]) -> Result<(), DemError> {
        let n = self.len();
        if mv.len() != n {
            return Err(DemError::BadIndex {
                what: "virtual mass (one per grain)",
                index: mv.len(),
                len: n,
            });
        }
        for m in mv.iter().flatten() {
            if !(m.is_finite() && *m >= 0.0) {
                return Err(DemError::OutOfRange {
                    name: "virtual mass",
                    value: *m,
                    allowed: "finite and ≥ 0",
                });
            }
        }
        self.state.particles.virtual_mass.copy_from_slice(mv);
        let rho_f = self.params.buoyancy_fluid_density_kg_m3;
        let mut inv = Inverse::default();
        for i in 0..n {
            inv.push(&self.state.particles, i, rho_f);
        }
        self.inv = inv;
        Ok(())
    }

    /// The external slots with their implicit linear drag ([`Particles::drag`]).
    pub fn external_with_drag_mut(&mut self) -> ExternalSlots<'_> {
        let p = &mut self.state.particles;
        (&mut p.f_ext, &mut p.t_ext, &mut p.drag)
    }

    /// Zeroes the external forces and torques.
    pub fn clear_external(&mut self) {
        let p = &mut self.state.particles;
        p.f_ext.iter_mut().for_each(|f| *f = [0.0; 3]);
        p.t_ext.iter_mut().for_each(|f| *f = [0.0; 3]);
        p.drag.iter_mut().for_each(|d| *d = [0.0; 2]);
    }

    /// Advances `n` steps with the external forces held constant. Bit-identical to `n`
    /// calls of [`Dem::step`]; the second half kick of one step, the first of the next and
    /// its drift share one pass over the grains.
    pub fn step_n(&mut self, n: usize) -> Result<(), DemError> {
        if n == 0 {
            return Ok(());
        }
        let dt = self.params.dt_s;
        let mut d2 = self.begin_step()?;
        for k in 0..n {
            let t1 = Instant::now();
            // A non-finite grain shows as an infinite displacement and stops at the rebuild.
            if d2 > 0.25 * self.nb.skin * self.nb.skin {
                self.rebuild()?;
            }
            self.times.neighbor_s += t1.elapsed().as_secs_f64();
            let last = k + 1 == n;
            d2 = self.compute_forces(true, if last { Kick::Half } else { Kick::HalfThenNext });
            self.state.step += 1;
            self.state.time_s = self.state.step as f64 * dt;
            if !last {
                for w in &mut self.state.walls {
                    w.advance(dt);
                }
            }
        }
        Ok(())
    }

    /// One velocity-Verlet step.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.step_n(1)
    }

    /// Forces if stale, then the first half kick and drift, and the walls' advance; returns
    /// the largest squared displacement since the last neighbour build.
    fn begin_step(&mut self) -> Result<f64, DemError> {
        let dt = self.params.dt_s;
        let g = self.params.gravity_m_s2;
        if !self.forces_valid {
            if neighbor::needs_rebuild(&self.nb, &self.state.particles.x) {
                self.rebuild()?;
            }
            self.compute_forces(false, Kick::None);
        }
        let t0 = Instant::now();
        let d2 = integrate::kick_drift(
            &mut self.state.particles,
            &self.inv,
            g,
            dt,
            &self.nb.x_build,
        );
        for w in &mut self.state.walls {
            w.advance(dt);
        }
        self.times.integrate_s += t0.elapsed().as_secs_f64();
        Ok(d2)
    }

    fn rebuild(&mut self) -> Result<(), DemError> {
        let p = &self.state.particles;
        for i in 0..p.len() {
            let ok = p.x[i].iter().chain(p.v[i].iter()).all(|c| c.is_finite());
            if !ok {
                return Err(DemError::NonFinite {
                    id: p.id[i],
                    step: self.state.step,
                });
            }
        }
        let p = &mut self.state.particles;
        neighbor::rebuild(
            &mut self.state.pairs,
            &mut self.nb,
            &mut p.x,
            &p.radius,
            &p.mass,
            &self.domain,
        );
        // Slots are renumbered: no stale per-slot result may survive.
        self.pair_out.clear();
        self.pair_out
            .resize(self.state.pairs.len(), PairOut::default());
        Ok(())
    }

    /// Contact forces and torques at the current positions (half-step velocities).
    /// With `kick`, the second half kick follows the reduction in the same pass.
    /// Returns the largest squared displacement since the last build when `kick` is
    /// [`Kick::HalfThenNext`] (0 otherwise).
    fn compute_forces(&mut self, update: bool, kick: Kick) -> f64 {
        let d2 = match self.model {
            ContactModel::Linear(law) => self.compute_forces_with(&law, update, kick),
        };
        self.forces_valid = true;
        d2
    }

    /// Time spent per stage so far.
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }

    fn compute_forces_with<L: ContactLaw>(&mut self, law: &L, update: bool, kick: Kick) -> f64 {
        let t0 = Instant::now();
        let shifts = neighbor::shift_table(&self.domain);
        let dt = self.params.dt_s;
        let st = &mut self.state;
        let p = &mut st.particles;
        let nb = &self.nb;
        // 1. Pairs, in parallel by owner grain: owner's share into force/torque, partner's
        //    share into the pair array.
        let n_grains = p.len();
        {
            let ctx = PairCtx {
                law,
                x: &p.x,
                v: &p.v,
                w: &p.w,
                r: &p.radius,
                start: &st.pairs.start,
                slots: &nb.slots,
                shifts,
                dt,
                update,
            };
            pair_pass(
                &ctx,
                0,
                n_grains,
                &mut st.pairs.shear,
                &mut self.pair_out,
                &mut p.force,
                &mut p.torque,
            );
        }
        let (r, m) = (&p.radius, &p.mass);
        let xb = &nb.x_build;
        let t1 = Instant::now();
        // 2. Per-grain reduction in slot order, plus the walls, plus the half kick.
        let out = &self.pair_out;
        let walls = &st.walls;
        let nw = walls.len();
        let stride = self.wall_stride;
        let inv = &self.inv;
        let (fe, te, dg) = (&p.f_ext, &p.t_ext, &p.drag);
        let gvec = self.params.gravity_m_s2;
        let h = 0.5 * dt;
        const CH: usize = 256;
        let d2max = p
            .force
            .par_chunks_mut(CH)
            .zip(p.torque.par_chunks_mut(CH))
            .zip(p.v.par_chunks_mut(CH))
            .zip(p.w.par_chunks_mut(CH))
            .zip(p.x.par_chunks_mut(CH))
            .zip(st.wall_shear.par_chunks_mut(CH * stride))
            .zip(self.wall_force.par_chunks_mut(CH * stride))
            .enumerate()
            .map(|(c, ((((((fs, ts), vs), ws), xc), wshs), wfs))| {
                let len = fs.len();
                let rg = c * CH..c * CH + len;
                let (rc, mc) = (&r[rg.clone()], &m[rg.clone()]);
                let xc = &mut xc[..len];
                let xbc = if kick == Kick::HalfThenNext {
                    &xb[rg.clone()]
                } else {
                    &xb[..0]
                };
                let mut worst: f64 = 0.0;
                let (fec, tec, dgc) = (&fe[rg.clone()], &te[rg.clone()], &dg[rg.clone()]);
                let (imc, iic, wfc) = (
                    &inv.inv_mass[rg.clone()],
                    &inv.inv_inertia[rg.clone()],
                    &inv.weight_factor[rg.clone()],
                );
                let tsl = &nb.tstart[rg.start..rg.end + 1];
                let (ts, vs, ws) = (&mut ts[..len], &mut vs[..len], &mut ws[..len]);
                for q in 0..len {
                    let (f, t, vi, wi) = (&mut fs[q], &mut ts[q], &mut vs[q], &mut ws[q]);
                    let wsh = &mut wshs[q * stride..(q + 1) * stride];
                    let wf = &mut wfs[q * stride..(q + 1) * stride];
                    let mut fa = *f;
                    let mut ta = *t;
                    let ri = rc[q];
                    for &s in &nb.tslot[tsl[q] as usize..tsl[q + 1] as usize] {
                        let o = &out[s as usize];
                        for d in 0..3 {
                            fa[d] -= o.f[d];
                            ta[d] += o.tj[d];
                        }
                    }
                    for k in 0..nw {
                        let wall = &walls[k];
                        let dist = wall.distance(xc[q]);
                        if dist >= ri {
                            wsh[k] = [0.0; 3];
                            wf[k] = [0.0; 3];
                            continue;
                        }
                        let n = [-wall.normal[0], -wall.normal[1], -wall.normal[2]];
                        let l = dist;
                        let wn = cross([l * wi[0], l * wi[1], l * wi[2]], n);
                        let v_rel = [
                            vi[0] + wn[0] - wall.velocity[0],
                            vi[1] + wn[1] - wall.velocity[1],
                            vi[2] + wn[2] - wall.velocity[2],
                        ];
                        let kin = Kinematics {
                            n,
                            overlap: ri - dist,
                            v_rel,
                            sqrt_meff: mc[q].sqrt(),
                        };
                        let fw = law.force(&kin, &mut wsh[k], dt, update);
                        let g = cross(n, fw);
                        for d in 0..3 {
                            fa[d] += fw[d];
                            ta[d] += l * g[d];
                        }
                        wf[k] = fw;
                    }
                    *f = fa;
                    *t = ta;
                    if kick != Kick::None {
                        integrate::kick_one(
                            vi, wi, fa, ta, fec[q], tec[q], dgc[q], imc[q], iic[q], wfc[q], gvec, h,
                        );
                    }
                    if kick == Kick::HalfThenNext {
                        // The next step's half kick (same forces) and drift, and the
                        // rebuild check, without another pass over the grains.
                        integrate::kick_one(
                            vi, wi, fa, ta, fec[q], tec[q], dgc[q], imc[q], iic[q], wfc[q], gvec, h,
                        );
                        let mut d2 = 0.0;
                        for d in 0..3 {
                            xc[q][d] += dt * vi[d];
                            let e = xc[q][d] - xbc[q][d];
                            d2 += e * e;
                        }
                        worst = if d2.is_nan() {
                            f64::INFINITY
                        } else {
                            worst.max(d2)
                        };
                    }
                }
                worst
            })
            .reduce(|| 0.0, f64::max);
        self.times.pairs_s += (t1 - t0).as_secs_f64();
        self.times.reduce_s += t1.elapsed().as_secs_f64();
        d2max
    }

    /// Every active contact (grain–grain and grain–wall) of the last force evaluation.
    pub fn contacts(&self) -> Vec<ContactRecord> {
        let p = &self.state.particles;
        let mut v = Vec::new();
        for (s, o) in self.pair_out.iter().enumerate() {
            if !o.touching() {
                continue;
            }
            let i = self.nb.pi[s] as usize;
            let j = self.state.pairs.j[s] as usize;
            let sh = neighbor::shift_table(&self.domain)[self.nb.img[s] as usize];
            let d = [
                p.x[j][0] + sh[0] - p.x[i][0],
                p.x[j][1] + sh[1] - p.x[i][1],
                p.x[j][2] + sh[2] - p.x[i][2],
            ];
            let dist = dot(d, d).sqrt();
            v.push(ContactRecord {
                i,
                other: Other::Grain(j),
                force_on_i: o.f,
                normal: [d[0] / dist, d[1] / dist, d[2] / dist],
                lever_i: p.radius[i] - o.half_overlap,
                lever_j: p.radius[j] - o.half_overlap,
                overlap: p.radius[i] + p.radius[j] - dist,
            });
        }
        for i in 0..p.len() {
            for (k, wall) in self.state.walls.iter().enumerate() {
                let dist = wall.distance(p.x[i]);
                if dist < p.radius[i] && self.forces_valid {
                    v.push(ContactRecord {
                        i,
                        other: Other::Wall(k),
                        force_on_i: self.wall_force[i * self.wall_stride + k],
                        normal: [-wall.normal[0], -wall.normal[1], -wall.normal[2]],
                        lever_i: dist,
                        lever_j: 0.0,
                        overlap: p.radius[i] - dist,
                    });
                }
            }
        }
        v
    }

    /// Contacts per grain (grain–grain, plus grain–wall when `with_walls`).
    pub fn contact_counts(&self, with_walls: bool) -> Vec<u32> {
        let mut c = vec![0u32; self.len()];
        for r in self.contacts() {
            match r.other {
                Other::Grain(j) => {
                    c[r.i] += 1;
                    c[j] += 1;
                }
                Other::Wall(_) => {
                    if with_walls {
                        c[r.i] += 1
                    }
                }
            }
        }
        c
    }

    /// Total translational + rotational kinetic energy, J (summed in fixed-size chunks, so
    /// the value does not depend on the thread count).
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.state.particles;
        let parts: Vec<f64> = (0..p.len().div_ceil(4096))
            .into_par_iter()
            .map(|c| {
                let mut e = 0.0;
                for i in c * 4096..((c + 1) * 4096).min(p.len()) {
                    e += 0.5 * p.mass[i] * dot(p.v[i], p.v[i])
                        + 0.5 * p.inertia[i] * dot(p.w[i], p.w[i]);
                }
                e
            })
            .collect();
        parts.iter().sum()
    }

    /// Elastic energy stored in the contacts (normal and shear springs), J.
    pub fn elastic_energy(&self) -> f64 {
        let ContactModel::Linear(law) = self.model;
        let mut e = 0.0;
        for rec in self.contacts() {
            let shear = match rec.other {
                Other::Grain(j) => self.pair_shear(rec.i, j).unwrap_or([0.0; 3]),
                Other::Wall(k) => self.state.wall_shear[rec.i * self.wall_stride + k],
            };
            e += law.energy(rec.overlap, &shear);
        }
        e
    }

    /// Gravitational potential energy of the (buoyant) weights, J, relative to z = 0.
    pub fn gravity_energy(&self) -> f64 {
        let p = &self.state.particles;
        let g = self.params.gravity_m_s2;
        (0..p.len())
            .map(|i| -p.mass[i] * self.inv.weight_factor[i] * dot(g, p.x[i]))
            .sum()
    }

    /// Shear history of the pair (i, j), if listed.
    pub fn pair_shear(&self, i: usize, j: usize) -> Option<[f64; 3]> {
        let (i, j) = if i < j { (i, j) } else { (j, i) };
        let a = *self.state.pairs.start.get(i)? as usize;
        let b = *self.state.pairs.start.get(i + 1)? as usize;
        let k = self.state.pairs.j[a..b]
            .iter()
            .position(|&q| q as usize == j)?;
        Some(self.state.pairs.shear[a + k])
    }
}

/// Read-only inputs of the pair pass.
struct PairCtx<'a, L> {
    law: &'a L,
    x: &'a [[f64; 3]],
    v: &'a [[f64; 3]],
    w: &'a [[f64; 3]],
    r: &'a [f64],
    start: &'a [u32],
    slots: &'a [neighbor::Slot],
    shifts: [[f64; 3]; 27],
    dt: f64,
    update: bool,
}

/// Grains per leaf of the pair pass's recursive split.
const PAIR_LEAF: usize = 128;

/// Pair forces of the grains i0..i1 (their slots are `shear`/`out`, their partial resultants
/// `f`/`t`): the owner's share is summed in slot order into `f`/`t`; the partner's share is
/// stored in `out` for the reduction. Split recursively with rayon::join on slot boundaries,
/// so every slice is disjoint and no atomics are needed; the sums do not depend on the split.
fn pair_pass<L: ContactLaw>(
    c: &PairCtx<'_, L>,
    i0: usize,
    i1: usize,
    shear: &mut [[f64; 3]],
    out: &mut [PairOut],
    f: &mut [[f64; 3]],
    t: &mut [[f64; 3]],
) {
    if i1 - i0 > PAIR_LEAF {
        let mid = (i0 + i1) / 2;
        let cut = (c.start[mid] - c.start[i0]) as usize;
        let (sa, sb) = shear.split_at_mut(cut);
        let (oa, ob) = out.split_at_mut(cut);
        let (fa, fb) = f.split_at_mut(mid - i0);
        let (ta, tb) = t.split_at_mut(mid - i0);
        rayon::join(
            || pair_pass(c, i0, mid, sa, oa, fa, ta),
            || pair_pass(c, mid, i1, sb, ob, fb, tb),
        );
        return;
    }
    let (x, v, w, r) = (c.x, c.v, c.w, c.r);
    let base = c.start[i0] as usize;
    for i in i0..i1 {
        let mut fa = [0.0; 3];
        let mut ta = [0.0; 3];
        let (a, b) = (c.start[i] as usize - base, c.start[i + 1] as usize - base);
        for k in a..b {
            let slot = c.slots[base + k];
            let j = slot.j as usize;
            let sh = c.shifts[slot.img as usize];
            let d = [
                x[j][0] + sh[0] - x[i][0],
                x[j][1] + sh[1] - x[i][1],
                x[j][2] + sh[2] - x[i][2],
            ];
            let d2 = dot(d, d);
            let rs = r[i] + r[j];
            if d2 >= rs * rs {
                // Not touching: no history, no force (tested on the data itself, since a
                // rebuild renumbers slots and carries histories over).
                if shear[k] != [0.0; 3] || out[k].half_overlap != 0.0 {
                    shear[k] = [0.0; 3];
                    out[k] = PairOut::default();
                }
                continue;
            }
            let dist = d2.sqrt();
            let inv = 1.0 / dist;
            let n = [d[0] * inv, d[1] * inv, d[2] * inv];
            let overlap = rs - dist;
            let ho = 0.5 * overlap;
            let li = r[i] - ho;
            let lj = r[j] - ho;
            let wsum = [
                li * w[i][0] + lj * w[j][0],
                li * w[i][1] + lj * w[j][1],
                li * w[i][2] + lj * w[j][2],
            ];
            let wn = cross(wsum, n);
            let v_rel = [
                v[i][0] - v[j][0] + wn[0],
                v[i][1] - v[j][1] + wn[1],
                v[i][2] - v[j][2] + wn[2],
            ];
            let kin = Kinematics {
                n,
                overlap,
                v_rel,
                sqrt_meff: slot.sqrt_meff,
            };
            let fo = c.law.force(&kin, &mut shear[k], c.dt, c.update);
            let g = cross(n, fo);
            for q in 0..3 {
                fa[q] += fo[q];
                ta[q] += li * g[q];
            }
            out[k] = PairOut {
                f: fo,
                tj: [lj * g[0], lj * g[1], lj * g[2]],
                half_overlap: ho,
            };
        }
        f[i - i0] = fa;
        t[i - i0] = ta;
    }
}
