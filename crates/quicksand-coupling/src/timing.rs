//! Wall-clock time per named stage of the coupled step (SPEC §7: `bench coupled` split).

use std::time::Instant;

/// Accumulated seconds per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// The fluid passes (stream–collide, ψ) less the bounce-back staging in them.
    pub lbm: f64,
    /// Staging the bounce-back links, both stagings of the step, with the momentum
    /// exchange summed in the first and, for wetting grains, the Shan–Chen solid force
    /// (the rows' time inside the fluid passes over the thread count).
    pub bounce_back: f64,
    /// Ownership map, covered and uncovered nodes.
    pub mapping: f64,
    /// The force assembly and, for neutral wetting, the Shan–Chen solid force's own pass
    /// (`link_pass::shan_chen`); the rest is summed in the staging (`bounce_back`).
    pub momentum_exchange: f64,
    /// DEM sub-steps (and the unit conversions around them).
    pub dem: f64,
}

impl StageTimes {
    /// Coupling plus DEM time over fluid time.
    pub fn coupling_fraction(&self) -> f64 {
        (self.mapping + self.bounce_back + self.momentum_exchange + self.dem) / self.lbm
    }

    /// Sum of all stages, s.
    pub fn total(&self) -> f64 {
        self.lbm + self.bounce_back + self.mapping + self.momentum_exchange + self.dem
    }
}

/// Runs `f`, adding its wall time to `*acc`.
#[inline]
pub(crate) fn timed<R>(acc: &mut f64, f: impl FnOnce() -> R) -> R {
    let t = Instant::now();
    let r = f();
    *acc += t.elapsed().as_secs_f64();
    r
}
