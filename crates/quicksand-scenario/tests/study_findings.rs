//! Invariant: each of the paper's findings (a)–(d) is decided from the numbers with its
//! stated criterion — REPRODUCED when they meet it, NOT REPRODUCED when they do not, NOT
//! APPLICABLE when the study lacks (or lost to a failure) a scenario the finding needs.
//! Checked on synthetic summaries, each verdict both ways.

use crate::common::{done, failed};
use quicksand_scenario::study::findings::{evaluate, Finding};
use quicksand_scenario::study::{MemberOutcome, Verdict};

fn verdict(members: &[MemberOutcome], id: &str) -> Verdict {
    finding(members, id).verdict
}

fn finding(members: &[MemberOutcome], id: &str) -> Finding {
    evaluate(members)
        .into_iter()
        .find(|f| f.id == id)
        .expect("every finding is evaluated")
}

/// The paper's outcome: liquefied at 100 %, r_u < 0.4 at 92 % and 82 %, similar settlements.
fn paper_like() -> Vec<MemberOutcome> {
    vec![
        done(1.0, [0.95, 0.9, 0.8], 0.05),
        done(0.92, [0.38, 0.3, 0.2], 0.045),
        done(0.82, [0.33, 0.25, 0.2], 0.04),
    ]
}

#[test]
fn the_papers_outcome_is_reproduced_on_every_finding() {
    let f = evaluate(&paper_like());
    assert_eq!(f.len(), 4);
    for x in &f {
        assert_eq!(x.verdict, Verdict::Reproduced, "{x:?}");
        assert!(!x.paper.is_empty() && !x.criterion.is_empty() && !x.ours.is_empty());
    }
}

#[test]
fn a_liquefaction_at_full_saturation_uses_the_shallowest_probe() {
    let mut m = paper_like();
    // 0.8 exactly at the shallowest probe counts; below it does not, whatever deeper.
    m[0] = done(1.0, [0.8, 0.1, 0.1], 0.05);
    assert_eq!(verdict(&m, "a"), Verdict::Reproduced);
    m[0] = done(1.0, [0.79, 0.95, 0.95], 0.05);
    assert_eq!(verdict(&m, "a"), Verdict::NotReproduced);
    assert!(finding(&m, "a").ours.contains("0.79"));
    // No fully saturated scenario, or it failed: not applicable.
    assert_eq!(verdict(&m[1..], "a"), Verdict::NotApplicable);
    m[0] = failed(1.0);
    let f = finding(&m, "a");
    assert_eq!(f.verdict, Verdict::NotApplicable);
    assert!(f.ours.contains("failed"), "{}", f.ours);
}

#[test]
fn b_no_liquefaction_needs_every_probe_of_every_desaturated_scenario_below_half() {
    let mut m = paper_like();
    m[2] = done(0.82, [0.3, 0.5, 0.2], 0.04);
    assert_eq!(verdict(&m, "b"), Verdict::NotReproduced);
    m[2] = done(0.82, [0.3, 0.49, 0.2], 0.04);
    assert_eq!(verdict(&m, "b"), Verdict::Reproduced);
    assert_eq!(verdict(&m[..1], "b"), Verdict::NotApplicable);
    assert_eq!(
        verdict(&[m[0].clone(), failed(0.92), failed(0.82)], "b"),
        Verdict::NotApplicable
    );
}

