//! Invariant: a checkpoint whose container is sound (valid header and CRC-32) but whose
//! payload was cut short, extended with garbage, or replaced by random bytes is refused by
//! `run::resume` with an error naming the file — the run-state, coupling, fluid and grain
//! decoders all fail cleanly, never panic, and leave the series untouched.

use std::fs;

use crate::common::stopped_after_3_steps;
use quicksand_scenario::checkpoint::{checkpoint_path, encode, read_verified};
use quicksand_scenario::run::{self, Control};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

#[test]
fn damaged_payloads_in_sound_containers_are_refused() {
    let dir = stopped_after_3_steps("damaged-payload");
    let path = checkpoint_path(&dir, 3);
    let payload = read_verified(&path).unwrap();
    let ru = fs::read(dir.join("series/ru.csv")).unwrap();
    let mut rng = Pcg64::seed_from_u64(8);
    let mut cases: Vec<Vec<u8>> = Vec::new();
    // Cuts: at the start, in the run state, and spread over the system's state.
    for cut in [0, 1, 7, 40, 200, 5000, 9000, payload.len() - 1] {
        cases.push(payload[..cut].to_vec());
    }
    for _ in 0..24 {
        cases.push(payload[..rng.gen_range(0..payload.len())].to_vec());
    }
    let mut extended = payload.clone();
    extended.extend_from_slice(b"garbage");
    cases.push(extended);
    for _ in 0..4 {
        let n = rng.gen_range(0..4096);
        cases.push((0..n).map(|_| rng.gen()).collect());
    }
    for (i, bad) in cases.iter().enumerate() {
        fs::write(&path, encode(bad)).unwrap();
        let msg = run::resume(&dir, &mut |_| {}, &Control::default())
            .expect_err("a damaged payload is refused")
            .to_string();
        assert!(
            msg.contains("no valid checkpoint") && msg.contains("ckpt_000000000003.qsck"),
            "case {i} ({} bytes): {msg}",
            bad.len()
        );
    }
    assert_eq!(fs::read(dir.join("series/ru.csv")).unwrap(), ru);
    // The intact payload still resumes.
    fs::write(&path, encode(&payload)).unwrap();
    run::resume(&dir, &mut |_| {}, &Control::default()).unwrap();
    let _ = fs::remove_dir_all(&dir);
}
