//! The paper's findings (Nateghi & El Shamy 2023, §4.2 and §5) checked against a study's
//! numbers. Every verdict is computed from the summaries with the criterion it states;
//! nothing is forced. A finding that needs a scenario the study lacks (or that failed) is
//! NOT APPLICABLE.
//!
//! Scenarios are classed by their *target* saturation: fully saturated when S ≥ 0.999,
//! desaturated otherwise; of the desaturated ones, the highest S stands for the paper's
//! 92 % and the lowest for its 82 %.

use std::fmt;

use serde::Serialize;

use super::MemberOutcome;
use crate::run::{ProbeSummary, ScenarioSummary};

/// Peak r_u at the shallowest probe at or above which the saturated deposit counts as
/// liquefied (issue 6; the paper's r_u reached 0.8–1 in the upper 2.7 m).
pub const LIQUEFIED_RU: f64 = 0.8;
/// Peak r_u below which a desaturated deposit counts as not liquefied, at every probe
/// (the paper: "remained below 0.5 for all levels").
pub const NOT_LIQUEFIED_RU: f64 = 0.5;

/// Largest ratio of a desaturated scenario's initial σ'_v0 to the saturated one's at the
/// same probe for their r_u to be compared. The fluid is weightless (or buoyancy acts on
/// the same grains) in both, so σ'_v0 = γ'z does not depend on S; the deposits of a study
/// differ only by the bubbles' disturbance of the packing, well within a factor 2. Above
/// it, σ'_v0 holds capillary stress (the lattice's surface tension is 300–1000× water's),
/// and a low r_u = u_e/σ'_v0 there says nothing about the pore pressure.
pub const SIGMA_V0_RATIO_MAX: f64 = 2.0;
/// "Much larger": the 100 → 92 % drop of peak r_u must be at least this multiple of the
/// 92 → 82 % change …
pub const CONTRAST_FACTOR: f64 = 2.0;
/// … and at least this large, so that two changes within noise do not count.
pub const CONTRAST_MIN_DROP: f64 = 0.1;
/// "Similar settlements": all positive, largest / smallest at most this.
pub const SETTLEMENT_FACTOR: f64 = 2.0;
/// Target saturation from which a scenario counts as fully saturated.
pub const FULLY_SATURATED: f64 = 0.999;

/// A verdict on one finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    NotApplicable,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Verdict::Reproduced => "REPRODUCED",
            Verdict::NotReproduced => "NOT REPRODUCED",
            Verdict::NotApplicable => "NOT APPLICABLE",
        })
    }
}

/// One of the paper's findings beside ours.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// "a" … "d".
    pub id: &'static str,
    /// The finding in a few words.
    pub claim: &'static str,
    /// What the paper reports, with its section.
    pub paper: &'static str,
    /// The test applied to our numbers.
    pub criterion: String,
    /// Our numbers.
    pub ours: String,
    pub verdict: Verdict,
}

const PAPER_A: &str = "§4.2: r_u \"approached values between 0.8 and 1 in the upper 2.7 m of the \
    fully saturated deposit\" and \"remained around 0.8\" in the deepest part; §5: near the \
    surface r_u was \"near 1\"; σ'_v \"approached zero at all depth locations\"";
const PAPER_B: &str = "§4.2: \"In the desaturated deposits, this ratio remained below 0.5 for all \
    levels\"; \"No liquefaction was observed at any depth in the 82% and 92% saturated \
    deposit\"; §5: near the surface r_u at 92 % was \"less than 0.4\"";
const PAPER_C: &str = "§4.2: 100 → 92 % \"has a significant impact on the decrease in the pore \
    pressure ratio\", 92 → 82 % \"has less significant effects\"; §5: near the surface r_u \
    \"dropped from near 1 to less than 0.4\" (a drop of about 0.6) at 92 %";
const PAPER_D: &str = "§4.2 (Fig. 12): \"There is not a significant difference between the final \
    settlements and settlement time histories of the deposits with various degrees of \
    saturation\" (the text gives no values)";

