//! Invariant: the same configuration on the same thread count gives byte-identical series
//! and VTK files (the throughput column excepted), run twice in one process; and checking
//! health at every step instead of every 50 changes nothing (moments are only recorded,
//! never fed back into the populations).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common::{assert_same_outputs, tiny, tmp_dir};
use quicksand_scenario::run;

fn first() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = tmp_dir("determinism-a");
        run::run(&tiny(), &d, &mut |_| {}).unwrap();
        d
    })
}

#[test]
fn the_same_configuration_twice_gives_identical_series() {
    let d = tmp_dir("determinism-b");
    run::run(&tiny(), &d, &mut |_| {}).unwrap();
    assert_same_outputs(first(), &d);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn health_checks_every_step_do_not_change_the_results() {
    let mut cfg = tiny();
    assert_eq!(cfg.run.health_interval_steps, 50);
    cfg.run.health_interval_steps = 1;
    let d = tmp_dir("determinism-health");
    run::run(&cfg, &d, &mut |_| {}).unwrap();
    assert_same_outputs(first(), &d);
    let _ = std::fs::remove_dir_all(&d);
}
