//! Save and restore of the grain solver for checkpoints, bit for bit.
//!
//! Saved: the [`DemState`] (grains with their contact resultants and external slots, walls,
//! pair and wall shear histories, clock), and the neighbour-list state that decides future
//! round-off: the positions at the last build (they set the rebuild schedule, and positions
//! are wrapped only at a rebuild), the per-pair image shifts, the build count, whether the
//! stored forces are current (the next step's first half kick uses them), and the last
//! force evaluation's per-pair and per-wall results (read by the contact measurements).
//! Everything else (inverse masses, slot stream, transposed index, cell list) is derived
//! again from these, exactly as a rebuild derives it; no rebuild is forced at load, since
//! it would wrap positions and change the schedule.
//!
//! Parameters and the box are not state: the solver a checkpoint is loaded into is built
//! from the same configuration, and the checkpoint is refused when they differ.

use quicksand_report::codec::{CodecError, Decoder, Encoder};

use super::{Dem, DemState, PairOut};
use crate::neighbor::{self, PairHistory};
use crate::particles::Particles;
use crate::wall::Wall;

const TAG: &str = "quicksand-dem/Dem/2";

impl Dem {
    /// Appends the solver's state to `enc`.
    pub fn save_state(&self, enc: &mut Encoder) {
        enc.put_tag(TAG);
        enc.put_str(&format!("{:?}", self.params));
        enc.put_str(&format!("{:?}", self.domain));
        enc.put_f64(self.nb.skin);
        let s = &self.state;
        let p = &s.particles;
        enc.put_u64s(&p.id);
        for v in [&p.x, &p.v, &p.w, &p.force, &p.torque, &p.f_ext, &p.t_ext] {
            enc.put_vec3s(v);
        }
        for v in [&p.radius, &p.density, &p.mass, &p.inertia] {
            enc.put_f64s(v);
        }
        enc.put_f64s(&p.drag.iter().flatten().copied().collect::<Vec<f64>>());
        enc.put_f64s(
            &p.virtual_mass
                .iter()
                .flatten()
                .copied()
                .collect::<Vec<f64>>(),
        );
        enc.put_usize(s.walls.len());
        for w in &s.walls {
            enc.put_vec3(w.point);
            enc.put_vec3(w.normal);
            enc.put_vec3(w.velocity);
        }
        enc.put_u32s(&s.pairs.start);
        enc.put_u32s(&s.pairs.j);
        enc.put_vec3s(&s.pairs.shear);
        enc.put_vec3s(&s.wall_shear);
        enc.put_f64(s.time_s);
        enc.put_u64(s.step);
        enc.put_vec3s(&self.nb.x_build);
        enc.put_bytes(&self.nb.img);
        enc.put_u64(self.nb.builds);
        enc.put_bool(self.forces_valid);
        enc.put_usize(self.pair_out.len());
        for o in &self.pair_out {
            enc.put_vec3(o.f);
            enc.put_vec3(o.tj);
            enc.put_f64(o.half_overlap);
        }
        enc.put_vec3s(&self.wall_force);
    }

