//! `quicksand list` and `quicksand show NAME [--json]`.

use anyhow::{bail, Context};
use quicksand_scenario::config::{
    builtin, derived, load_str, render_commented, Config, ConfigError,
};
use quicksand_scenario::run;

/// A built-in scenario by name, or a TOML file, with `--set` overrides applied.
pub fn resolve(name: &str, sets: &[String]) -> anyhow::Result<Config> {
    if let Some(cfg) = builtin::scenario(name) {
        // Built-ins go through the same loader, so that overrides are checked the same way.
        let text = toml::to_string(&cfg).expect("a config serialises");
        return Ok(load_str(&text, sets)?);
    }
    if name.ends_with(".toml") || std::path::Path::new(name).exists() {
        let text = std::fs::read_to_string(name).with_context(|| format!("reading {name}"))?;
        return load_str(&text, sets).with_context(|| format!("in {name}"));
    }
    if builtin::study(name).is_some() {
        bail!("{name:?} is a study: use `quicksand study {name}`");
    }
    Err(ConfigError::UnknownBuiltin {
        name: name.to_string(),
        available: builtin::all_names(),
    }
    .into())
}

pub fn list() {
    println!("studies:");
    for (n, d, members) in builtin::STUDIES {
        println!("  {n:<12} {d} [{}]", members.join(", "));
    }
    println!("scenarios:");
    for (n, d) in builtin::SCENARIOS {
        println!("  {n:<12} {d}");
    }
}

/// Note given under `derived` when no measurement was made.
const NOT_MEASURED: &str = "not measured: `show NAME --json --measure` times a few coupled \
    steps of this scenario and projects ms_per_step and projected_hours from them; \
    `quicksand bench coupled --paper` gives the bench's projection of the paper case";

pub fn show(name: &str, sets: &[String], json: bool, measure: Option<usize>) -> anyhow::Result<()> {
    let cfg = resolve(name, sets)?;
    let measured = match measure {
        Some(steps) => {
            eprintln!("{}: timing {steps} coupled steps…", cfg.name);
            Some(run::measure::measure(&cfg, steps).context("--measure")?)
        }
        None => None,
    };
    if json {
        let d = derived::derive(&cfg)?;
        for w in &d.warnings {
            eprintln!("warning: {w}");
        }
        let mut v = serde_json::to_value(&cfg)?;
        v["derived"] = serde_json::to_value(&d)?;
        match &measured {
            Some(m) => {
                v["derived"]["ms_per_step"] = m.ms_per_step.into();
                v["derived"]["projected_hours"] = m.projected_hours.into();
                v["derived"]["measurement"] = serde_json::to_value(m)?;
            }
            None => {
                v["derived"]["ms_per_step"] = serde_json::Value::Null;
                v["derived"]["projected_hours"] = serde_json::Value::Null;
                v["derived"]["projection_note"] = NOT_MEASURED.into();
            }
        }
        v["warnings"] = serde_json::to_value(&d.warnings)?;
        println!("{v}");
    } else {
        print!("{}", render_commented(&cfg));
        if let Some(m) = &measured {
            eprintln!(
                "{}: {:.1} ms per LBM step, {} steps: projected {:.2} h ({})",
                cfg.name,
                m.ms_per_step,
                m.lbm_steps + m.equilibration_steps,
                m.projected_hours,
                m.method
            );
        }
    }
    Ok(())
}