fn shallowest(s: &ScenarioSummary) -> Option<&ProbeSummary> {
    s.probes
        .iter()
        .min_by(|a, b| a.depth_m.total_cmp(&b.depth_m))
}

fn pct(s: f64) -> String {
    format!("{:.0} %", 100.0 * s)
}

/// The finished fully saturated member, or why there is none.
fn saturated(members: &[MemberOutcome]) -> Result<(&MemberOutcome, &ScenarioSummary), String> {
    let full: Vec<&MemberOutcome> = members
        .iter()
        .filter(|m| m.config.bubbles.target_saturation >= FULLY_SATURATED)
        .collect();
    full.iter()
        .find_map(|m| m.summary().map(|s| (*m, s)))
        .ok_or_else(|| match full.first() {
            Some(m) => format!(
                "the fully saturated scenario {} failed: {}",
                m.config.name,
                m.result.as_ref().err().map(String::as_str).unwrap_or("")
            ),
            None => "the study has no fully saturated scenario (target S = 1)".into(),
        })
}

/// The finished desaturated members, highest target saturation first.
fn desaturated(members: &[MemberOutcome]) -> Vec<(&MemberOutcome, &ScenarioSummary)> {
    let mut v: Vec<(&MemberOutcome, &ScenarioSummary)> = members
        .iter()
        .filter(|m| m.config.bubbles.target_saturation < FULLY_SATURATED)
        .filter_map(|m| m.summary().map(|s| (m, s)))
        .collect();
    v.sort_by(|a, b| {
        b.0.config
            .bubbles
            .target_saturation
            .total_cmp(&a.0.config.bubbles.target_saturation)
    });
    v
}

/// Why the desaturated members' r_u cannot be compared with the saturated one's: the
/// probes where σ'_v0 exceeds [`SIGMA_V0_RATIO_MAX`] × the saturated σ'_v0. None when
/// comparable, or when there is no finished saturated member to compare with.
fn capillary_inflation(members: &[MemberOutcome]) -> Option<String> {
    let (_, s0) = saturated(members).ok()?;
    let mut hits = Vec::new();
    for (m, s) in desaturated(members) {
        for p in &s.probes {
            let Some(p0) = s0.probes.iter().find(|q| q.depth_m == p.depth_m) else {
                continue;
            };
            let ratio = p.initial_effective_stress_kpa / p0.initial_effective_stress_kpa;
            if ratio > SIGMA_V0_RATIO_MAX {
                hits.push(format!(
                    "{} at {} m: σ'_v0 {:.1} kPa vs {:.1} kPa saturated",
                    m.config.name,
                    p.depth_m,
                    p.initial_effective_stress_kpa,
                    p0.initial_effective_stress_kpa
                ));
            }
        }
    }
    (!hits.is_empty()).then(|| {
        format!(
            "the desaturated r_u are not comparable: the initial effective stress holds \
             capillary stress ({}; more than {SIGMA_V0_RATIO_MAX} × the saturated value, \
             which buoyant weight alone would give)",
            hits.join("; ")
        )
    })
}

fn failed_desaturated(members: &[MemberOutcome]) -> Vec<&str> {
    members
        .iter()
        .filter(|m| m.config.bubbles.target_saturation < FULLY_SATURATED && m.result.is_err())
        .map(|m| m.config.name.as_str())
        .collect()
}

fn na(
    id: &'static str,
    claim: &'static str,
    paper: &'static str,
    criterion: String,
    why: String,
) -> Finding {
    Finding {
        id,
        claim,
        paper,
        criterion,
        ours: why,
        verdict: Verdict::NotApplicable,
    }
}