#[test]
fn c_the_contrast_compares_the_two_drops_of_peak_ru() {
    let mut m = paper_like();
    // Drops 0.57 and 0.05: reproduced (above). Equal drops of 0.3: not.
    m[0] = done(1.0, [0.9, 0.9, 0.8], 0.05);
    m[1] = done(0.92, [0.6, 0.3, 0.2], 0.045);
    m[2] = done(0.82, [0.3, 0.25, 0.2], 0.04);
    assert_eq!(verdict(&m, "c"), Verdict::NotReproduced);
    // A rise from 92 % to 82 % counts by its size too.
    m[1] = done(0.92, [0.3, 0.3, 0.2], 0.045);
    m[2] = done(0.82, [0.65, 0.25, 0.2], 0.04);
    assert_eq!(verdict(&m, "c"), Verdict::NotReproduced);
    // Nothing liquefies anywhere: both drops ~0, not "much larger".
    let flat = vec![
        done(1.0, [0.05, 0.0, 0.0], 0.01),
        done(0.92, [0.04, 0.0, 0.0], 0.01),
        done(0.82, [0.04, 0.0, 0.0], 0.01),
    ];
    assert_eq!(verdict(&flat, "c"), Verdict::NotReproduced);
    // Needs one saturated and two desaturated scenarios that finished.
    let pl = paper_like();
    assert_eq!(verdict(&pl[..2], "c"), Verdict::NotApplicable);
    assert_eq!(
        verdict(&[pl[0].clone(), pl[1].clone(), failed(0.82)], "c"),
        Verdict::NotApplicable
    );
    assert_eq!(verdict(&pl[1..], "c"), Verdict::NotApplicable);
}

#[test]
fn d_settlements_are_similar_within_a_factor_two_and_all_positive() {
    let mut m = paper_like();
    m[2] = done(0.82, [0.33, 0.25, 0.2], 0.024);
    assert_eq!(verdict(&m, "d"), Verdict::NotReproduced, "0.05 / 0.024 > 2");
    m[2] = done(0.82, [0.33, 0.25, 0.2], 0.025);
    assert_eq!(verdict(&m, "d"), Verdict::Reproduced, "0.05 / 0.025 = 2");
    m[2] = done(0.82, [0.33, 0.25, 0.2], -0.001);
    assert_eq!(
        verdict(&m, "d"),
        Verdict::NotReproduced,
        "a heave is not a settlement"
    );
    assert_eq!(verdict(&m[..1], "d"), Verdict::NotApplicable);
}

#[test]
fn non_finite_numbers_are_not_applicable_rather_than_a_verdict() {
    let mut m = paper_like();
    m[0] = done(1.0, [f64::NAN, 0.9, 0.8], 0.05);
    assert_eq!(verdict(&m, "a"), Verdict::NotApplicable);
    assert_eq!(verdict(&m, "c"), Verdict::NotApplicable);
}

#[test]
fn verdicts_print_as_the_report_writes_them() {
    assert_eq!(Verdict::Reproduced.to_string(), "REPRODUCED");
    assert_eq!(Verdict::NotReproduced.to_string(), "NOT REPRODUCED");
    assert_eq!(Verdict::NotApplicable.to_string(), "NOT APPLICABLE");
}

#[test]
fn capillary_stress_in_the_desaturated_deposit_makes_its_r_u_not_comparable() {
    // The session-4 demo study: the 92 % deposit's σ'_v0 at its bubble probe was 264.9 kPa
    // against 13.6 kPa saturated, and its low r_u there was that divisor, not mitigation.
    let mut members = vec![
        done(1.0, [0.63, 0.47, 0.35], 0.024),
        done(0.92, [0.49, 0.15, 0.37], 0.09),
        done(0.82, [0.10, 0.04, 0.16], 0.06),
    ];
    let sigma = |m: &mut MemberOutcome, k: usize, v: f64| {
        if let Ok(s) = m.result.as_mut() {
            s.probes[k].initial_effective_stress_kpa = v;
        }
    };
    // Within the factor 2 (bubbles disturb the packing a little): still compared.
    let s0 = members[0].summary().unwrap().probes[1].initial_effective_stress_kpa;
    sigma(&mut members[1], 1, 1.9 * s0);
    assert_eq!(verdict(&members, "b"), Verdict::Reproduced);
    // Twenty times the saturated value: (b) and (c) cannot be judged, and say why.
    sigma(&mut members[1], 1, 20.0 * s0);
    for id in ["b", "c"] {
        let f = finding(&members, id);
        assert_eq!(f.verdict, Verdict::NotApplicable, "{}", f.ours);
        assert!(
            f.ours.contains("capillary") && f.ours.contains("demo-s92"),
            "{}",
            f.ours
        );
    }
}
