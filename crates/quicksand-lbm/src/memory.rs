//! The per-node arrays (populations, ψ, flags, owners, densities) on transparent huge
//! pages where the operating system offers them.
//!
//! Linux backs anonymous memory with 2 MiB pages only where a range asks for them
//! (`madvise(MADV_HUGEPAGE)`) when transparent huge pages are in `madvise` mode, the
//! default of many distributions and of the machine of session 31 (README,
//! *Performance*); with 4 KiB pages the step's scattered accesses (the bounce-back
//! staging reads and writes 15 arrays at each boundary node) miss the TLB. Advised
//! before the first touch, the kernel hands out huge pages at the first write. Elsewhere
//! (THP `always` or `never`, other systems) the advice changes nothing; an error (a kernel
//! without THP) leaves the usual pages. No value depends on it.

/// `len` copies of `value`, in memory advised for huge pages before it is written.
pub(crate) fn node_vec<T: Clone>(len: usize, value: T) -> Vec<T> {
    let mut v: Vec<T> = Vec::with_capacity(len);
    advise_huge_pages(
        v.as_mut_ptr().cast::<u8>(),
        v.capacity() * std::mem::size_of::<T>(),
    );
    v.resize(len, value);
    v
}

#[cfg(target_os = "linux")]
fn advise_huge_pages(ptr: *mut u8, bytes: usize) {
    // SAFETY: sysconf reads a constant of the system.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    let Ok(page) = usize::try_from(page) else {
        return;
    };
    if page == 0 {
        return;
    }
    // The whole pages inside the allocation (madvise wants a page-aligned start).
    let start = (ptr as usize).next_multiple_of(page);
    let end = (ptr as usize + bytes) / page * page;
    if end > start {
        // SAFETY: the range lies inside this allocation; MADV_HUGEPAGE changes only how
        // the kernel backs it, not its contents. The result is ignored: without the
        // advice the memory is the same, on smaller pages.
        let _ =
            unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_ptr: *mut u8, _bytes: usize) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_vec_holds_the_values() {
        for len in [0, 1, 1000, 3 << 20] {
            let v = node_vec(len, 2.5f32);
            assert_eq!(v.len(), len);
            assert!(v.iter().all(|&x| x == 2.5));
        }
    }
}
