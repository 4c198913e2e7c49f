//! The shaking loop's own state, and the checkpoint payload that carries it with the
//! coupled system's (SPEC §8).
//!
//! A run keeps three kinds of data apart: **parameters** ([`super::shake::Plan`], rebuilt
//! from the configuration on resume), the **coupled system** (saved by its solvers), and
//! this [`LoopState`]: what the set-up measured once (fluid coexistence, surface, probe
//! slabs and their initial values, bubbles) and what the loop advances (step, unwrapped
//! grain displacements, peaks, settlement, rows written to each series).
//!
//! # Payload layout (codec fields, in order)
//!
//! tag `quicksand-scenario/run/1`; the resolved configuration (its commented TOML, which
//! must equal the run directory's); lattice and precision names; [`LoopState`] field by
//! field; then `CoupledSystem::save_state`; nothing after.

use quicksand_coupling::CoupledSystem;
use quicksand_lbm::{Lattice, Real};
use quicksand_report::codec::{CodecError, Decoder, Encoder};

use super::probes::{Slab, Tracker};
use super::setup::{Bubble, FluidState};

const TAG: &str = "quicksand-scenario/run/1";

/// Extremes of one probe over the shaking so far (the summary's per-probe values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peak {
    pub ru_max: f64,
    pub stress_ratio_min: f64,
    pub cn_min: f64,
    pub accel_max_g: f64,
}

impl Peak {
    pub const START: Peak = Peak {
        ru_max: f64::NEG_INFINITY,
        stress_ratio_min: f64::INFINITY,
        cn_min: f64::INFINITY,
        accel_max_g: 0.0,
    };
}

/// Everything the shaking loop needs besides the system and the parameters.
#[derive(Debug, Clone)]
pub(crate) struct LoopState {
    // Measured by the set-up, fixed during shaking.
    pub fs: FluidState,
    pub d_mean_m: f64,
    /// Deposit surface right after pluviation, lattice units (bounds the saturation).
    pub surface_lu: f64,
    pub s_placed: f64,
    pub s_start: f64,
    pub bubbles: Vec<Bubble>,
    /// Grains whose mean settlement is the surface settlement.
    pub top_set: Vec<usize>,
    pub slabs: Vec<Slab>,
    pub warnings: Vec<String>,
    // Advanced by the loop.
    /// Shaking steps done.
    pub k: u64,
    pub tracker: Tracker,
    pub peaks: Vec<Peak>,
    pub settlement_m: f64,
    pub mass_drift: f64,
    pub s_total: f64,
    /// Data rows written to each series file (every file gets one per sample).
    pub rows: u64,
    // Book-keeping across sessions (not physics).
    pub start_epoch_s: f64,
    /// Wall-clock seconds of the earlier sessions: all, and shaking only.
    pub wall_before_s: f64,
    pub shaking_wall_before_s: f64,
    /// Shaking steps at which earlier sessions resumed.
    pub resumed_from: Vec<u64>,
}

fn put_slab(enc: &mut Encoder, s: &Slab) {
    enc.put_f64s(&[
        s.depth_m,
        s.z0,
        s.z1,
        s.lever_m,
        s.u0_pa,
        s.sigma_v0_pa,
        s.s0,
    ]);
    enc.put_usizes(&[s.k0, s.k1]);
    enc.put_usizes(&s.grains);
    enc.put_usizes(&s.above);
    enc.put_usizes(&s.below);
}

fn get_slab(dec: &mut Decoder) -> Result<Slab, CodecError> {
    let f = dec.get_f64s()?;
    let k = dec.get_usizes()?;
    let (&[depth_m, z0, z1, lever_m, u0_pa, sigma_v0_pa, s0], &[k0, k1]) =
        (f.as_slice(), k.as_slice())
    else {
        return Err(CodecError::invalid(
            "probe slab",
            format!("{} reals and {} layer indices", f.len(), k.len()),
        ));
    };
    Ok(Slab {
        depth_m,
        z0,
        z1,
        k0,
        k1,
        grains: dec.get_usizes()?,
        above: dec.get_usizes()?,
        below: dec.get_usizes()?,
        lever_m,
        u0_pa,
        sigma_v0_pa,
        s0,
    })
}

