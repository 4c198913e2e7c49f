//! The run-directory lock: one process at a time writes into a run directory (SPEC §8:
//! output written so far is never lost). Two `quicksand run` (or `--resume`) processes on
//! the same directory would interleave series rows, prune each other's checkpoints and
//! cut each other's series back; the second one is refused before it writes anything.
//!
//! The lock is the kernel's advisory lock on `DIR/.lock` (`flock` on Linux, through
//! [`std::fs::File::try_lock`]), held by the open file for the lifetime of the run. The
//! kernel releases it when the process ends in any way — a crash, `kill -9`, a power cut
//! of a network client — so there is no stale lock to clean up: the `.lock` file that
//! stays behind is harmless and is reused by the next run. The file holds the pid and
//! host of the process that holds the lock, for the refusal's message only. It is never
//! deleted: deleting it while another process has it open would let two processes hold
//! locks on two different files of the same name.
//!
//! A child process holds a copy of every open file of its parent from the fork until it
//! executes its program (close-on-exec closes it only then), this lock's file included:
//! while any thread of the process spawns one, a lock just released is still held, and
//! taking it again at once fails. So the runs spawn nothing (`git_revision` reads the
//! repository's files); a process that releases and re-takes a directory's lock while
//! it spawns children (tests of the command line run it as a child: they hold no lock
//! themselves) would have to wait for them.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{ErrorKind, Read, Write};
use std::path::Path;

use super::RunError;

/// The lock file's name inside a run directory.
pub const LOCK_FILE: &str = ".lock";

/// Holds a run directory's lock until dropped.
#[derive(Debug)]
pub(crate) struct RunLock {
    _file: File,
}

impl RunLock {
    /// Takes the lock of run directory `dir` (which must exist), or says who holds it.
    /// Returns a warning instead of the lock where the file system has no locks.
    pub(crate) fn acquire(dir: &Path) -> Result<(Option<Self>, Option<String>), RunError> {
        let path = dir.join(LOCK_FILE);
        let io = |e: std::io::Error| {
            RunError::Setup(format!(
                "cannot lock the run directory {}: {}: {e}",
                dir.display(),
                path.display()
            ))
        };
        // Not truncated on open: the holder's pid is in it until the lock is ours.
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                return Err(RunError::Locked {
                    dir: dir.to_path_buf(),
                    holder: holder.trim().to_string(),
                });
            }
            Err(TryLockError::Error(e)) if e.kind() == ErrorKind::Unsupported => {
                return Ok((
                    None,
                    Some(format!(
                        "the file system of {} does not support file locks: nothing stops a second \
                         process from writing into this run directory at the same time",
                        dir.display()
                    )),
                ));
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        file.set_len(0).map_err(io)?;
        let me = format!("pid {} on {}\n", std::process::id(), super::host());
        file.write_all(me.as_bytes()).map_err(io)?;
        Ok((Some(Self { _file: file }), None))
    }
}