/// (a) The fully saturated deposit liquefies.
fn liquefaction_at_full_saturation(members: &[MemberOutcome]) -> Finding {
    let (id, claim) = ("a", "the fully saturated deposit liquefies");
    let criterion =
        format!("peak r_u ≥ {LIQUEFIED_RU} at the shallowest probe of the S = 100 % scenario");
    let (m, s) = match saturated(members) {
        Ok(x) => x,
        Err(why) => return na(id, claim, PAPER_A, criterion, why),
    };
    let Some(p) = shallowest(s) else {
        return na(
            id,
            claim,
            PAPER_A,
            criterion,
            format!("{} has no probes", m.config.name),
        );
    };
    if !p.peak_ru.is_finite() {
        return na(
            id,
            claim,
            PAPER_A,
            criterion,
            format!(
                "{}: peak r_u at {} m is {} (no valid sample)",
                m.config.name, p.depth_m, p.peak_ru
            ),
        );
    }
    let all: Vec<String> = s
        .probes
        .iter()
        .map(|q| format!("{:.2} at {} m", q.peak_ru, q.depth_m))
        .collect();
    Finding {
        id,
        claim,
        paper: PAPER_A,
        criterion,
        ours: format!(
            "{}: peak r_u {} (shallowest {:.2}); min σ'_v/σ'_v0 at the shallowest probe {:.2}",
            m.config.name,
            all.join(", "),
            p.peak_ru,
            p.min_effective_stress_ratio
        ),
        verdict: if p.peak_ru >= LIQUEFIED_RU {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
    }
}

/// (b) No desaturated deposit liquefies.
fn no_liquefaction_when_desaturated(members: &[MemberOutcome]) -> Finding {
    let (id, claim) = ("b", "the desaturated deposits (92 %, 82 %) do not liquefy");
    let criterion =
        format!("peak r_u < {NOT_LIQUEFIED_RU} at every probe of every scenario with S < 100 %");
    let de = desaturated(members);
    if de.is_empty() {
        let failed = failed_desaturated(members);
        let why = if failed.is_empty() {
            "the study has no desaturated scenario (target S < 1)".to_string()
        } else {
            format!("every desaturated scenario failed: {}", failed.join(", "))
        };
        return na(id, claim, PAPER_B, criterion, why);
    }
    let mut parts = Vec::new();
    let mut ok = true;
    for (m, s) in &de {
        if s.probes.is_empty() || s.probes.iter().any(|p| !p.peak_ru.is_finite()) {
            return na(
                id,
                claim,
                PAPER_B,
                criterion,
                format!("{}: no valid peak r_u at some probe", m.config.name),
            );
        }
        let max = s
            .probes
            .iter()
            .map(|p| p.peak_ru)
            .fold(f64::NEG_INFINITY, f64::max);
        ok &= max < NOT_LIQUEFIED_RU;
        parts.push(format!(
            "{} (S = {}): peak r_u {}",
            m.config.name,
            pct(m.config.bubbles.target_saturation),
            s.probes
                .iter()
                .map(|p| format!("{:.2} at {} m", p.peak_ru, p.depth_m))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let failed = failed_desaturated(members);
    if !failed.is_empty() {
        parts.push(format!("not run to the end: {}", failed.join(", ")));
    }
    if let Some(why) = capillary_inflation(members) {
        return na(
            id,
            claim,
            PAPER_B,
            criterion,
            format!("{}; {why}", parts.join("; ")),
        );
    }
    Finding {
        id,
        claim,
        paper: PAPER_B,
        criterion,
        ours: parts.join("; "),
        verdict: if ok {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
    }
}

/// (c) 100 → 92 % changes the response much more than 92 → 82 %.
fn contrast(members: &[MemberOutcome]) -> Finding {
    let (id, claim) = (
        "c",
        "100 → 92 % changes the response much more than 92 → 82 %",
    );
    let criterion = format!(
        "at the shallowest probe, drop of peak r_u from S = 100 % to the highest S < 100 % \
         ≥ {CONTRAST_MIN_DROP} and ≥ {CONTRAST_FACTOR} × |change| from the highest to the lowest S < 100 %"
    );
    let (m0, s0) = match saturated(members) {
        Ok(x) => x,
        Err(why) => return na(id, claim, PAPER_C, criterion, why),
    };
    let de = desaturated(members);
    let (Some(&(m1, s1)), Some(&(m2, s2))) = (de.first(), de.last()) else {
        return na(
            id,
            claim,
            PAPER_C,
            criterion,
            "needs two finished desaturated scenarios".into(),
        );
    };
    if let Some(why) = capillary_inflation(members) {
        return na(id, claim, PAPER_C, criterion, why);
    }
    if m1.config.bubbles.target_saturation <= m2.config.bubbles.target_saturation {
        return na(
            id,
            claim,
            PAPER_C,
            criterion,
            "needs two finished desaturated scenarios with different target saturations".into(),
        );
    }
    let (Some(p0), Some(p1), Some(p2)) = (shallowest(s0), shallowest(s1), shallowest(s2)) else {
        return na(
            id,
            claim,
            PAPER_C,
            criterion,
            "a scenario has no probes".into(),
        );
    };
    let (r0, r1, r2) = (p0.peak_ru, p1.peak_ru, p2.peak_ru);
    if !(r0.is_finite() && r1.is_finite() && r2.is_finite()) {
        return na(
            id,
            claim,
            PAPER_C,
            criterion,
            "a peak r_u is not finite".into(),
        );
    }
    let drop1 = r0 - r1;
    let drop2 = r1 - r2;
    Finding {
        id,
        claim,
        paper: PAPER_C,
        criterion,
        ours: format!(
            "peak r_u at the shallowest probe: {} {:.2} ({} m), {} {:.2} ({} m), {} {:.2} ({} m); \
             drop 100 → {}: {:.2}, change {} → {}: {:.2}",
            m0.config.name,
            r0,
            p0.depth_m,
            m1.config.name,
            r1,
            p1.depth_m,
            m2.config.name,
            r2,
            p2.depth_m,
            pct(m1.config.bubbles.target_saturation),
            drop1,
            pct(m1.config.bubbles.target_saturation),
            pct(m2.config.bubbles.target_saturation),
            drop2
        ),
        verdict: if drop1 >= CONTRAST_MIN_DROP && drop1 >= CONTRAST_FACTOR * drop2.abs() {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
    }
}

/// (d) The settlements are similar.
fn similar_settlements(members: &[MemberOutcome]) -> Finding {
    let (id, claim) = ("d", "the final settlements are similar at all saturations");
    let criterion = format!(
        "every finished scenario settles (final settlement > 0) and the largest is at most \
         {SETTLEMENT_FACTOR} × the smallest"
    );
    let done: Vec<(&MemberOutcome, &ScenarioSummary)> = members
        .iter()
        .filter_map(|m| m.summary().map(|s| (m, s)))
        .collect();
    if done.len() < 2 {
        return na(
            id,
            claim,
            PAPER_D,
            criterion,
            "needs at least two finished scenarios".into(),
        );
    }
    let v: Vec<f64> = done.iter().map(|(_, s)| s.final_settlement_m).collect();
    if v.iter().any(|x| !x.is_finite()) {
        return na(
            id,
            claim,
            PAPER_D,
            criterion,
            "a settlement is not finite".into(),
        );
    }
    let min = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let list = done
        .iter()
        .map(|(m, s)| format!("{} {:.3e} m", m.config.name, s.final_settlement_m))
        .collect::<Vec<_>>()
        .join(", ");
    let (ok, ratio) = if min > 0.0 {
        (
            max / min <= SETTLEMENT_FACTOR,
            format!("largest/smallest = {:.2}", max / min),
        )
    } else {
        (false, "not every deposit settled".to_string())
    };
    Finding {
        id,
        claim,
        paper: PAPER_D,
        criterion,
        ours: format!("final settlement (prototype): {list}; {ratio}"),
        verdict: if ok {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
    }
}

/// The four findings (a)–(d) for the members so far.
pub fn evaluate(members: &[MemberOutcome]) -> Vec<Finding> {
    vec![
        liquefaction_at_full_saturation(members),
        no_liquefaction_when_desaturated(members),
        contrast(members),
        similar_settlements(members),
    ]
}
