//! A cheap tick counter for the staging's per-row timing (the coupled step's split,
//! `bounce_back` against `lbm`): every row near a solid is timed in the ψ pass (twice)
//! and in the step (once), six clock reads per row, about 74 000 per step of `bench
//! coupled`. `Instant::now` costs ~36 ns a read on the session-24 machine (a KVM guest,
//! clock source tsc, through the vDSO; 73 ns for a `now` + `elapsed` pair, 10⁷ pairs)
//! against ~12 ns for `rdtsc` (25 ns a pair): ~2.7 ms of a ~93 ms one-thread step in
//! clock reads, ~0.9 ms with it.
//!
//! On x86-64 with an invariant TSC (CPUID 0x8000_0007, EDX bit 8: constant rate, not
//! stopped in sleep states) the ticks are the TSC's, converted to seconds with the rate
//! measured between the first read and the conversion against `Instant` (so the longer
//! the process has run, the better the rate: a 1 ms span gives it to ~10⁻⁶ of the
//! `Instant` resolution's share); elsewhere they are nanoseconds of `Instant`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::LazyLock;
use std::time::Instant;

/// The first read: where the rate of the TSC is measured from.
struct Epoch {
    at: Instant,
    tsc: u64,
    /// Whether the ticks are the TSC's (invariant TSC), else `Instant` nanoseconds.
    tsc_ticks: bool,
}

static EPOCH: LazyLock<Epoch> = LazyLock::new(|| {
    let tsc_ticks = invariant_tsc();
    Epoch {
        at: Instant::now(),
        tsc: if tsc_ticks { tsc() } else { 0 },
        tsc_ticks,
    }
});

#[cfg(target_arch = "x86_64")]
fn invariant_tsc() -> bool {
    use std::arch::x86_64::__cpuid;
    // Leaf 0x8000_0000 gives the highest extended leaf, asked before leaf 0x8000_0007.
    __cpuid(0x8000_0000).eax >= 0x8000_0007 && __cpuid(0x8000_0007).edx & (1 << 8) != 0
}

#[cfg(not(target_arch = "x86_64"))]
fn invariant_tsc() -> bool {
    false
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn tsc() -> u64 {
    // SAFETY: RDTSC exists on every x86-64 CPU.
    unsafe { std::arch::x86_64::_rdtsc() }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn tsc() -> u64 {
    0
}

/// Now, in ticks (differences of two reads are durations; [`seconds`] converts them).
#[inline(always)]
pub(crate) fn ticks() -> u64 {
    let e = &*EPOCH;
    if e.tsc_ticks {
        tsc()
    } else {
        e.at.elapsed().as_nanos() as u64
    }
}

/// The ticks since the read `t` (0 if a task moved to a core whose TSC is behind).
#[inline(always)]
pub(crate) fn since(t: u64) -> u64 {
    ticks().saturating_sub(t)
}

/// A duration of `ticks` in seconds.
pub(crate) fn seconds(ticks: u64) -> f64 {
    let e = &*EPOCH;
    if !e.tsc_ticks {
        return ticks as f64 * 1e-9;
    }
    let span = tsc().saturating_sub(e.tsc);
    if span == 0 {
        return 0.0;
    }
    ticks as f64 * e.at.elapsed().as_secs_f64() / span as f64
}

/// A thread-summed busy time in ticks, added to by the tasks of a pass.
#[derive(Debug, Default)]
pub(crate) struct Busy(AtomicU64);

impl Busy {
    /// Adds `ticks`.
    #[inline]
    pub(crate) fn add(&self, ticks: u64) {
        self.0.fetch_add(ticks, Ordering::Relaxed);
    }

    /// The time so far, s.
    pub(crate) fn seconds(&self) -> f64 {
        seconds(self.0.load(Ordering::Relaxed))
    }
}

#[cfg(test)]
mod tests {
    use super::{seconds, ticks};
    use std::time::{Duration, Instant};

    /// A 200 ms sleep measured in ticks agrees with `Instant`: the ticks' span holds the
    /// `Instant` span (read inside it), and the TSC's rate is measured over at least the
    /// sleep, so a wrong rate or unit (ticks taken for ns: off by the TSC's rate in GHz)
    /// fails. The margins allow the test to be descheduled between paired reads (tests
    /// run beside others on two cores): 2 % of the rate (a 4 ms preemption inside
    /// `seconds` over the 200 ms span) and 50 ms between the reads.
    #[test]
    fn ticks_measure_what_instant_measures() {
        let k = ticks();
        let t = Instant::now();
        std::thread::sleep(Duration::from_millis(200));
        let dt = t.elapsed().as_secs_f64();
        let dk = ticks() - k;
        let s = seconds(dk);
        assert!(
            s >= 0.98 * dt && s <= 1.02 * dt + 0.05,
            "ticks gave {s} s, Instant {dt} s"
        );
    }
}
