//! Save and restore of the fluid's **state** (populations of both components with gas,
//! node owners, body motions, step count) for checkpoints, bit for bit, plus the last step's outputs (ρ, u, ψ) so that a
//! probe reading them right after a resume sees what the uninterrupted run saw.
//!
//! Parameters are not state: the fluid a checkpoint is loaded into is built from the same
//! configuration, and the checkpoint is refused (with both values named) when its lattice,
//! storage precision, grid or parameters differ. Scratch (the second population buffer, the
//! node flags) is rebuilt: after a load every flag is recomputed from the restored owners.

use quicksand_report::codec::{CodecError, Decoder, Encoder};

use super::Fluid;
use crate::boundary::{BodyMotion, FLUID};
use crate::lattice::Lattice;
use crate::real::Real;

const TAG: &str = "quicksand-lbm/Fluid/1";

/// The populations, those of solid nodes (`owner[node] != FLUID`) as 0: they are not
/// state (the bounce-back staging fills the slots the fluid pulls, a refill the rest when
/// a node uncovers), and what the last steps left there depends on the history.
fn put_populations<T: Real>(enc: &mut Encoder, v: &[T], owner: &[u32]) {
    let n = owner.len();
    enc.put_usize(v.len());
    for column in v.chunks(n) {
        for (x, &o) in column.iter().zip(owner) {
            let x = if o == FLUID { x.to_f64() } else { 0.0 };
            if T::BYTES == 4 {
                // f32 → f64 → f32 is exact, so the stored bits are the f32's own.
                enc.put_f32(x as f32);
            } else {
                enc.put_f64(x);
            }
        }
    }
}

fn get_real<T: Real>(dec: &mut Decoder) -> Result<Vec<T>, CodecError> {
    let n = dec.get_len("populations", T::BYTES)?;
    (0..n)
        .map(|_| {
            Ok(if T::BYTES == 4 {
                T::from_f64(dec.get_f32()? as f64)
            } else {
                T::from_f64(dec.get_f64()?)
            })
        })
        .collect()
}

fn check_len(what: &'static str, found: usize, expected: usize) -> Result<(), CodecError> {
    CodecError::check_eq(what, found, expected)
}

impl<L: Lattice, T: Real> Fluid<L, T> {
    /// A fingerprint of the parameters (their exact `Debug` form: floats print so that they
    /// parse back to the same bits), checked at load.
    fn params_fingerprint(&self) -> String {
        format!("{:?}", self.params)
    }

    /// Appends the fluid's state to `enc`.
    pub fn save_state(&self, enc: &mut Encoder) {
        let g = self.grid;
        enc.put_tag(TAG);
        enc.put_str(L::NAME);
        enc.put_usize(L::Q);
        enc.put_str(T::NAME);
        enc.put_usizes(&[g.nx, g.ny, g.nz]);
        enc.put_str(&self.params_fingerprint());
        enc.put_u64(self.steps);
        put_populations(enc, &self.f, &self.owner);
        enc.put_u32s(&self.owner);
        enc.put_usize(self.bodies.len());
        for b in &self.bodies {
            enc.put_vec3(b.velocity);
            enc.put_vec3(b.omega);
            enc.put_vec3(b.center);
        }
        enc.put_f64s(&self.rho);
        enc.put_vec3s(&self.u);
        enc.put_f64s(&self.psi);
        // The gas component (its presence is part of the parameters' fingerprint).
        if let Some(gas) = &self.gas {
            put_populations(enc, &gas.f, &self.owner);
            enc.put_f64s(&gas.rho);
        }
    }

    /// Replaces the fluid's state with the one `dec` holds (written by [`Self::save_state`]
    /// for the same lattice, precision, grid and parameters). On error nothing is changed.
    pub fn load_state(&mut self, dec: &mut Decoder) -> Result<(), CodecError> {
        let g = self.grid;
        let n = g.n();
        dec.expect_tag(TAG)?;
        CodecError::check_eq("lattice", dec.get_str()?, L::NAME)?;
        CodecError::check_eq("lattice directions Q", dec.get_usize()?, L::Q)?;
        CodecError::check_eq("population precision", dec.get_str()?, T::NAME)?;
        let dims = dec.get_usizes()?;
        let want = [g.nx, g.ny, g.nz];
        if dims != want {
            return Err(CodecError::incompatible(
                "grid (nx, ny, nz)",
                format!("{dims:?}"),
                format!("{want:?}"),
            ));
        }
        CodecError::check_eq(
            "fluid parameters",
            dec.get_str()?,
            self.params_fingerprint().as_str(),
        )?;
        let steps = dec.get_u64()?;
        let f = get_real::<T>(dec)?;
        check_len("population count", f.len(), L::Q * n)?;
        let owner = dec.get_u32s()?;
        check_len("owner count", owner.len(), n)?;
        let nb = dec.get_len("bodies", 72)?;
        let mut bodies = Vec::with_capacity(nb);
        for _ in 0..nb {
            bodies.push(BodyMotion {
                velocity: dec.get_vec3()?,
                omega: dec.get_vec3()?,
                center: dec.get_vec3()?,
            });
        }
        if bodies.is_empty() {
            return Err(CodecError::invalid(
                "bodies",
                "none (body 0, the wall, is missing)",
            ));
        }
        if let Some((id, &b)) = owner
            .iter()
            .enumerate()
            .find(|(_, &b)| b != FLUID && b as usize >= bodies.len())
        {
            return Err(CodecError::invalid(
                "owner",
                format!("node {id} owned by body {b} of {}", bodies.len()),
            ));
        }
        let rho = dec.get_f64s()?;
        check_len("density count", rho.len(), n)?;
        let u = dec.get_vec3s()?;
        check_len("velocity count", u.len(), n)?;
        let psi = dec.get_f64s()?;
        check_len("pseudopotential count", psi.len(), self.psi.len())?;
        let gas = match &self.gas {
            Some(_) => {
                let f = get_real::<T>(dec)?;
                check_len("gas population count", f.len(), L::Q * n)?;
                let rho = dec.get_f64s()?;
                check_len("gas density count", rho.len(), n)?;
                Some((f, rho))
            }
            None => None,
        };
        self.steps = steps;
        // Copied into the fluid's own arrays (the lengths checked above), which keep
        // their memory and its huge-page advice (`crate::memory`).
        self.f.copy_from_slice(&f);
        self.owner.copy_from_slice(&owner);
        self.bodies = bodies;
        self.rho.copy_from_slice(&rho);
        self.u.copy_from_slice(&u);
        self.psi.copy_from_slice(&psi);
        if let (Some(state), Some((f, rho))) = (self.gas.as_mut(), gas) {
            state.f.copy_from_slice(&f);
            state.rho.copy_from_slice(&rho);
        }
        // Scratch: every flag recomputed from the restored owners.
        self.changed.clear();
        self.all_dirty = true;
        self.prepared = false;
        self.refresh_flags();
        Ok(())
    }
}
