//! Shared by the run-level and study tests: a tiny scenario that runs in about a second,
//! the comparison of two run directories' outputs, and synthetic study members.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use quicksand_scenario::config::{builtin, Config};
use quicksand_scenario::output::series::names;
use quicksand_scenario::run::{self, Control, RunError};

/// The demo's physics on a 22 × 22 × 48 lattice with 20 grains, one probe, 5 equilibration
/// steps and 19 shaking steps (probes every 2 steps, checkpoints every 6, VTK every 6).
/// τ = 1 (the demo's is 0.79) fixes the time step these step counts are written for.
pub fn tiny() -> Config {
    let mut c = builtin::demo(1.0);
    c.name = "tiny".into();
    c.fluid.tau = 1.0;
    // The cheap vapour bubbles when a test desaturates it (the demo's gas needs bubbles
    // of >= 10 nodes; its tiny runs are tests/gas_bubbles.rs).
    c.bubbles.kind = "vapour".into();
    c.bubbles.top_pressure = "laplace".into();
    c.bubbles.depths_m_prototype = Vec::new();
    c.domain.nodes = [22, 22, 48];
    c.grains.count = 20;
    c.run.equilibration_steps = 5;
    // One LBM step is 30 × 2.3148e-5 s = 6.944e-4 prototype seconds.
    c.run.duration_s = Some(0.0125);
    c.probes.depths_m_prototype = vec![0.3];
    c.probes.interval_s_prototype = 0.0014;
    c.output.checkpoint_interval_s = 0.004;
    c.output.checkpoints_kept = 3;
    c.output.vtk_interval_s = 0.004;
    c.output.figures = false;
    c
}

/// Shaking steps of [`tiny`].
pub const TINY_STEPS: u64 = 19;

/// A [`tiny`] run in a fresh directory `name`, stopped after 3 shaking steps (its first
/// checkpoint and sample rows written).
pub fn stopped_after_3_steps(name: &str) -> PathBuf {
    let dir = tmp_dir(name);
    let r = tiny_stopped_after(&dir, 3);
    assert!(
        matches!(r, Err(RunError::Interrupted { step: 3, .. })),
        "{r:?}"
    );
    dir
}

/// A [`tiny`] run into `dir`, asked to stop after `steps` shaking steps.
pub fn tiny_stopped_after(dir: &Path, steps: u64) -> Result<run::ScenarioSummary, RunError> {
    run::run_with_control(
        &tiny(),
        dir,
        &mut |_| {},
        &Control {
            stop: None,
            stop_after_steps: Some(steps),
        },
    )
}

/// A fresh directory under the system's temporary folder.
pub fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qs-run-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

/// Every file of `series/` and `vtk/`, by relative path. The one value that is not a
/// result — `health.csv`'s throughput column, LBM steps per wall-clock second — is cut.
pub fn outputs(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut m = BTreeMap::new();
    for sub in ["series", "vtk"] {
        let Ok(rd) = fs::read_dir(dir.join(sub)) else {
            continue;
        };
        for e in rd {
            let p = e.unwrap().path();
            let name = format!("{sub}/{}", p.file_name().unwrap().to_string_lossy());
            let mut bytes = fs::read(&p).unwrap();
            if name == "series/health.csv" {
                bytes = without_column(&bytes, names::LBM_STEPS_PER_S);
            }
            m.insert(name, bytes);
        }
    }
    m
}

