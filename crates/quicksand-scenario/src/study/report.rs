//! `report.md` of a study: the settings of every scenario, the key numbers per depth, the
//! figures, and the paper's findings beside ours with their verdicts. A pure function of
//! the outcome (summaries, configurations, figure list), so that it can be tested on
//! synthetic summaries.

use std::fmt::Write;

use super::{MemberOutcome, StudyOutcome};
use crate::config::derived::{self, Derived};
use crate::config::Config;

/// The paper, as cited in the report.
pub const PAPER: &str = "Nateghi, A.; El Shamy, U. Numerical Modeling of the Effect of \
    Desaturation on Liquefaction Hazard Mitigation. Geosciences 2023, 13, 15. \
    https://doi.org/10.3390/geosciences13010015";

fn motion_text(cfg: &Config) -> String {
    let m = &cfg.motion;
    match m.kind.as_str() {
        "record" => format!("record {} × {}", m.record, m.scale),
        "multisine" => format!(
            "multisine {} g peak, {}–{} Hz (ramps {} / {} s, hold {} s)",
            m.peak_accel_g_prototype,
            m.band_hz_prototype[0],
            m.band_hz_prototype[1],
            m.ramp_up_s_prototype,
            m.ramp_down_s_prototype,
            m.hold_s_prototype,
        ),
        _ => format!(
            "ramped sine {} g, {} Hz (ramp up {} s, hold {} s, ramp down {} s){}",
            m.peak_accel_g_prototype,
            m.frequency_hz_prototype,
            m.ramp_up_s_prototype,
            m.hold_s_prototype,
            m.ramp_down_s_prototype,
            if m.scale != 1.0 {
                format!(" × {}", m.scale)
            } else {
                String::new()
            }
        ),
    }
}

/// Prototype seconds of the whole motion, if it can be built.
fn motion_duration_s(cfg: &Config) -> Option<f64> {
    derived::base_motion(cfg)
        .ok()
        .map(|m| m.duration_model_s() * cfg.domain.g_level)
}

fn cell(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".into()
    }
}

