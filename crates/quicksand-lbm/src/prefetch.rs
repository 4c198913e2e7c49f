//! Software prefetch of short runs of memory: the passes over rows near solids read ~30
//! streams of a row's length each, too short and too many for the hardware prefetchers,
//! so they ask for the next row's lines while working on this one.

/// Asks for the cache lines of `len` values of `V` from `p` (a hint: no memory is
/// accessed, so any address is allowed; a no-op off x86-64).
#[inline(always)]
pub fn prefetch_lines<V>(p: *const V, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let step = (64 / std::mem::size_of::<V>().max(1)).max(1);
        let mut k = 0;
        while k < len {
            // SAFETY: a prefetch does not access memory; the address is only computed.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(k).cast::<i8>()) };
            k += step;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, len);
}