fn without_column(csv: &[u8], column: &str) -> Vec<u8> {
    let text = String::from_utf8(csv.to_vec()).unwrap();
    let header = text.lines().next().unwrap();
    let i = header
        .split(',')
        .position(|h| h.starts_with(&format!("{column} [")))
        .unwrap_or_else(|| panic!("no {column} in {header}"));
    let mut out = String::new();
    for line in text.lines() {
        let cells: Vec<&str> = line
            .split(',')
            .enumerate()
            .filter(|(k, _)| *k != i)
            .map(|(_, c)| c)
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out.into_bytes()
}

/// Asserts that two run directories wrote the same outputs, naming the first difference.
pub fn assert_same_outputs(a: &Path, b: &Path) {
    let (oa, ob) = (outputs(a), outputs(b));
    assert!(oa.len() >= 11, "{} holds only {:?}", a.display(), oa.keys());
    assert_eq!(
        oa.keys().collect::<Vec<_>>(),
        ob.keys().collect::<Vec<_>>(),
        "the file sets differ"
    );
    for (name, bytes) in &oa {
        let other = &ob[name];
        if bytes != other {
            let (ta, tb) = (
                String::from_utf8_lossy(bytes),
                String::from_utf8_lossy(other),
            );
            let line = ta
                .lines()
                .zip(tb.lines())
                .position(|(x, y)| x != y)
                .map(|i| {
                    format!(
                        "line {}: {:?} vs {:?}",
                        i + 1,
                        ta.lines().nth(i),
                        tb.lines().nth(i)
                    )
                })
                .unwrap_or_else(|| {
                    format!("{} vs {} lines", ta.lines().count(), tb.lines().count())
                });
            panic!(
                "{name} differs between {} and {}: {line}",
                a.display(),
                b.display()
            );
        }
    }
}

/// Data rows of `series/<stem>.csv`.
pub fn rows(dir: &Path, stem: &str) -> usize {
    let text = fs::read_to_string(dir.join("series").join(format!("{stem}.csv"))).unwrap();
    text.lines().count() - 1
}

/// Flips one bit in the middle of a file (inside a checkpoint's payload).
pub fn flip_a_bit(path: &Path) {
    let mut b = fs::read(path).unwrap();
    let i = b.len() / 2;
    b[i] ^= 0x10;
    fs::write(path, b).unwrap();
}

// --- Synthetic study members (study tests) ---

use quicksand_scenario::run::{FluidState, ProbeSummary, ScenarioSummary};
use quicksand_scenario::study::MemberOutcome;

pub const DEPTHS: [f64; 3] = [0.6, 1.5, 2.4];

/// A finished scenario at target saturation `s` with peak r_u `ru` per depth and a final
/// settlement (m).
pub fn done(s: f64, ru: [f64; 3], settlement_m: f64) -> MemberOutcome {
    let config = builtin::demo(s);
    let summary = ScenarioSummary {
        name: config.name.clone(),
        target_saturation: s,
        achieved_saturation: s,
        saturation_drift_before_shaking: 0.0,
        final_saturation: s,
        wall_s: 1.0,
        lbm_steps: 100,
        probes: DEPTHS
            .iter()
            .zip(ru)
            .map(|(&d, r)| ProbeSummary {
                depth_m: d,
                peak_ru: r,
                min_effective_stress_ratio: 1.0 - r,
                min_coordination_number: 4.5,
                final_settlement_m: settlement_m,
                peak_accel_g: 0.2,
                initial_effective_stress_kpa: 10.0 * d,
            })
            .collect(),
        final_settlement_m: settlement_m,
        mass_drift: 0.0,
        forcing: "guo".into(),
        collision: "trt".into(),
        fluid: FluidState {
            rho_liquid: 2.0,
            rho_vapor: 0.1,
            surface_tension_lu: 0.05,
            rho_top: 2.0,
            rho_wall: 2.0,
        },
        bubbles: usize::from(s < 1.0),
        grains: 450,
        small_strain: None,
    };
    MemberOutcome {
        dir: config.name.clone(),
        config,
        wall_s: 1.0,
        result: Ok(summary),
    }
}

pub fn failed(s: f64) -> MemberOutcome {
    let config = builtin::demo(s);
    MemberOutcome {
        dir: config.name.clone(),
        config,
        wall_s: 0.5,
        result: Err("unstable at LBM step 7 (prototype t = 0.0100 s): test".into()),
    }
}
