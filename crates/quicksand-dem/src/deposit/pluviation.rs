//! Pluviation: grains rain under gravity into a box periodic in x and y onto the base wall
//! and settle until the kinetic energy is negligible (paper §4; SPEC §3).
//!
//! The grains start at random, non-overlapping positions in a column above the floor, at a
//! low solid fraction (random sequential addition), at rest; the lower ones land first, so
//! the deposit builds up layer by layer as in air pluviation. Diameters are uniform in
//! [d_min, d_max]. Gravity is g-level × 9.81 along −z, with the buoyant weight
//! (ρ_s − ρ_f) g when a fluid density is given (inertia keeps ρ_s). Friction is on during
//! the fall, which gives the loose packing the liquefaction study wants.
//! Everything is reproducible from the seed (PCG64).

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::error::{check_min, check_positive};
use crate::{ContactParams, Dem, DemError, DemParams, Domain, Particles, Wall, G0};

/// Inputs of a pluviation.
#[derive(Debug, Clone, PartialEq)]
pub struct Pluviation {
    /// Box size in x and y, m (paper: 0.05 × 0.05).
    pub box_xy_m: [f64; 2],
    /// Number of grains.
    pub grains: usize,
    /// Smallest diameter, m (paper 4.8 mm).
    pub d_min_m: f64,
    /// Largest diameter, m (paper 7.2 mm).
    pub d_max_m: f64,
    /// Solid density ρ_s, kg/m³.
    pub density_kg_m3: f64,
    /// g-level N: gravity N × 9.81 m/s².
    pub g_level: f64,
    /// Fluid density for the buoyant weight, kg/m³ (0: dry).
    pub buoyancy_fluid_density_kg_m3: f64,
    /// Contact law during the fall.
    pub contact: ContactParams,
    /// Time step as a fraction of the critical step.
    pub dt_fraction: f64,
    /// Solid fraction of the initial cloud.
    pub cloud_solid_fraction: f64,
    /// Settled when the mean kinetic energy per grain is below this × m̄ g_eff d̄.
    pub ke_tolerance: f64,
    /// Give up after this much simulated time, s.
    pub max_time_s: f64,
    /// Random seed.
    pub seed: u64,
}

impl Default for Pluviation {
    fn default() -> Self {
        Self {
            box_xy_m: [0.05, 0.05],
            grains: 3100,
            d_min_m: 4.8e-3,
            d_max_m: 7.2e-3,
            density_kg_m3: 2650.0,
            g_level: 1.0,
            buoyancy_fluid_density_kg_m3: 0.0,
            contact: ContactParams::default(),
            dt_fraction: 0.15,
            cloud_solid_fraction: 0.2,
            ke_tolerance: 1e-6,
            max_time_s: 10.0,
            seed: 1,
        }
    }
}

/// A settled deposit.
#[derive(Debug, Clone)]
pub struct Deposit {
    /// The solver holding the settled grains (floor wall 0 at z = 0).
    pub dem: Dem,
    /// Whether the kinetic-energy criterion was met (false: stopped at `max_time_s`).
    pub settled: bool,
    /// Mean kinetic energy per grain / (m̄ g_eff d̄) at the end.
    pub ke_ratio: f64,
    /// Height of the highest grain top, m.
    pub top_m: f64,
    /// Mean diameter, m.
    pub d_mean_m: f64,
}

impl Pluviation {
    /// Validates the inputs.
    pub fn validate(&self) -> Result<(), DemError> {
        check_positive("deposit.box_x_m", self.box_xy_m[0])?;
        check_positive("deposit.box_y_m", self.box_xy_m[1])?;
        check_positive("deposit.d_min_m", self.d_min_m)?;
        check_min(
            "deposit.d_max_m",
            self.d_max_m,
            self.d_min_m,
            ">= deposit.d_min_m",
        )?;
        check_positive("deposit.density_kg_m3", self.density_kg_m3)?;
        check_positive("deposit.g_level", self.g_level)?;
        check_positive("deposit.dt_fraction", self.dt_fraction)?;
        check_positive("deposit.ke_tolerance", self.ke_tolerance)?;
        check_positive("deposit.max_time_s", self.max_time_s)?;
        if !(self.cloud_solid_fraction > 0.0 && self.cloud_solid_fraction <= 0.3) {
            return Err(DemError::OutOfRange {
                name: "deposit.cloud_solid_fraction",
                value: self.cloud_solid_fraction,
                allowed: "in (0, 0.3] (random sequential addition jams near 0.38)",
            });
        }
        if self.grains == 0 {
            return Err(DemError::OutOfRange {
                name: "deposit.grains",
                value: 0.0,
                allowed: ">= 1",
            });
        }
        self.contact.validate()
    }