fn put_strs(enc: &mut Encoder, v: &[String]) {
    enc.put_usize(v.len());
    for s in v {
        enc.put_str(s);
    }
}

fn get_strs(dec: &mut Decoder) -> Result<Vec<String>, CodecError> {
    let n = dec.get_len("strings", 8)?;
    (0..n).map(|_| Ok(dec.get_str()?.to_string())).collect()
}

/// The checkpoint payload of `sys` and `st` for the configuration rendered as `config`.
pub(crate) fn save<L: Lattice, T: Real>(
    config: &str,
    st: &LoopState,
    sys: &CoupledSystem<L, T>,
) -> Vec<u8> {
    let mut enc = Encoder::new();
    enc.put_tag(TAG);
    enc.put_str(config);
    enc.put_str(L::NAME);
    enc.put_str(T::NAME);
    let fs = &st.fs;
    enc.put_f64s(&[
        fs.rho_liquid,
        fs.rho_vapor,
        fs.surface_tension_lu,
        fs.rho_top,
        fs.rho_wall,
    ]);
    enc.put_f64s(&[st.d_mean_m, st.surface_lu, st.s_placed, st.s_start]);
    enc.put_usize(st.bubbles.len());
    for (c, r) in &st.bubbles {
        enc.put_vec3(*c);
        enc.put_f64(*r);
    }
    enc.put_usizes(&st.top_set);
    enc.put_usize(st.slabs.len());
    for s in &st.slabs {
        put_slab(&mut enc, s);
    }
    put_strs(&mut enc, &st.warnings);
    enc.put_u64(st.k);
    let t = &st.tracker;
    for v in [&t.last, &t.disp, &t.last_v, &t.accel] {
        enc.put_vec3s(v);
    }
    enc.put_usize(st.peaks.len());
    for p in &st.peaks {
        enc.put_f64s(&[p.ru_max, p.stress_ratio_min, p.cn_min, p.accel_max_g]);
    }
    enc.put_f64s(&[st.settlement_m, st.mass_drift, st.s_total]);
    enc.put_u64(st.rows);
    enc.put_f64s(&[st.start_epoch_s, st.wall_before_s, st.shaking_wall_before_s]);
    enc.put_u64s(&st.resumed_from);
    sys.save_state(&mut enc);
    enc.into_bytes()
}

