//! Invariant: a run's results do not depend on `run.threads` (SPEC §7). The tiny scenario
//! run with one worker thread and with two writes byte-identical series and VTK files
//! (health.csv's wall-clock throughput column excepted), and run.json records the thread
//! count each actually used.
//!
//! Bit-identity, not a round-off tolerance, is what holds and so what is asserted: every
//! reduction of the coupled step is ordered independently of the thread count (the fluid
//! kernel writes each node from its own neighbourhood; forces on a grain and probe
//! averages are summed in a fixed order; the DEM's per-grain sums likewise — see the
//! lbm, dem and coupling crates' own thread_count_determinism tests). A difference here
//! is a new order-dependent reduction to find, not round-off to tolerate.

use std::path::Path;

use crate::common::{assert_same_outputs, tiny, tmp_dir};
use quicksand_scenario::run;

fn run_with(threads: usize, name: &str) -> std::path::PathBuf {
    let mut cfg = tiny();
    cfg.run.threads = threads;
    let d = tmp_dir(name);
    run::run(&cfg, &d, &mut |_| {}).unwrap();
    d
}

fn threads_recorded(dir: &Path) -> u64 {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    v["threads"].as_u64().expect("run.json holds threads")
}

#[test]
fn one_and_two_threads_write_identical_series() {
    let one = run_with(1, "threads-1");
    let two = run_with(2, "threads-2");
    assert_eq!(threads_recorded(&one), 1);
    assert_eq!(threads_recorded(&two), 2);
    assert_same_outputs(&one, &two);
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}
