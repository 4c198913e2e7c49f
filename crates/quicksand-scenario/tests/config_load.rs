//! Invariant: configuration loading rejects unknown keys with the nearest valid key,
//! range-checks every value with a message naming key and allowed range, applies
//! `--set` overrides, and `show`'s commented TOML loads back to the same configuration.

use quicksand_scenario::config::{
    builtin, derived, load_str, render_commented, Config, ConfigError,
};

#[test]
fn every_builtin_round_trips_through_its_commented_toml() {
    for (name, _) in builtin::SCENARIOS {
        let cfg = builtin::scenario(name).unwrap();
        let text = render_commented(&cfg);
        let back = load_str(&text, &[]).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back, cfg, "{name}");
    }
}

#[test]
fn every_key_has_a_comment() {
    let text = render_commented(&Config::default());
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if l.contains(" = ") && !l.starts_with('#') {
            let prev = lines[i - 1];
            assert!(
                prev.starts_with("# ") && prev.len() > 4,
                "key without comment: {l}"
            );
        }
    }
}

#[test]
fn unknown_key_suggests_the_nearest() {
    let e = load_str("[contact]\nkn = 1e6\n", &[]).unwrap_err();
    assert_eq!(
        e,
        ConfigError::UnknownKey {
            key: "contact.kn".into(),
            suggestion: Some("contact.kn_n_m".into())
        }
    );
    let e = load_str("[fluid]\ntua = 1.0\n", &[]).unwrap_err();
    assert!(e.to_string().contains("did you mean `fluid.tau`"), "{e}");
    let e = load_str("[fluids]\ntau = 1.0\n", &[]).unwrap_err();
    assert!(e.to_string().contains("did you mean `fluid`"), "{e}");
    // A key of another section is pointed to its section.
    let e = load_str("[fluid]\nfriction = 0.5\n", &[]).unwrap_err();
    assert!(e.to_string().contains("contact.friction"), "{e}");
}

#[test]
fn values_out_of_range_name_key_and_range() {
    let e = load_str("[fluid]\ntau = 0.5\n", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("fluid.tau") && e.contains("> 0.5"), "{e}");
    let e = load_str("[multiphase]\ng = -3.0\n", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("multiphase.g") && e.contains("< -4"), "{e}");
    let e = load_str("[grains]\nd_min_m = -1.0\n", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("grains.d_min_m") && e.contains("> 0"), "{e}");
    let e = load_str("[fluid]\nlattice = \"d2q9\"\n", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fluid.lattice") && e.contains("d3q15 | d3q19 | d3q27"),
        "{e}"
    );
    let e = load_str("[bubbles]\ntop_pressure = \"open\"\n", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bubbles.top_pressure") && e.contains("laplace | coexistence"),
        "{e}"
    );
}

#[test]
fn reliability_keys_are_range_checked() {
    for (text, key, range) in [
        ("[run]\nmach_limit = 0.0\n", "run.mach_limit", "(0, 1]"),
        ("[run]\nmach_limit = 1.5\n", "run.mach_limit", "(0, 1]"),
        (
            "[run]\nhealth_interval_steps = 0\n",
            "run.health_interval_steps",
            ">= 1",
        ),
        (
            "[output]\ncheckpoints_kept = 0\n",
            "output.checkpoints_kept",
            ">= 1",
        ),
        (
            "[output]\ncheckpoint_interval_s = -1.0\n",
            "output.checkpoint_interval_s",
            "[0, 1000000]",
        ),
        (
            "[run]\nthreads = 1025\n",
            "run.threads = 1025",
            "0 (all cores) to 1024",
        ),
        (
            "[run]\nthreads = -1\n",
            "run.threads = -1",
            "0 (all cores) to 1024",
        ),
    ] {
        let e = load_str(text, &[]).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(range), "{text}: {e}");
    }
}

#[test]
fn syntax_and_type_errors_give_line_and_column() {
    let e = load_str("[fluid]\ntau = \n", &[]).unwrap_err().to_string();
    assert!(e.contains("line 2"), "{e}");
    let e = load_str("[fluid]\n\ntau = \"one\"\n", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 3"), "{e}");
}

#[test]
fn set_overrides_any_key() {
    let c = load_str(
        "",
        &[
            "fluid.tau=0.8".into(),
            "bubbles.target_saturation=0.92".into(),
            "name=\"x\"".into(),
        ],
    )
    .unwrap();
    assert_eq!(c.fluid.tau, 0.8);
    assert_eq!(c.bubbles.target_saturation, 0.92);
    assert_eq!(c.name, "x");
    let c = load_str(
        "",
        &[
            "motion.kind=record".into(),
            "motion.record=builtin:elcentro-1940-180".into(),
        ],
    )
    .unwrap();
    assert_eq!(c.motion.kind, "record");
    let e = load_str("", &["contact.kn=5".into()]).unwrap_err();
    assert!(e.to_string().contains("contact.kn_n_m"), "{e}");
    assert!(matches!(
        load_str("", &["fluid.tau".into()]),
        Err(ConfigError::BadSet(_))
    ));
}

#[test]
fn paper_derived_quantities() {
    let d = derived::derive(&builtin::paper(1.0)).unwrap();
    assert_eq!(d.lattice, [103, 103, 480]);
    // 6 mm mean grains at δx = 50 mm / 103: 12.36 nodes per diameter (paper: ~12.5).
    assert!((d.nodes_per_diameter - 12.36).abs() < 0.01);
    // δt = c_s² (τ − ½) δx² / ν with ν = 5e-3 m²/s, τ = 1.
    let dt = (1.0 / 3.0) * 0.5 * (0.05f64 / 103.0).powi(2) / 5e-3;
    assert!((d.dt_lbm_s - dt).abs() < 1e-12 * dt);
    assert!(d.dt_dem_s <= 0.2 * d.dem_critical_step_s * (1.0 + 1e-12));
    assert!(d.lattice_mach_max < 0.05);
    for (name, _) in builtin::SCENARIOS {
        derived::derive(&builtin::scenario(name).unwrap())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
