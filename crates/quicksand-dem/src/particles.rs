//! Spheres in structure-of-arrays form. Index i is the slot; `id` is the stable id written to
//! output (slots are never reordered today, but readers should use `id`).

use std::f64::consts::PI;

use crate::error::{check_positive, DemError};

/// Sphere state and properties, one array per quantity.
///
/// Kinematics (`x`, `v`, `w`) are state; `force`/`torque` hold the **contact** resultant of the
/// last force evaluation; `f_ext`/`t_ext` are the external slot (fluid forces), never touched
/// by the solver. Weight is added by the integrator, not stored.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Stable ids.
    pub id: Vec<u64>,
    /// Centre positions, m.
    pub x: Vec<[f64; 3]>,
    /// Velocities, m/s.
    pub v: Vec<[f64; 3]>,
    /// Angular velocities, rad/s.
    pub w: Vec<[f64; 3]>,
    /// Contact force resultant, N.
    pub force: Vec<[f64; 3]>,
    /// Contact torque resultant, N·m.
    pub torque: Vec<[f64; 3]>,
    /// External force (e.g. fluid), N; kept separate from contact forces.
    pub f_ext: Vec<[f64; 3]>,
    /// External torque, N·m.
    pub t_ext: Vec<[f64; 3]>,
    /// Linear drag of the external slot, applied implicitly: the external force and torque
    /// are `f_ext − drag[0]·v` and `t_ext − drag[1]·ω`, with v and ω taken at the end of
    /// each half kick (backward Euler), so a stiff drag (ζ δt/m ≫ 1) cannot make the
    /// integration unstable. Units kg/s and kg·m²/s; zero (no drag) by default.
    pub drag: Vec<[f64; 2]>,
    /// Virtual mass m_v and inertia I_v (kg, kg·m²) added to the inertia that resists
    /// every force: the grain accelerates as (m + m_v) dv/dt = ΣF, with its weight still
    /// m g (1 − ρ_f/ρ_s). The coupling uses it for the added-mass stabilisation of the
    /// explicit fluid force and supplies the compensating force m_v a_prev through the
    /// external slot. Zero by default.
    pub virtual_mass: Vec<[f64; 2]>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Solid density ρ_s, kg/m³.
    pub density: Vec<f64>,
    /// Masses m = 4/3 π R³ ρ_s, kg.
    pub mass: Vec<f64>,
    /// Moments of inertia I = 2/5 m R², kg·m².
    pub inertia: Vec<f64>,
}

impl Particles {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a sphere of `radius_m` and solid `density_kg_m3` at `x` with velocity `v`;
    /// returns its index. The id is the index at insertion.
    pub fn push_sphere(
        &mut self,
        x: [f64; 3],
        v: [f64; 3],
        radius_m: f64,
        density_kg_m3: f64,
    ) -> Result<usize, DemError> {
        check_positive("particle radius_m", radius_m)?;
        check_positive("particle density_kg_m3", density_kg_m3)?;
        for c in x.iter().chain(v.iter()) {
            if !c.is_finite() {
                return Err(DemError::OutOfRange {
                    name: "particle position/velocity",
                    value: *c,
                    allowed: "finite",
                });
            }
        }
        let m = 4.0 / 3.0 * PI * radius_m.powi(3) * density_kg_m3;
        let i = self.len();
        self.id.push(i as u64);
        self.x.push(x);
        self.v.push(v);
        self.w.push([0.0; 3]);
        self.force.push([0.0; 3]);
        self.torque.push([0.0; 3]);
        self.f_ext.push([0.0; 3]);
        self.t_ext.push([0.0; 3]);
        self.drag.push([0.0; 2]);
        self.virtual_mass.push([0.0; 2]);
        self.radius.push(radius_m);
        self.density.push(density_kg_m3);
        self.mass.push(m);
        self.inertia.push(0.4 * m * radius_m * radius_m);
        Ok(i)
    }

    /// Smallest grain mass, kg (infinite when empty).
    pub fn min_mass(&self) -> f64 {
        self.mass.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Largest radius, m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Volume of grain i, m³.
    pub fn volume(&self, i: usize) -> f64 {
        4.0 / 3.0 * PI * self.radius[i].powi(3)
    }
}
