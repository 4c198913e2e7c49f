//! Base motions (SPEC §4): the paper's ramped sinusoid, the small-amplitude resonance
//! input, recorded earthquakes in the PEER NGA format, and a broadband multisine for
//! transfer-function measurements, as base acceleration and
//! velocity histories in model units.
//!
//! Centrifuge scaling (SPEC §1, paper Table 2), model/prototype with factor N (g-level):
//! time 1/N, acceleration N, velocity 1. A motion is defined in prototype units; at model
//! time t_m it is evaluated at prototype time t_p = N·t_m, and
//! a_m(t_m) = N·s·a_p(N·t_m), v_m(t_m) = s·v_p(N·t_m), with s the scale factor.

pub mod integrate;
pub mod metrics;
pub mod multisine;
pub mod peer_at2;
pub mod ramped_sine;
pub mod record;

use std::path::PathBuf;

pub use metrics::MotionMetrics;
pub use multisine::Multisine;
pub use peer_at2::{parse_peer, parse_peer_bytes, read_peer, PeerKind, PeerRecord};
pub use ramped_sine::RampedSine;
pub use record::GroundMotion;

/// Standard gravity, m/s² (the g of PEER's records and of Arias intensity).
pub const G: f64 = 9.80665;
/// Standard gravity, cm/s².
pub const G_CM_S2: f64 = 980.665;

/// Largest g-level accepted: beyond 1000 g no geotechnical centrifuge runs.
pub const MAX_G_LEVEL: f64 = 1000.0;

/// Errors from reading, building or scaling a motion.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// The file could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A line does not hold what the format requires there.
    #[error("line {line}: expected {expected}, found {found:?}")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// What the format requires.
        expected: String,
        /// What the line holds (shortened).
        found: String,
    },
    /// More samples than NPTS.
    #[error("line {line}: more values than NPTS = {npts} of header line 4")]
    TooManyValues {
        /// The line holding value NPTS + 1.
        line: usize,
        /// NPTS from the header.
        npts: usize,
    },
    /// Fewer samples than NPTS.
    #[error(
        "file ends at line {last_line} after {found} values, but header line 4 says NPTS = {npts}"
    )]
    TooFewValues {
        /// NPTS from the header.
        npts: usize,
        /// Values found.
        found: usize,
        /// The last line of the file.
        last_line: usize,
    },
    /// A parameter outside its range.
    #[error("{name} = {value} is outside the allowed range {range}: {why}")]
    Parameter {
        /// The parameter (flag or key).
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        range: &'static str,
        /// Why.
        why: &'static str,
    },
}

/// `Ok` when `v` is finite and `ok`, else the [`MotionError::Parameter`] naming `name`,
/// its value, the allowed `range` and `why` (the motions' parameter checks).
pub(crate) fn check_param(
    name: &'static str,
    v: f64,
    ok: bool,
    range: &'static str,
    why: &'static str,
) -> Result<(), MotionError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(MotionError::Parameter {
            name,
            value: v,
            range,
            why,
        })
    }
}

/// Checks a record scale factor: finite and > 0.
pub fn check_scale(scale: f64) -> Result<(), MotionError> {
    check_param(
        "scale",
        scale,
        scale > 0.0,
        "(0, ∞), finite",
        "the factor multiplies the record's amplitude; a sign flip or zero is not a scaling",
    )
}

/// Where a base motion comes from (prototype units).
#[derive(Debug, Clone, PartialEq)]
pub enum MotionSource {
    /// The paper's input or the resonance input.
    RampedSine(RampedSine),
    /// A recorded earthquake.
    Record(GroundMotion),
    /// A broadband multisine (transfer-function measurements).
    Multisine(Multisine),
}

impl MotionSource {
    fn accel_m_s2(&self, t_s: f64) -> f64 {
        match self {
            Self::RampedSine(s) => s.accel_m_s2(t_s),
            Self::Record(r) => r.accel_m_s2(t_s),
            Self::Multisine(m) => m.accel_m_s2(t_s),
        }
    }

    fn velocity_m_s(&self, t_s: f64) -> f64 {
        match self {
            Self::RampedSine(s) => s.velocity_m_s(t_s),
            Self::Record(r) => r.velocity_m_s(t_s),
            Self::Multisine(m) => m.velocity_m_s(t_s),
        }
    }

    fn duration_s(&self) -> f64 {
        match self {
            Self::RampedSine(s) => s.duration_s(),
            Self::Record(r) => r.duration_s(),
            Self::Multisine(m) => m.duration_s(),
        }
    }
}

/// A validated base motion in model units: the base wall's acceleration and velocity
/// along x as functions of model time (module doc for the scaling).
#[derive(Debug, Clone, PartialEq)]
pub struct BaseMotion {
    source: MotionSource,
    scale: f64,
    g_level: f64,
}

impl BaseMotion {
    /// A motion from `source` scaled by `scale` (finite, > 0) at g-level `g_level`
    /// (N in [1, 1000]). `scale` multiplies the source as it is: a [`GroundMotion`] built
    /// with a scale of its own is scaled again.
    pub fn new(source: MotionSource, scale: f64, g_level: f64) -> Result<Self, MotionError> {
        check_scale(scale)?;
        if !(g_level.is_finite() && (1.0..=MAX_G_LEVEL).contains(&g_level)) {
            return Err(MotionError::Parameter {
                name: "g_level",
                value: g_level,
                range: "[1, 1000]",
                why: "the centrifuge factor N: 1 is a 1 g test, centrifuges stay below 1000 g",
            });
        }
        if let MotionSource::RampedSine(s) = &source {
            s.validate()?;
        }
        Ok(Self {
            source,
            scale,
            g_level,
        })
    }

    /// The source (prototype units).
    pub fn source(&self) -> &MotionSource {
        &self.source
    }

    /// The scale factor.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The centrifuge factor N.
    pub fn g_level(&self) -> f64 {
        self.g_level
    }

    /// Model duration T_p/N, s.
    pub fn duration_model_s(&self) -> f64 {
        self.source.duration_s() / self.g_level
    }

    /// Base acceleration, m/s², at model time `t_model_s`: N·s·a_p(N·t_m).
    pub fn accel_model_m_s2(&self, t_model_s: f64) -> f64 {
        self.g_level * self.scale * self.source.accel_m_s2(self.g_level * t_model_s)
    }

    /// Base velocity, m/s, at model time `t_model_s`: s·v_p(N·t_m).
    pub fn velocity_model_m_s(&self, t_model_s: f64) -> f64 {
        self.scale * self.source.velocity_m_s(self.g_level * t_model_s)
    }

    /// Base acceleration, m/s², at prototype time `t_s` (for reporting).
    pub fn accel_prototype_m_s2(&self, t_s: f64) -> f64 {
        self.scale * self.source.accel_m_s2(t_s)
    }

    /// Base velocity, m/s, at prototype time `t_s` (for reporting).
    pub fn velocity_prototype_m_s(&self, t_s: f64) -> f64 {
        self.scale * self.source.velocity_m_s(t_s)
    }
}