fn table(out: &mut String, header: &[String], rows: &[Vec<String>]) {
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(
        out,
        "|{}|",
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for r in rows {
        let _ = writeln!(out, "| {} |", r.join(" | "));
    }
    out.push('\n');
}

fn settings(out: &mut String, members: &[MemberOutcome]) {
    let _ = writeln!(out, "## Settings\n");
    let derived: Vec<Result<Derived, String>> = members
        .iter()
        .map(|m| derived::derive(&m.config).map_err(|e| e.to_string()))
        .collect();
    let mut header = vec!["".to_string()];
    header.extend(members.iter().map(|m| format!("`{}`", m.config.name)));
    let row = |label: &str, f: &dyn Fn(&MemberOutcome, &Derived) -> String| -> Vec<String> {
        let mut r = vec![label.to_string()];
        for (m, d) in members.iter().zip(&derived) {
            r.push(match d {
                Ok(d) => f(m, d),
                Err(e) => format!("(derived: {e})"),
            });
        }
        r
    };
    let rows = vec![
        row("grains", &|m, d| {
            let placed = m.summary().map(|s| s.grains).unwrap_or(d.grain_count);
            format!(
                "{placed}, {:.1}–{:.1} mm",
                m.config.grains.d_min_m * 1e3,
                m.config.grains.d_max_m * 1e3
            )
        }),
        row("lattice", &|m, d| {
            format!(
                "{} × {} × {}, {}, {}",
                d.lattice[0],
                d.lattice[1],
                d.lattice[2],
                m.config.fluid.lattice,
                m.config.fluid.precision
            )
        }),
        row("δx", &|_, d| {
            format!(
                "{:.4} mm ({:.1} nodes per mean diameter)",
                d.dx_m * 1e3,
                d.nodes_per_diameter
            )
        }),
        row("δt LBM (model)", &|_, d| format!("{:.3e} s", d.dt_lbm_s)),
        row("δt DEM (model)", &|_, d| {
            format!(
                "{:.3e} s ({} sub-steps; critical {:.2e} s)",
                d.dt_dem_s, d.dem_substeps, d.dem_critical_step_s
            )
        }),
        row("τ, collision, forcing", &|m, d| {
            format!(
                "{}, {}, {}",
                d.tau, m.config.fluid.collision, m.config.fluid.forcing
            )
        }),
        row("g-level", &|_, d| format!("{} g", d.g_level)),
        row("fluid", &|m, _| {
            format!(
                "{} kg/m³, {} Pa·s (model)",
                m.config.fluid.density_kg_m3, m.config.fluid.viscosity_pa_s
            )
        }),
        row("K_f, Skempton B (estimate)", &|_, d| {
            format!(
                "{:.3e} Pa, {:.2}",
                d.fluid_bulk_modulus_pa, d.skempton_b_estimate
            )
        }),
        row("S target / achieved", &|m, _| match m.summary() {
            Some(s) => format!(
                "{:.3} / {:.3} (drift before shaking {:+.4}; at the end {:.3}; {} bubble(s))",
                s.target_saturation,
                s.achieved_saturation,
                s.saturation_drift_before_shaking,
                s.final_saturation,
                s.bubbles
            ),
            None => format!("{:.3} / —", m.config.bubbles.target_saturation),
        }),
        row("motion (prototype)", &|m, _| motion_text(&m.config)),
        row("duration (prototype)", &|m, d| {
            let full = motion_duration_s(&m.config);
            let part = match full {
                Some(f) if d.duration_s_prototype + 1e-9 < f => {
                    format!(
                        " — **partial: {:.3} s of the motion's {:.2} s**",
                        d.duration_s_prototype, f
                    )
                }
                _ => String::new(),
            };
            format!(
                "{:.3} s = {} LBM steps (+ {} equilibration){part}",
                d.duration_s_prototype, d.lbm_steps, m.config.run.equilibration_steps
            )
        }),
        row("probes (depth, prototype)", &|m, _| {
            m.config
                .probes
                .depths_m_prototype
                .iter()
                .map(|z| format!("{z} m"))
                .collect::<Vec<_>>()
                .join(", ")
        }),
    ];
    table(out, &header, &rows);
    let warnings: Vec<String> = members
        .iter()
        .zip(&derived)
        .filter_map(|(m, d)| d.as_ref().ok().map(|d| (m, d)))
        .flat_map(|(m, d)| {
            d.warnings
                .iter()
                .map(move |w| format!("- `{}`: {w}", m.config.name))
        })
        .collect();
    if !warnings.is_empty() {
        let _ = writeln!(out, "Warnings of the configuration checks:\n");
        for w in warnings {
            let _ = writeln!(out, "{w}");
        }
        out.push('\n');
    }
}

fn status(out: &mut String, members: &[MemberOutcome]) {
    let _ = writeln!(out, "## Runs\n");
    let header: Vec<String> = [
        "scenario",
        "status",
        "wall time",
        "LBM steps",
        "fluid mass drift",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows: Vec<Vec<String>> = members
        .iter()
        .map(|m| match &m.result {
            Ok(s) => vec![
                format!("[`{}`]({}/)", m.config.name, m.dir),
                "finished".into(),
                format!("{:.0} s", m.wall_s),
                s.lbm_steps.to_string(),
                format!("{:.2e}", s.mass_drift),
            ],
            Err(e) => vec![
                format!("[`{}`]({}/)", m.config.name, m.dir),
                format!("**FAILED**: {}", e.replace('|', "\\|").replace('\n', " ")),
                format!("{:.0} s", m.wall_s),
                "—".into(),
                "—".into(),
            ],
        })
        .collect();
    table(out, &header, &rows);
}

fn key_table(out: &mut String, members: &[MemberOutcome]) {
    let _ = writeln!(out, "## Key results (prototype units)\n");
    let header: Vec<String> = [
        "scenario",
        "S target",
        "depth",
        "σ'_v0 (kPa)",
        "peak r_u",
        "min σ'_v/σ'_v0",
        "min coordination number",
        "peak a_x (g)",
        "final settlement (m)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    for m in members {
        let Some(s) = m.summary() else {
            rows.push(vec![
                format!("`{}`", m.config.name),
                format!("{:.2}", m.config.bubbles.target_saturation),
                "failed (see *Runs*)".into(),
                "—".into(),
                "—".into(),
                "—".into(),
                "—".into(),
                "—".into(),
                "—".into(),
            ]);
            continue;
        };
        for p in &s.probes {
            rows.push(vec![
                format!("`{}`", m.config.name),
                format!("{:.2}", s.target_saturation),
                format!("{} m", p.depth_m),
                cell(p.initial_effective_stress_kpa, 2),
                cell(p.peak_ru, 3),
                cell(p.min_effective_stress_ratio, 3),
                cell(p.min_coordination_number, 2),
                cell(p.peak_accel_g, 3),
                format!("{:.3e}", s.final_settlement_m),
            ]);
        }
    }
    table(out, &header, &rows);
}

/// The caption of a figure file by its stem (the paper's numbering, `output::figures`).
fn caption(stem: &str) -> String {
    let known = [
        ("fig07_motion", "Fig. 7 — base motion"),
        ("fig08_ru", "Fig. 8 — excess pore-pressure ratio r_u"),
        (
            "fig09_effective_stress",
            "Fig. 9 — vertical effective stress",
        ),
        ("fig10_stress_strain", "Fig. 10 — shear stress–strain loops"),
        (
            "fig11_modulus_reduction",
            "Fig. 11 — shear modulus reduction G/G_max",
        ),
        ("fig12_settlement", "Fig. 12 — settlement"),
        ("fig13_acceleration", "Fig. 13 — mean grain acceleration"),
        (
            "fig14_saturation",
            "Fig. 14 — degree of saturation per depth",
        ),
        (
            "fig15_saturation_change",
            "Fig. 15 — change of the deposit's saturation",
        ),
        ("fig16_coordination", "Fig. 16 — coordination number"),
    ];
    known
        .iter()
        .find(|(k, _)| *k == stem)
        .map(|(_, c)| c.to_string())
        .unwrap_or_else(|| stem.to_string())
}

fn figures(out: &mut String, files: &[String]) {
    let _ = writeln!(out, "## Figures\n");
    let png: Vec<&String> = files.iter().filter(|f| f.ends_with(".png")).collect();
    if png.is_empty() {
        let _ = writeln!(
            out,
            "No figures yet (they are drawn when the study ends; `quicksand plot DIR` redraws them).\n"
        );
        return;
    }
    let _ = writeln!(
        out,
        "One panel per depth, one line per scenario, as the paper's figures (SVG beside each PNG).\n"
    );
    for f in png {
        let stem = f.rsplit('/').next().unwrap_or(f).trim_end_matches(".png");
        let c = caption(stem);
        let _ = writeln!(out, "**{c}** ([{f}]({f}))\n\n![{c}]({f})\n");
    }
}

fn findings(out: &mut String, outcome: &StudyOutcome) {
    let _ = writeln!(out, "## The paper's findings beside ours\n");
    let _ = writeln!(
        out,
        "Verdicts are computed from the numbers above with the criterion stated; a finding \
         that needs a scenario the study lacks, or one that failed, is NOT APPLICABLE. \
         Scenarios are classed by target saturation (S = 100 % fully saturated; of the \
         desaturated ones the highest S stands for the paper's 92 %, the lowest for 82 %).\n"
    );
    let partial: Vec<&str> = outcome
        .members
        .iter()
        .filter(|m| {
            let d = derived::derive(&m.config).ok();
            match (d, motion_duration_s(&m.config)) {
                (Some(d), Some(full)) => d.duration_s_prototype + 1e-9 < full,
                _ => false,
            }
        })
        .map(|m| m.config.name.as_str())
        .collect();
    if !partial.is_empty() {
        let _ = writeln!(
            out,
            "**Partial shaking**: {} simulated only part of the motion (see *Settings*); \
             their verdicts are about that part, not about the paper's whole record.\n",
            partial.join(", ")
        );
    }
    for f in &outcome.findings {
        let _ = writeln!(out, "### ({}) {} — **{}**\n", f.id, f.claim, f.verdict);
        let _ = writeln!(out, "- Paper: {}", f.paper);
        let _ = writeln!(out, "- Criterion: {}", f.criterion);
        let _ = writeln!(out, "- Ours: {}\n", f.ours);
    }
}

/// The Markdown report of a study (so far).
pub fn render(outcome: &StudyOutcome) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Study `{}`\n", outcome.name);
    let failed = outcome.failed();
    let done = outcome.members.len() - failed.len();
    let _ = writeln!(
        out,
        "{} scenario(s): {} finished, {} failed{}. Reproducing {PAPER}\n",
        outcome.members.len(),
        done,
        failed.len(),
        if failed.is_empty() {
            String::new()
        } else {
            format!(" ({})", failed.join(", "))
        }
    );
    let _ = writeln!(
        out,
        "The paper's model: a 50 × 50 × 190 mm deposit of grains of 4.8–7.2 mm at 30 g on a \
         103 × 103 × 480 lattice, shaken by a ramped sine for about 25 s (prototype), at \
         S = 100 %, 92 % and 82 %. Compare the settings below before comparing results: a \
         reduced or shortened scenario is not the paper's experiment.\n"
    );
    settings(&mut out, &outcome.members);
    status(&mut out, &outcome.members);
    key_table(&mut out, &outcome.members);
    findings(&mut out, outcome);
    figures(&mut out, &outcome.figures);
    if !outcome.warnings.is_empty() {
        let _ = writeln!(out, "## Warnings\n");
        for w in &outcome.warnings {
            let _ = writeln!(out, "- {w}");
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "Per-scenario outputs: `<scenario>/series/*.csv`, `<scenario>/summary.json`, \
         `<scenario>/run.json`, `<scenario>/figures/`. This study's numbers: `summary.json`."
    );
    out
}
