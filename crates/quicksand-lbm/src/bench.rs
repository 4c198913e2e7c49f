//! `bench lbm`: fluid throughput against the memory bandwidth measured by the same
//! process (SPEC §7). The bandwidth is a STREAM triad a = b + s·c over arrays far larger
//! than the caches, run on the rayon pool with non-temporal stores where the CPU has
//! AVX-512 or AVX (so that writes do not also read the line first), counting 24 bytes
//! per element like STREAM does. Roofline MLUPS = bandwidth / bytes moved per cell.

use std::time::Instant;

use quicksand_report::Report;
use rayon::prelude::*;

use crate::aa::AaFluid;
use crate::collision::{Collision, MAGIC_DEFAULT};
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidParams, ShanChen};
use crate::forcing::Forcing;
use crate::grid::Grid;
use crate::lattice::{Lattice, LatticeKind};
use crate::memory::node_vec;
use crate::multiphase::eos::Potential;
use crate::real::Real;

/// Triad over one chunk with non-temporal stores (AVX-512F).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn triad_nt_avx512(a: &mut [f64], b: &[f64], c: &[f64], s: f64) {
    use std::arch::x86_64::*;
    let n = a.len() / 8 * 8;
    let ap = a.as_mut_ptr();
    let (bp, cp) = (b.as_ptr(), c.as_ptr());
    let sv = _mm512_set1_pd(s);
    let mut i = 0;
    // Align the destination to 64 bytes for the streaming stores.
    while i < a.len() && !(ap.add(i) as usize).is_multiple_of(64) {
        *ap.add(i) = *bp.add(i) + s * *cp.add(i);
        i += 1;
    }
    while i + 8 <= n {
        let v = _mm512_fmadd_pd(sv, _mm512_loadu_pd(cp.add(i)), _mm512_loadu_pd(bp.add(i)));
        _mm512_stream_pd(ap.add(i), v);
        i += 8;
    }
    while i < a.len() {
        *ap.add(i) = *bp.add(i) + s * *cp.add(i);
        i += 1;
    }
    _mm_sfence();
}

/// Triad over one chunk with non-temporal stores (AVX; the CPUs without AVX-512).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn triad_nt_avx(a: &mut [f64], b: &[f64], c: &[f64], s: f64) {
    use std::arch::x86_64::*;
    let n = a.len() / 4 * 4;
    let ap = a.as_mut_ptr();
    let (bp, cp) = (b.as_ptr(), c.as_ptr());
    let sv = _mm256_set1_pd(s);
    let mut i = 0;
    // Align the destination to 32 bytes for the streaming stores.
    while i < a.len() && !(ap.add(i) as usize).is_multiple_of(32) {
        *ap.add(i) = *bp.add(i) + s * *cp.add(i);
        i += 1;
    }
    while i + 4 <= n {
        let v = _mm256_add_pd(
            _mm256_loadu_pd(bp.add(i)),
            _mm256_mul_pd(sv, _mm256_loadu_pd(cp.add(i))),
        );
        _mm256_stream_pd(ap.add(i), v);
        i += 4;
    }
    while i < a.len() {
        *ap.add(i) = *bp.add(i) + s * *cp.add(i);
        i += 1;
    }
    _mm_sfence();
}

fn triad_chunk(a: &mut [f64], b: &[f64], c: &[f64], s: f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the feature is present; slices have equal lengths.
        unsafe { triad_nt_avx512(a, b, c, s) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the feature is present; slices have equal lengths.
        unsafe { triad_nt_avx(a, b, c, s) };
        return;
    }
    for ((x, y), z) in a.iter_mut().zip(b).zip(c) {
        *x = y + s * z;
    }
}

/// Measured memory bandwidth in GB/s (best of several triads over `mib` MiB per array).
pub fn triad_bandwidth_gbs(mib: usize) -> f64 {
    let n = mib * 1024 * 1024 / 8;
    // On transparent huge pages where the system allows them, as the fluids' arrays are
    // (`memory::node_vec`): the roofline and the kernels then see the same pages.
    let mut a = node_vec(n, 0.0f64);
    let b = node_vec(n, 1.0f64);
    let c = node_vec(n, 2.0f64);
    let chunk = 1 << 16;
    let mut best = 0.0f64;
    for rep in 0..6 {
        let t = Instant::now();
        a.par_chunks_mut(chunk)
            .zip(b.par_chunks(chunk))
            .zip(c.par_chunks(chunk))
            .for_each(|((x, y), z)| {
                triad_chunk(x, y, z, 0.5 + rep as f64);
            });
        let dt = t.elapsed().as_secs_f64();
        if rep > 0 {
            best = best.max(24.0 * n as f64 / dt / 1e9);
        }
    }
    std::hint::black_box(&a);
    best
}

