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

/// The size in bytes of cpu 0's last-level cache (Linux: the highest `level` among
/// `/sys/devices/system/cpu/cpu0/cache/index*`), read once; `None` where not found. One
/// cache's size: where the cores share several (chiplets), the total is larger.
pub(crate) fn last_level_cache_bytes() -> Option<usize> {
    static BYTES: std::sync::OnceLock<Option<usize>> = std::sync::OnceLock::new();
    *BYTES.get_or_init(read_last_level_cache)
}

fn read_last_level_cache() -> Option<usize> {
    let dir = std::path::Path::new("/sys/devices/system/cpu/cpu0/cache");
    let mut best: Option<(u32, usize)> = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let read = |name: &str| std::fs::read_to_string(entry.path().join(name)).ok();
        let (Some(level), Some(size)) = (read("level"), read("size")) else {
            continue;
        };
        let (Ok(level), Some(bytes)) = (level.trim().parse::<u32>(), cache_size(&size)) else {
            continue;
        };
        if best.is_none_or(|(l, _)| level > l) {
            best = Some((level, bytes));
        }
    }
    best.map(|(_, bytes)| bytes)
}

/// A sysfs cache size ("32768K", "2M", "512") in bytes.
fn cache_size(s: &str) -> Option<usize> {
    let s = s.trim();
    let (digits, unit) = match s.strip_suffix('K') {
        Some(d) => (d, 1 << 10),
        None => match s.strip_suffix('M') {
            Some(d) => (d, 1 << 20),
            None => (s, 1),
        },
    };
    digits.parse::<usize>().ok()?.checked_mul(unit)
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
    fn cache_sizes_parse() {
        assert_eq!(cache_size("32768K\n"), Some(32 << 20));
        assert_eq!(cache_size("2M"), Some(2 << 20));
        assert_eq!(cache_size("512"), Some(512));
        assert_eq!(cache_size("lots"), None);
    }

    #[test]
    fn node_vec_holds_the_values() {
        for len in [0, 1, 1000, 3 << 20] {
            let v = node_vec(len, 2.5f32);
            assert_eq!(v.len(), len);
            assert!(v.iter().all(|&x| x == 2.5));
        }
    }
}