/// Reads a payload written by [`save`] for the configuration rendered as `config`.
/// `shell` builds a coupled system (and returns the id of its base body) from the
/// configuration and the saved fluid state; its grains and fluid are then replaced by the
/// checkpoint's. Every mismatch or damage is an error naming the field.
pub(crate) fn load<L: Lattice, T: Real, E: std::fmt::Display>(
    config: &str,
    payload: &[u8],
    shell: impl FnOnce(&FluidState) -> Result<(CoupledSystem<L, T>, u32), E>,
) -> Result<(LoopState, CoupledSystem<L, T>, u32), String> {
    let mut dec = Decoder::new(payload);
    let err = |e: CodecError| e.to_string();
    dec.expect_tag(TAG).map_err(err)?;
    let saved = dec.get_str().map_err(err)?;
    if saved != config {
        return Err(config_difference(saved, config));
    }
    CodecError::check_eq("lattice", dec.get_str().map_err(err)?, L::NAME).map_err(err)?;
    CodecError::check_eq("precision", dec.get_str().map_err(err)?, T::NAME).map_err(err)?;
    let (st, (mut sys, base)) = (|| -> Result<_, String> {
        let f = dec.get_f64s().map_err(err)?;
        let &[rho_liquid, rho_vapor, surface_tension_lu, rho_top, rho_wall] = f.as_slice() else {
            return Err(err(CodecError::invalid("fluid state", f.len())));
        };
        let fs = FluidState {
            rho_liquid,
            rho_vapor,
            surface_tension_lu,
            rho_top,
            rho_wall,
        };
        let f = dec.get_f64s().map_err(err)?;
        let &[d_mean_m, surface_lu, s_placed, s_start] = f.as_slice() else {
            return Err(err(CodecError::invalid("set-up values", f.len())));
        };
        let nb = dec.get_len("bubbles", 32).map_err(err)?;
        let mut bubbles = Vec::with_capacity(nb);
        for _ in 0..nb {
            bubbles.push((dec.get_vec3().map_err(err)?, dec.get_f64().map_err(err)?));
        }
        let top_set = dec.get_usizes().map_err(err)?;
        let ns = dec.get_len("probe slabs", 8).map_err(err)?;
        let slabs = (0..ns)
            .map(|_| get_slab(&mut dec))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        let warnings = get_strs(&mut dec).map_err(err)?;
        let k = dec.get_u64().map_err(err)?;
        let mut tv = Vec::with_capacity(4);
        for _ in 0..4 {
            tv.push(dec.get_vec3s().map_err(err)?);
        }
        let [last, disp, last_v, accel]: [Vec<[f64; 3]>; 4] =
            tv.try_into().map_err(|_| "tracker".to_string())?;
        let np = dec.get_len("probe peaks", 8).map_err(err)?;
        let mut peaks = Vec::with_capacity(np);
        for _ in 0..np {
            let f = dec.get_f64s().map_err(err)?;
            let &[ru_max, stress_ratio_min, cn_min, accel_max_g] = f.as_slice() else {
                return Err(err(CodecError::invalid("probe peak", f.len())));
            };
            peaks.push(Peak {
                ru_max,
                stress_ratio_min,
                cn_min,
                accel_max_g,
            });
        }
        CodecError::check_eq("probe peaks", peaks.len(), slabs.len()).map_err(err)?;
        let f = dec.get_f64s().map_err(err)?;
        let &[settlement_m, mass_drift, s_total] = f.as_slice() else {
            return Err(err(CodecError::invalid("loop values", f.len())));
        };
        let rows = dec.get_u64().map_err(err)?;
        let f = dec.get_f64s().map_err(err)?;
        let &[start_epoch_s, wall_before_s, shaking_wall_before_s] = f.as_slice() else {
            return Err(err(CodecError::invalid("wall times", f.len())));
        };
        let resumed_from = dec.get_u64s().map_err(err)?;
        let st = LoopState {
            fs,
            d_mean_m,
            surface_lu,
            s_placed,
            s_start,
            bubbles,
            top_set,
            slabs,
            warnings,
            k,
            tracker: Tracker {
                last,
                disp,
                last_v,
                accel,
            },
            peaks,
            settlement_m,
            mass_drift,
            s_total,
            rows,
            start_epoch_s,
            wall_before_s,
            shaking_wall_before_s,
            resumed_from,
        };
        let sys = shell(&st.fs).map_err(|e| format!("rebuilding the system: {e}"))?;
        Ok((st, sys))
    })()?;
    sys.load_state(&mut dec).map_err(err)?;
    dec.finish().map_err(err)?;
    let n = sys.dem.len();
    let t = &st.tracker;
    if [t.last.len(), t.disp.len(), t.last_v.len(), t.accel.len()]
        .iter()
        .any(|&l| l != n)
        || st
            .slabs
            .iter()
            .flat_map(|s| s.grains.iter().chain(&s.above).chain(&s.below))
            .chain(&st.top_set)
            .any(|&i| i >= n)
    {
        return Err(format!(
            "the probes and the tracker do not match the {n} grains of the checkpoint"
        ));
    }
    Ok((st, sys, base))
}

/// Why a checkpoint's configuration is not the run directory's: the first differing line.
fn config_difference(saved: &str, now: &str) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (saved.lines().collect(), now.lines().collect());
    let i = (0..a.len().max(b.len()))
        .find(|&i| a.get(i) != b.get(i))
        .unwrap_or(0);
    format!(
        "written for another configuration: config.toml line {} is `{}` now, the checkpoint has `{}`",
        i + 1,
        b.get(i).unwrap_or(&"(nothing)"),
        a.get(i).unwrap_or(&"(nothing)")
    )
}