/// Inputs of `bench lbm`.
#[derive(Debug, Clone, Copy)]
pub struct LbmBenchInput {
    pub lattice: LatticeKind,
    /// Storage precision of the populations.
    pub precision: crate::Precision,
    pub n: usize,
    pub steps: usize,
    pub shan_chen: bool,
    /// Step with the single-grid AA pattern ([`crate::aa`]) instead of the two-grid pull.
    pub aa: bool,
}

/// Bytes the step must move per cell: read and write Q populations; with Shan–Chen also
/// the ψ pass (read Q populations, write ψ) and the ψ stencil read (cached, counted once).
pub fn bytes_per_cell(q: usize, value_bytes: usize, shan_chen: bool) -> usize {
    let base = 2 * q * value_bytes;
    if shan_chen {
        base + q * value_bytes + 8 + 8
    } else {
        base
    }
}

fn run_steps<L: Lattice, T: Real>(inp: &LbmBenchInput) -> Result<f64, LbmError> {
    let grid = Grid::new(inp.n, inp.n, inp.n);
    let tau = 1.0;
    let mut params = FluidParams {
        collision: Collision::Trt {
            tau,
            magic: MAGIC_DEFAULT,
        },
        forcing: Forcing::Guo,
        shan_chen: None,
        accel: [0.0; 3],
        top_density: None,
    };
    if inp.shan_chen {
        params.shan_chen = Some(ShanChen {
            g: -5.2,
            potential: Potential::exponential(),
            rho_wall: 0.0,
            gas: None,
        });
    }
    // A gently perturbed state so that the kernel does real arithmetic.
    let init = |x: usize, y: usize, z: usize| {
        (
            1.0 + 0.01 * ((x + 2 * y + 3 * z) % 7) as f64,
            [0.01, 0.0, 0.0],
        )
    };
    let dt = if inp.aa {
        let mut fl = AaFluid::<L, T>::new(grid, params)?;
        fl.init_with(init);
        time_steps(inp.steps, || fl.step())
    } else {
        let mut fl = Fluid::<L, T>::new(grid, params)?;
        fl.init_with(init);
        time_steps(inp.steps, || fl.step())
    };
    Ok(grid.n() as f64 * inp.steps as f64 / dt / 1e6)
}

/// Seconds for `steps` calls of `step` after a warm-up of a fifth as many (at least 2;
/// an even number, so that the AA pattern's timed steps start on an even step).
fn time_steps(steps: usize, mut step: impl FnMut()) -> f64 {
    let warm = (steps / 5).max(2).next_multiple_of(2);
    for _ in 0..warm {
        step();
    }
    let t = Instant::now();
    for _ in 0..steps {
        step();
    }
    t.elapsed().as_secs_f64()
}

/// Runs `bench lbm`.
pub fn run(inp: &LbmBenchInput) -> Result<Report, LbmError> {
    if inp.n < 8 {
        return Err(LbmError::invalid("n", inp.n, ">= 8"));
    }
    if inp.steps < 1 {
        return Err(LbmError::invalid("steps", inp.steps, ">= 1"));
    }
    let bandwidth = triad_bandwidth_gbs(512);
    let mlups = crate::with_lattice!(inp.lattice, L => crate::with_real!(inp.precision, T => run_steps::<L, T>(inp)?));
    let bytes = bytes_per_cell(inp.lattice.q(), inp.precision.bytes(), inp.shan_chen);
    let roofline_mlups = bandwidth * 1e9 / bytes as f64 / 1e6;
    let mut r = Report::new("bench-lbm");
    r.input("lattice", inp.lattice.name())
        .input("precision", inp.precision.name())
        .input("n", inp.n as u64)
        .input("steps", inp.steps as u64)
        .input("shan_chen", inp.shan_chen)
        .input("pattern", if inp.aa { "aa" } else { "pull" })
        .input("kernels", crate::kernels_name())
        .input("threads", rayon::current_num_threads() as u64);
    r.metric("mlups", mlups)
        .metric("bandwidth_gbs", bandwidth)
        .metric("bytes_per_cell", bytes as u64)
        .metric("roofline_mlups", roofline_mlups)
        .metric("roofline_fraction", mlups / roofline_mlups);
    r.why("a benchmark: no pass/fail threshold; roofline_fraction = mlups × bytes_per_cell / bandwidth");
    Ok(r)
}