    /// Replaces the solver's state with the one `dec` holds (written by [`Self::save_state`]
    /// with the same parameters and box; the number of grains may differ from this solver's).
    /// On error nothing is changed.
    pub fn load_state(&mut self, dec: &mut Decoder) -> Result<(), CodecError> {
        dec.expect_tag(TAG)?;
        CodecError::check_eq(
            "grain parameters",
            dec.get_str()?,
            format!("{:?}", self.params).as_str(),
        )?;
        CodecError::check_eq(
            "grain box",
            dec.get_str()?,
            format!("{:?}", self.domain).as_str(),
        )?;
        let skin = dec.get_f64()?;
        let id = dec.get_u64s()?;
        let mut vec3 = Vec::with_capacity(7);
        for _ in 0..7 {
            vec3.push(dec.get_vec3s()?);
        }
        let mut scal = Vec::with_capacity(4);
        for _ in 0..4 {
            scal.push(dec.get_f64s()?);
        }
        let drag = dec.get_f64s()?;
        let virtual_mass = dec.get_f64s()?;
        let n = id.len();
        if vec3.iter().any(|v| v.len() != n)
            || scal.iter().any(|v| v.len() != n)
            || drag.len() != 2 * n
            || virtual_mass.len() != 2 * n
        {
            return Err(CodecError::invalid(
                "grains",
                format!("arrays of unequal length (ids: {n})"),
            ));
        }
        let mut vec3 = vec3.into_iter();
        let mut scal = scal.into_iter();
        let mut next3 = || vec3.next().unwrap_or_default();
        let mut next1 = || scal.next().unwrap_or_default();
        let particles = Particles {
            id,
            x: next3(),
            v: next3(),
            w: next3(),
            force: next3(),
            torque: next3(),
            f_ext: next3(),
            t_ext: next3(),
            radius: next1(),
            density: next1(),
            mass: next1(),
            inertia: next1(),
            drag: drag.chunks_exact(2).map(|d| [d[0], d[1]]).collect(),
            virtual_mass: virtual_mass.chunks_exact(2).map(|d| [d[0], d[1]]).collect(),
        };
        let nw = dec.get_len("walls", 72)?;
        let mut walls = Vec::with_capacity(nw);
        for _ in 0..nw {
            walls.push(Wall {
                point: dec.get_vec3()?,
                normal: dec.get_vec3()?,
                velocity: dec.get_vec3()?,
            });
        }
        let stride = nw.max(1);
        let pairs = PairHistory {
            start: dec.get_u32s()?,
            j: dec.get_u32s()?,
            shear: dec.get_vec3s()?,
        };
        check_pairs(&pairs, n)?;
        let wall_shear = dec.get_vec3s()?;
        CodecError::check_eq("wall history count", wall_shear.len(), n * stride)?;
        let time_s = dec.get_f64()?;
        let step = dec.get_u64()?;
        let x_build = dec.get_vec3s()?;
        if !(x_build.is_empty() || x_build.len() == n) {
            return Err(CodecError::invalid(
                "build positions",
                format!("{} for {n} grains", x_build.len()),
            ));
        }
        let img = dec.get_bytes()?.to_vec();
        CodecError::check_eq("pair image count", img.len(), pairs.j.len())?;
        if let Some(&b) = img.iter().find(|&&b| b >= 27) {
            return Err(CodecError::invalid("pair image", format!("{b} (0..27)")));
        }
        let builds = dec.get_u64()?;
        let forces_valid = dec.get_bool()?;
        let no = dec.get_len("pair results", 56)?;
        let mut pair_out = Vec::with_capacity(no);
        for _ in 0..no {
            pair_out.push(PairOut {
                f: dec.get_vec3()?,
                tj: dec.get_vec3()?,
                half_overlap: dec.get_f64()?,
            });
        }
        CodecError::check_eq("pair result count", pair_out.len(), pairs.j.len())?;
        let wall_force = dec.get_vec3s()?;
        CodecError::check_eq("wall force count", wall_force.len(), n * stride)?;

        // Validation and the derived constants, as at construction (its neighbour build
        // is discarded below: the saved list and schedule are restored instead).
        let mut dem = Dem::new(
            particles.clone(),
            walls.clone(),
            self.domain,
            self.params.clone(),
        )
        .map_err(|e| CodecError::invalid("grain state", e))?;
        if dem.nb.skin.to_bits() != skin.to_bits() {
            return Err(CodecError::incompatible(
                "Verlet skin (m)",
                skin,
                dem.nb.skin,
            ));
        }
        dem.state = DemState {
            particles,
            walls,
            pairs,
            wall_shear,
            time_s,
            step,
        };
        dem.nb.img = img;
        neighbor::index_slots(&dem.state.pairs, &mut dem.nb, &dem.state.particles.mass);
        dem.nb.x_build = x_build;
        dem.nb.builds = builds;
        dem.pair_out = pair_out;
        dem.wall_force = wall_force;
        dem.forces_valid = forces_valid;
        *self = dem;
        Ok(())
    }
}

/// The pair list's CSR shape: starts from 0, never decreasing, ending at the pair count;
/// partners above their owner and below `n`, ascending per owner.
fn check_pairs(p: &PairHistory, n: usize) -> Result<(), CodecError> {
    let bad = |d: String| Err(CodecError::invalid("pair list", d));
    if p.start.len() != n + 1 {
        return bad(format!("{} starts for {n} grains", p.start.len()));
    }
    if p.start[0] != 0 || p.start[n] as usize != p.j.len() || p.shear.len() != p.j.len() {
        return bad(format!(
            "starts {}..{} for {} partners and {} histories",
            p.start[0],
            p.start[n],
            p.j.len(),
            p.shear.len()
        ));
    }
    for i in 0..n {
        let (a, b) = (p.start[i] as usize, p.start[i + 1] as usize);
        if a > b || b > p.j.len() {
            return bad(format!("start of grain {} decreases or overruns", i + 1));
        }
        let js = &p.j[a..b];
        if js.iter().any(|&j| j as usize <= i || j as usize >= n)
            || js.windows(2).any(|w| w[0] > w[1])
        {
            return bad(format!("partners of grain {i} out of order or range"));
        }
    }
    Ok(())
}
