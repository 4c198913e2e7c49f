//! `initial_profile.csv`: the deposit at the start of shaking, layer by layer. Its columns
//! close on each other by the statics of the skeleton: the grains whose centres lie above
//! a plane are held by the contacts whose branches cross it, so the plane's contact stress
//! equals their buoyant weight less the fluid's lift on them, up to their remaining
//! accelerations and the implicit drag −ζv (neither in the balance) — small in a settled
//! deposit. A saturated deposit has no gas in its pores.

use crate::common::{tiny, tmp_dir};
use quicksand_scenario::run::{self, profile::PROFILE_FILE};

#[test]
fn the_profile_closes_on_the_weight_above_each_plane() {
    let dir = tmp_dir("initial-profile");
    run::run(&tiny(), &dir, &mut |_| {}).expect("the tiny run finishes");
    let text = std::fs::read_to_string(dir.join(PROFILE_FILE)).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (sig, w, lift, gas) = (
        col("sigma_zz_kpa"),
        col("weight_kpa"),
        col("fluid_lift_kpa"),
        col("gas_fraction"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 10, "{} layers", rows.len());
    let w_max = rows.iter().map(|r| r[w]).fold(0.0, f64::max);
    assert!(w_max > 0.0);
    let worst = rows
        .iter()
        .map(|r| (r[sig] - (r[w] - r[lift])).abs())
        .fold(0.0, f64::max);
    println!(
        "{} layers, weight at the floor {w_max:.3} kPa, worst closure {worst:.4} kPa",
        rows.len()
    );
    // 2 % of the whole deposit's weight: the settled grains' accelerations and drag.
    assert!(
        worst < 0.02 * w_max,
        "closure off by {worst} kPa of {w_max}"
    );
    assert!(
        rows.iter().all(|r| r[gas] == 0.0),
        "a saturated deposit holds no gas"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
