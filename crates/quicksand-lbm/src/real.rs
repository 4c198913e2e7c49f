//! Storage precision of the populations (SPEC §1: storage generic where it pays;
//! accumulations in f64). The kernels form ρ, j, the forces and the velocity in f64 and
//! relax the populations in `T`'s arithmetic (`collision::node::collide`).

/// A floating-point storage type for populations.
pub trait Real:
    Copy
    + Clone
    + Default
    + Send
    + Sync
    + PartialOrd
    + std::fmt::Debug
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + 'static
{
    /// `f32` or `f64`.
    const NAME: &'static str;
    /// Bytes per value.
    const BYTES: usize;
    /// Whether the collision, relaxing in this type's arithmetic, gives the rest
    /// population the change that closes the mass, Δ_0 = −Σ_(i≠0) Δ_i, instead of its own
    /// relaxation (equal in exact arithmetic: BGK, TRT and every forcing scheme here
    /// conserve mass). In f32 the equilibria's rounding errors repeat from step to step
    /// at a nearly steady node and would otherwise drift the mass: 1.8e-4 over the f32
    /// coexistence run (Guo, τ = 1, 20 000 steps) against −2e-5 relaxing in f64.
    const CLOSES_MASS: bool;
    fn to_f64(self) -> f64;
    fn from_f64(v: f64) -> Self;
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const BYTES: usize = 8;
    const CLOSES_MASS: bool = false;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
}

impl Real for f32 {
    const NAME: &'static str = "f32";
    const BYTES: usize = 4;
    const CLOSES_MASS: bool = true;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
}

/// Storage precision chosen at run time (a flag, an input field); [`crate::with_real!`]
/// binds the matching [`Real`] type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    F32,
    #[default]
    F64,
}

impl Precision {
    /// `"f32"` or `"f64"` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "f32" => Some(Self::F32),
            "f64" => Some(Self::F64),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::F32 => f32::NAME,
            Self::F64 => f64::NAME,
        }
    }

    /// Bytes per stored population.
    pub fn bytes(self) -> usize {
        match self {
            Self::F32 => f32::BYTES,
            Self::F64 => f64::BYTES,
        }
    }

    /// Machine epsilon of the storage type (the spacing of its values just above 1).
    pub fn epsilon(self) -> f64 {
        match self {
            Self::F32 => f32::EPSILON as f64,
            Self::F64 => f64::EPSILON,
        }
    }
}