    /// The initial cloud: grains at random non-overlapping positions, at rest.
    pub fn cloud(&self) -> Result<Particles, DemError> {
        self.validate()?;
        let mut rng = Pcg64::seed_from_u64(self.seed);
        let [lx, ly] = self.box_xy_m;
        let dom = Domain::periodic_xy(lx, ly);
        let mut d: Vec<f64> = (0..self.grains)
            .map(|_| rng.gen_range(self.d_min_m..=self.d_max_m))
            .collect();
        // Largest first: random sequential addition places them more easily.
        d.sort_by(|a, b| b.partial_cmp(a).unwrap());
        let vol: f64 = d
            .iter()
            .map(|d| std::f64::consts::PI / 6.0 * d.powi(3))
            .sum();
        let height = vol / (self.cloud_solid_fraction * lx * ly);
        let mut p = Particles::new();
        for &di in &d {
            let r = 0.5 * di;
            let mut placed = false;
            for _ in 0..100_000 {
                let x = [
                    rng.gen_range(0.0..lx),
                    rng.gen_range(0.0..ly),
                    rng.gen_range(r..(r + height).max(r + 1e-12)),
                ];
                let ok = (0..p.len()).all(|k| {
                    let s = dom.min_image([p.x[k][0] - x[0], p.x[k][1] - x[1], p.x[k][2] - x[2]]);
                    let rr = p.radius[k] + r;
                    s[0] * s[0] + s[1] * s[1] + s[2] * s[2] >= rr * rr
                });
                if ok {
                    p.push_sphere(x, [0.0; 3], r, self.density_kg_m3)?;
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(DemError::OutOfRange {
                    name: "deposit.cloud_solid_fraction",
                    value: self.cloud_solid_fraction,
                    allowed: "low enough to place every grain (lower it)",
                });
            }
        }
        // Store bottom-up so ids follow height (and the cell list is better ordered).
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_by(|&a, &b| p.x[a][2].partial_cmp(&p.x[b][2]).unwrap());
        let mut q = Particles::new();
        for &k in &order {
            q.push_sphere(p.x[k], [0.0; 3], p.radius[k], self.density_kg_m3)?;
        }
        Ok(q)
    }

    /// The solver holding the initial cloud, before any step.
    pub fn solver(&self) -> Result<Dem, DemError> {
        let p = self.cloud()?;
        let [lx, ly] = self.box_xy_m;
        let params = DemParams {
            contact: self.contact,
            dt_s: self.dt_fraction
                * (p.min_mass() / self.contact.kn_n_per_m.max(self.contact.ks_n_per_m)).sqrt(),
            gravity_m_s2: [0.0, 0.0, -self.g_level * G0],
            buoyancy_fluid_density_kg_m3: self.buoyancy_fluid_density_kg_m3,
            skin_m: None,
        };
        Dem::new(
            p,
            vec![Wall::floor(0.0)],
            Domain::periodic_xy(lx, ly),
            params,
        )
    }

    /// Rains the grains and settles them.
    pub fn run(&self) -> Result<Deposit, DemError> {
        self.run_stoppable(&|| false)
            .map(|d| d.expect("never asked to stop"))
    }

    /// As [`run`](Self::run), asking `stop` after every millisecond of model time whether
    /// to give up; `None` when it did (a user's stop during a long pluviation).
    pub fn run_stoppable(&self, stop: &dyn Fn() -> bool) -> Result<Option<Deposit>, DemError> {
        let mut dem = self.solver()?;
        let p = dem.particles();
        let g = self.g_level * G0;
        let n = p.len() as f64;
        let m_mean = p.mass.iter().sum::<f64>() / n;
        let d_mean = 2.0 * p.radius.iter().sum::<f64>() / n;
        let z_top0 = p.x.iter().map(|x| x[2]).fold(0.0, f64::max);
        let g_eff = g * (1.0 - self.buoyancy_fluid_density_kg_m3 / self.density_kg_m3);
        let fall_time = (2.0 * z_top0 / g_eff).sqrt();
        let scale = m_mean * g_eff * d_mean;
        let check_every = ((1e-3 / dem.dt()).ceil() as usize).max(1);
        let mut settled = false;
        let mut ratio = f64::INFINITY;
        while dem.time() < self.max_time_s {
            if stop() {
                return Ok(None);
            }
            dem.step_n(check_every)?;
            ratio = dem.kinetic_energy() / n / scale;
            if dem.time() > fall_time && ratio < self.ke_tolerance {
                settled = true;
                break;
            }
        }
        let pp = dem.particles();
        let top = (0..pp.len())
            .map(|i| pp.x[i][2] + pp.radius[i])
            .fold(0.0, f64::max);
        Ok(Some(Deposit {
            dem,
            settled,
            ke_ratio: ratio,
            top_m: top,
            d_mean_m: d_mean,
        }))
    }
}
