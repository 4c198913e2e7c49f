//! Invariant: the bubble size is checked against the box before any stepping (SPEC §6.2):
//! a bubble wider than the lateral box or taller than the fluid column (each less its
//! interface) is an error naming `bubbles.diameter_nodes`, its value and the allowed
//! bound; one below the paper's 60-node stability minimum, or taller than the deposit it
//! is placed in, is a warning. A fully saturated scenario has no bubbles and no checks.

use quicksand_scenario::config::{builtin, derived, Config};

fn error_of(cfg: &Config) -> String {
    derived::derive(cfg).expect_err("refused").to_string()
}

fn bubble_warnings(cfg: &Config) -> Vec<String> {
    derived::derive(cfg)
        .expect("accepted")
        .warnings
        .into_iter()
        .filter(|w| w.contains("bubbles.diameter_nodes"))
        .collect()
}

#[test]
fn a_bubble_wider_than_the_lateral_box_is_refused() {
    // demo-s92: 36 × 36 lateral nodes, so at most 32 with the 4-node interface.
    let mut cfg = builtin::demo(0.92);
    cfg.bubbles.diameter_nodes = 33.0;
    let e = error_of(&cfg);
    assert!(
        e.contains("bubbles.diameter_nodes = 33")
            && e.contains("<= 32")
            && e.contains("periodic box"),
        "{e}"
    );
    cfg.bubbles.diameter_nodes = 32.0;
    derived::derive(&cfg).expect("32 nodes fit");
}

#[test]
fn a_bubble_taller_than_the_fluid_column_is_refused() {
    // 30 layers: 28 between the base wall and the top face, so at most 24 nodes.
    let mut cfg = builtin::demo(0.92);
    cfg.domain.nodes = [36, 36, 30];
    cfg.bubbles.diameter_nodes = 25.0;
    let e = error_of(&cfg);
    assert!(
        e.contains("bubbles.diameter_nodes = 25")
            && e.contains("<= 24")
            && e.contains("domain.nodes[2]")
            && e.contains("pressure face"),
        "{e}"
    );
    cfg.bubbles.diameter_nodes = 24.0;
    derived::derive(&cfg).expect("24 nodes fit");
}

#[test]
fn bubbles_under_the_papers_60_nodes_get_a_warning() {
    // The paper's limit is its vapour bubbles'.
    let mut vapour = builtin::demo(0.92);
    vapour.bubbles.kind = "vapour".into();
    let w = bubble_warnings(&vapour);
    assert!(
        w.iter()
            .any(|w| w.contains("= 30 is below the 60 nodes") && w.contains("stable")),
        "{w:?}"
    );
    // A gas bubble is held by its gas: no warning.
    let mut gas = vapour.clone();
    gas.bubbles.kind = "gas".into();
    gas.bubbles.top_pressure = "compressed".into();
    assert_eq!(bubble_warnings(&gas), Vec::<String>::new());
    // The paper's own scenario (60 nodes, 103 × 103 × 480) passes without one.
    assert_eq!(
        bubble_warnings(&builtin::scenario("paper-s92").unwrap()),
        Vec::<String>::new()
    );
    // No bubbles, no checks: the saturated demo passes even with an oversize diameter.
    let mut full = builtin::demo(1.0);
    full.bubbles.diameter_nodes = 500.0;
    assert_eq!(bubble_warnings(&full), Vec::<String>::new());
}

#[test]
fn bubbles_taller_than_the_deposit_get_a_warning() {
    // 100 grains of 4.8–7.2 mm on a 30 mm × 30 mm floor at porosity 0.41 stand about
    // 100 × (π/6) × 224.6 mm³ / (0.59 × 900 mm²) = 22.15 mm = 26.58 nodes of 0.833 mm,
    // less than 30 (computed by hand; 0.1 covers the rounding of the hand value only).
    let mut cfg = builtin::demo(0.92);
    cfg.grains.count = 100;
    let h = derived::deposit_height_estimate_m(&cfg) / cfg.domain.dx_m;
    assert!((h - 26.6).abs() < 0.1, "{h}");
    let w = bubble_warnings(&cfg);
    assert!(
        w.iter()
            .any(|w| w.contains("exceeds the deposit's height") && w.contains("about 27 nodes")),
        "{w:?}"
    );
    // The demo's own 430 grains (about 120 nodes) hold its 30-node bubbles.
    let w = bubble_warnings(&builtin::demo(0.92));
    assert!(!w.iter().any(|w| w.contains("deposit's height")), "{w:?}");
}
