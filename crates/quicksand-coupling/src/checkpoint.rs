//! Save and restore of a whole [`CoupledSystem`] for checkpoints, bit for bit: the fluid's
//! and the grains' own state (each saved by its solver), and the coupling's — the step
//! count, the grains as the fluid last saw them, the ownership map's per-grain owned node lists (which nodes
//! the next mapping may release), the forces and
//! torques of the last LBM step (the DEM external slots, saved with the grains, hold them
//! in model units) and the mass ledger.
//!
//! A checkpoint is loaded into a system built from the same configuration (same units,
//! frame, fluid gravity, coupling, fluid and grain parameters; the grains themselves may be
//! any, e.g. none: they are replaced). Every mismatch is refused with both values named.
//!
//! ```text
//! let mut enc = Encoder::new();
//! system.save_state(&mut enc);          // then the runner's own fields
//! ...
//! let mut dec = Decoder::new(&payload);
//! fresh.load_state(&mut dec)?;          // then the runner's own fields, then dec.finish()
//! ```

use quicksand_lbm::{Lattice, Real};
use quicksand_report::codec::{CodecError, Decoder, Encoder};

use crate::coupling::{GrainForce, GrainLu, MassLedger};
use crate::step::CoupledSystem;

const TAG: &str = "quicksand-coupling/CoupledSystem/3";

fn put_forces(enc: &mut Encoder, v: &[GrainForce]) {
    enc.put_usize(v.len());
    for f in v {
        enc.put_vec3(f.force);
        enc.put_vec3(f.torque);
    }
}

fn get_forces(dec: &mut Decoder, n: usize) -> Result<Vec<GrainForce>, CodecError> {
    let len = dec.get_len("grain forces", 48)?;
    CodecError::check_eq("grain force count", len, n)?;
    (0..len)
        .map(|_| {
            Ok(GrainForce {
                force: dec.get_vec3()?,
                torque: dec.get_vec3()?,
            })
        })
        .collect()
}

impl<L: Lattice, T: Real> CoupledSystem<L, T> {
    /// The configuration a checkpoint must match (exact `Debug` forms).
    fn config_fingerprint(&self) -> String {
        format!(
            "units {:?}; frame {:?}; gravity {:?}; coupling {:?}; n_sub {}",
            self.units(),
            self.frame(),
            self.gravity(),
            self.coupling.params,
            self.n_sub()
        )
    }

    /// Appends the whole system's state to `enc`: coupling, fluid, grains.
    pub fn save_state(&self, enc: &mut Encoder) {
        enc.put_tag(TAG);
        enc.put_str(&self.config_fingerprint());
        enc.put_u64(self.steps);
        enc.put_usize(self.grains.len());
        for g in &self.grains {
            enc.put_vec3(g.center);
            enc.put_f64(g.radius);
            enc.put_vec3(g.velocity);
            enc.put_vec3(g.omega);
        }
        let c = &self.coupling;
        enc.put_u32(c.map.first_body);
        enc.put_usize(c.map.owned.len());
        for n in &c.map.owned {
            enc.put_usizes(n);
        }
        for v in [&c.exchange, &c.shan_chen, &c.node_changes, &c.total] {
            put_forces(enc, v);
        }
        enc.put_vec3s(&self.prev_motion.0);
        enc.put_vec3s(&self.prev_motion.1);
        let l = &c.ledger;
        enc.put_f64(l.initial);
        enc.put_f64(l.covered);
        enc.put_f64(l.refilled);
        enc.put_u64(l.covered_nodes);
        enc.put_u64(l.refilled_nodes);
        self.fluid.save_state(enc);
        self.dem.save_state(enc);
    }

    /// Replaces the whole system's state with the one `dec` holds (written by
    /// [`Self::save_state`]). The configuration is checked before anything changes; a
    /// payload that fails later (corrupt, or a solver's own parameters differ) may leave the
    /// system partly loaded: load another checkpoint into it, or build it afresh.
    pub fn load_state(&mut self, dec: &mut Decoder) -> Result<(), CodecError> {
        dec.expect_tag(TAG)?;
        CodecError::check_eq(
            "coupled configuration",
            dec.get_str()?,
            self.config_fingerprint().as_str(),
        )?;
        let steps = dec.get_u64()?;
        let n = dec.get_len("grains", 80)?;
        let mut grains = Vec::with_capacity(n);
        for _ in 0..n {
            grains.push(GrainLu {
                center: dec.get_vec3()?,
                radius: dec.get_f64()?,
                velocity: dec.get_vec3()?,
                omega: dec.get_vec3()?,
            });
        }
        let first_body = dec.get_u32()?;
        let nn = dec.get_len("owned node lists", 8)?;
        CodecError::check_eq("owned node list count", nn, n)?;
        let mut nodes = Vec::with_capacity(nn);
        for _ in 0..nn {
            nodes.push(dec.get_usizes()?);
        }
        let exchange = get_forces(dec, n)?;
        let shan_chen = get_forces(dec, n)?;
        let node_changes = get_forces(dec, n)?;
        let total = get_forces(dec, n)?;
        let prev_v = dec.get_vec3s()?;
        let prev_w = dec.get_vec3s()?;
        CodecError::check_eq("previous grain velocities", prev_v.len(), n)?;
        CodecError::check_eq("previous grain angular velocities", prev_w.len(), n)?;
        let ledger = MassLedger {
            initial: dec.get_f64()?,
            covered: dec.get_f64()?,
            refilled: dec.get_f64()?,
            covered_nodes: dec.get_u64()?,
            refilled_nodes: dec.get_u64()?,
        };
        self.fluid.load_state(dec)?;
        self.dem.load_state(dec)?;
        CodecError::check_eq("grains in the DEM", self.dem.len(), n)?;
        let bodies = self.fluid.bodies().len();
        if (first_body as usize).saturating_add(n) > bodies {
            return Err(CodecError::invalid(
                "grain bodies",
                format!("{n} grains from body {first_body}, the fluid has {bodies} bodies"),
            ));
        }
        let nodes_in_grid = self.fluid.grid().n();
        if nodes.iter().flatten().any(|&id| id >= nodes_in_grid) {
            return Err(CodecError::invalid("solid node", "outside the grid"));
        }
        let c = &mut self.coupling;
        c.map.first_body = first_body;
        c.map.set_owned(nodes);
        c.links = vec![Default::default(); n];
        c.exchange = exchange;
        c.shan_chen = shan_chen;
        c.node_changes = node_changes;
        c.total = total;
        c.drag = vec![[0.0; 2]; n];
        c.ledger = ledger;
        self.prev_motion = (prev_v, prev_w);
        self.grains = grains;
        self.steps = steps;
        Ok(())
    }
}
