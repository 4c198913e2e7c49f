//! f_0, V_s and G_0 from the transfer function of a finished run directory
//! (`run::transfer`), with the deposit height and saturated density its `summary.json`
//! recorded: re-analyses runs made before `small_strain.transfer` existed.
//!
//! `cargo run --release -p quicksand-scenario --example transfer -- RUN_DIR...`

use std::path::Path;

use quicksand_scenario::output::series::{Quantity, Series};
use quicksand_scenario::run::transfer::from_series;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for dir in std::env::args().skip(1) {
        let dir = Path::new(&dir);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json"))?)?;
        let ss = &summary["small_strain"];
        let (h, rho) = (
            ss["height_m"].as_f64().ok_or("no small_strain.height_m")?,
            ss["density_kg_m3"]
                .as_f64()
                .ok_or("no small_strain.density_kg_m3")?,
        );
        let motion = Series::read(&Quantity::Motion.path(dir))?;
        let accel = Series::read(&Quantity::Acceleration.path(dir))?;
        let tr = from_series(&motion, &accel, h, rho).ok_or("too few rows")?;
        println!("{}: {}", dir.display(), serde_json::to_string_pretty(&tr)?);
    }
    Ok(())
}
