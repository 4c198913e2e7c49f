//! Discrete velocity sets. A lattice is a zero-sized type with const tables, so kernels
//! are monomorphised per lattice and every direction loop unrolls with constant `e_i`.
//!
//! Tables are padded to 27 entries (the largest set); only the first `Q` are used.

mod d3q15;
mod d3q19;
mod d3q27;

pub use d3q15::D3Q15;
pub use d3q19::D3Q19;
pub use d3q27::D3Q27;

/// Largest number of directions of any supported lattice.
pub const Q_MAX: usize = 27;

/// Lattice speed of sound squared, c_s² = 1/3, for all sets here.
pub const CS2: f64 = 1.0 / 3.0;

/// A DdQq velocity set.
pub trait Lattice: Copy + Clone + Default + Send + Sync + std::fmt::Debug + 'static {
    /// Name as used on the command line (`d3q15`).
    const NAME: &'static str;
    /// Number of directions.
    const Q: usize;
    /// Velocities e_i (lattice units), padded with zeros to 27.
    const E: [[i32; 3]; Q_MAX];
    /// Weights w_i, padded with zeros.
    const W: [f64; Q_MAX];
    /// Index of the opposite direction: e_OPP[i] = −e_i.
    const OPP: [usize; Q_MAX];
    /// The velocities as f64 (the same values: per-link code reads them from this table
    /// instead of converting at run time).
    const EF: [[f64; 3]; Q_MAX] = to_f64(&Self::E);
}

/// The velocity table as f64, at compile time.
const fn to_f64(e: &[[i32; 3]; Q_MAX]) -> [[f64; 3]; Q_MAX] {
    let mut out = [[0.0f64; 3]; Q_MAX];
    let mut i = 0;
    while i < Q_MAX {
        let mut c = 0;
        while c < 3 {
            out[i][c] = e[i][c] as f64;
            c += 1;
        }
        i += 1;
    }
    out
}

/// The opposite-direction table of a velocity set, computed at compile time.
pub(crate) const fn opposites(e: &[[i32; 3]; Q_MAX], q: usize) -> [usize; Q_MAX] {
    let mut opp = [0usize; Q_MAX];
    let mut i = 0;
    while i < q {
        let mut j = 0;
        while j < q {
            if e[j][0] == -e[i][0] && e[j][1] == -e[i][1] && e[j][2] == -e[i][2] {
                opp[i] = j;
            }
            j += 1;
        }
        i += 1;
    }
    opp
}

/// Pads a short table to `Q_MAX` entries at compile time.
pub(crate) const fn pad_e<const N: usize>(e: [[i32; 3]; N]) -> [[i32; 3]; Q_MAX] {
    let mut out = [[0i32; 3]; Q_MAX];
    let mut i = 0;
    while i < N {
        out[i] = e[i];
        i += 1;
    }
    out
}

/// Pads a short weight table to `Q_MAX` entries at compile time.
pub(crate) const fn pad_w<const N: usize>(w: [f64; N]) -> [f64; Q_MAX] {
    let mut out = [0.0f64; Q_MAX];
    let mut i = 0;
    while i < N {
        out[i] = w[i];
        i += 1;
    }
    out
}

/// Runtime choice of lattice (configuration, command line); kernels dispatch on it once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LatticeKind {
    D3Q15,
    D3Q19,
    D3Q27,
}

impl LatticeKind {
    /// Parses `d3q15|d3q19|d3q27`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "d3q15" => Some(Self::D3Q15),
            "d3q19" => Some(Self::D3Q19),
            "d3q27" => Some(Self::D3Q27),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::D3Q15 => D3Q15::NAME,
            Self::D3Q19 => D3Q19::NAME,
            Self::D3Q27 => D3Q27::NAME,
        }
    }

    pub fn q(self) -> usize {
        match self {
            Self::D3Q15 => D3Q15::Q,
            Self::D3Q19 => D3Q19::Q,
            Self::D3Q27 => D3Q27::Q,
        }
    }
}
