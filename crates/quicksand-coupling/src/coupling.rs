//! The lattice-side coupling: one LBM step of a fluid with moving grains, returning the
//! hydrodynamic force and torque on each grain (lattice units, momentum per step).
//! Stages: [`FluidGrainCoupling::begin`] maps the grains, brings ψ up to date, and computes
//! the momentum exchange (from the populations the bounce-back is about to reflect) and
//! the Shan–Chen force on the solid nodes; [`FluidGrainCoupling::finish`] sets the grains'
//! motion and runs the stream/collide with bounce-back. Between the two a caller may move
//! the grains' velocities (the implicit coupling, [`CouplingParams::implicit_drag`]).

use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::{Fluid, Lattice, Real};

use crate::error::CouplingError;
use crate::link_pass;
use crate::mapping::OwnershipMap;
use crate::momentum_exchange::MomentumRule;
use crate::refill;
use crate::timing::{timed, StageTimes};

/// A grain as the fluid sees it, lattice units (ω in radians per step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GrainLu {
    pub center: [f64; 3],
    pub radius: f64,
    pub velocity: [f64; 3],
    pub omega: [f64; 3],
}

impl GrainLu {
    /// The rigid motion the fluid's bounce-back uses.
    pub fn motion(&self) -> BodyMotion {
        BodyMotion {
            velocity: self.velocity,
            omega: self.omega,
            center: self.center,
        }
    }
}

/// Force and torque on one grain, lattice units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GrainForce {
    pub force: [f64; 3],
    pub torque: [f64; 3],
}

impl GrainForce {
    fn add(&mut self, f: [f64; 3], t: [f64; 3]) {
        for c in 0..3 {
            self.force[c] += f[c];
            self.torque[c] += t[c];
        }
    }
}

/// Coupling parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingParams {
    /// Momentum-exchange formula.
    pub rule: MomentumRule,
    /// Density for a refilled node with no fluid neighbour (should not happen when grains
    /// move less than a node per step); lattice units.
    pub fallback_density: f64,
    /// Reference fluid state subtracted from every link's exchange (lattice density):
    /// the forces then come from the excess over a uniform fluid at this density. Over a
    /// closed grain surface the subtracted terms sum to exactly zero (Σ w_i e_i over the
    /// links of a closed staircase body vanishes, and so do their moments), so isolated
    /// grains are unaffected; where grains overlap, each one's surface is open at the
    /// contact patch and the uniform background pressure would otherwise push the pair
    /// apart with a force of order p_ref × patch area — for the Shan–Chen liquid, whose
    /// kinetic (c_s² ρ) and interaction parts are each ~20× the total pressure, this
    /// made touching light grains unstable. `None`: no subtraction (Ladd's plain sum).
    pub reference_density: Option<f64>,
    /// Implicit coupling (default on). Two parts:
    /// 1. the DEM applies the isotropic drag of the Ladd term implicitly (Ladd & Verberg
    ///    2001; see [`momentum_exchange`]): over the N_sub sub-steps the grain feels
    ///    F + ζ_t (v₀ − v) instead of the F computed at the step's start velocity v₀ —
    ///    the same force while the grain keeps its velocity, and a stable one when
    ///    ζ_t δt/m is of order one;
    /// 2. the DEM sub-steps run before the fluid's stream–collide, and the bounce-back
    ///    moves each solid with the grain's v and ω averaged over the sub-steps (the
    ///    force still comes from the populations before the step; the Shan–Chen part
    ///    from the ψ of the coming step, [`Fluid::prepare`]).
    ///
    /// Why both: a fluid node boxed in by grain surfaces on most of its links (a pocket
    /// between nearly touching grains) keeps its momentum j, reversed, every step — the
    /// staggered invariant of the lattice — and hands 2j to the grains. If the bounce-back
    /// uses the velocity the grains had before that force acted, the grain and the node
    /// trade the sign-alternating mode with gain 1 + 2ρ/m per step for a node enclosed
    /// by one grain of lattice mass m (a 2 × 2 map; it is the instability the demo
    /// scenario showed, growing ~1 %/step in such pockets); with the velocity after the
    /// force (backward Euler in both) the gain is 1/(1 + 2ρ/m). Grains in stiff contact
    /// vibrate with a period near two LBM steps (2π √(m/2K_n) ≈ 2.4 δt_LBM for a pair of
    /// the smallest demo grains, shorter with more contacts),
    /// and the end-of-step velocity aliases that vibration onto the same mode (measured:
    /// growth ~0.2 %/step); the mean over the sub-steps filters it. Momentum is then
    /// conserved only up to ζ (v̄ − v₀) per step, which sums to ζ (v_end − v_start)/2
    /// over a run rather than drifting; the conservation tests turn it off.
    pub implicit_drag: bool,
    /// Added-mass stabilisation (the "virtual mass" of Schwarz, Kempe & Fröhlich 2015,
    /// J. Comput. Phys. 281, 591, doi:10.1016/j.jcp.2014.10.039): each grain's inertia is
    /// raised by m_v = C_v ρ_f V (and I_v = C_v · 2/5 ρ_f V R²) and the force
    /// m_v a_prev — a_prev its mean acceleration over the previous LBM step — is added,
    /// so the dynamics are unchanged while the grain accelerates steadily, to O(δt ȧ).
    /// The explicit exchange answers a grain's velocity change within one step, as an
    /// added mass m_a would, and the step-to-step update amplifies the sign-alternating
    /// mode by m_a/m (unstable above 1, for any δt: the classic added-mass instability
    /// of partitioned fluid–structure coupling); with m_v the factor is
    /// (m_a − m_v)/(m + m_v). Grains caged by neighbours a few nodes apart have m_a of
    /// order m; C_v is this coefficient. 0: off.
    pub virtual_mass_coefficient: f64,
}

impl Default for CouplingParams {
    fn default() -> Self {
        Self {
            rule: MomentumRule::Ladd,
            fallback_density: 1.0,
            reference_density: None,
            implicit_drag: true,
            virtual_mass_coefficient: 0.0,
        }
    }
}

/// Mass bookkeeping of the fluid, lattice units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MassLedger {
    /// Fluid mass when the coupling started (after the first mapping).
    pub initial: f64,
    /// Mass removed with covered nodes.
    pub covered: f64,
    /// Mass added to refilled nodes.
    pub refilled: f64,
    pub covered_nodes: u64,
    pub refilled_nodes: u64,
}

/// The coupling between one fluid and a fixed set of grains.
pub struct FluidGrainCoupling {
    pub(crate) params: CouplingParams,
    pub(crate) map: OwnershipMap,
    // --- scratch ---
    /// Per grain, the sums of the link pass.
    pub(crate) links: Vec<link_pass::Acc>,
    pub(crate) exchange: Vec<GrainForce>,
    /// Per grain, the isotropic Ladd drag [ζ_t, ζ_r] of the last step (lattice units).
    pub(crate) drag: Vec<[f64; 2]>,
    pub(crate) shan_chen: Vec<GrainForce>,
    pub(crate) node_changes: Vec<GrainForce>,
    pub(crate) total: Vec<GrainForce>,
    // --- diagnostics ---
    pub(crate) ledger: MassLedger,
    times: StageTimes,
}

impl FluidGrainCoupling {
    /// Registers one body per grain in `fluid` and maps the grains (the nodes they cover
    /// are removed without momentum accounting: this is the initial condition).
    pub fn new<L: Lattice, T: Real>(
        fluid: &mut Fluid<L, T>,
        grains: &[GrainLu],
        params: CouplingParams,
    ) -> Result<Self, CouplingError> {
        if !(params.virtual_mass_coefficient.is_finite() && params.virtual_mass_coefficient >= 0.0)
        {
            return Err(CouplingError::invalid(
                "virtual_mass_coefficient",
                params.virtual_mass_coefficient,
                "finite and ≥ 0",
            ));
        }
        if !(params.fallback_density.is_finite() && params.fallback_density > 0.0) {
            return Err(CouplingError::invalid(
                "fallback_density",
                params.fallback_density,
                "> 0",
            ));
        }
        OwnershipMap::check_fits(&fluid.grid(), grains)?;
        let first = fluid.bodies().len() as u32;
        for g in grains {
            fluid.add_body(g.motion());
        }
        let mut map = OwnershipMap::new(first, grains.len());
        map.update(fluid, grains);
        let n = grains.len();
        Ok(Self {
            params,
            map,
            links: vec![link_pass::Acc::default(); n],
            exchange: vec![GrainForce::default(); n],
            drag: vec![[0.0; 2]; n],
            shan_chen: vec![GrainForce::default(); n],
            node_changes: vec![GrainForce::default(); n],
            total: vec![GrainForce::default(); n],
            ledger: MassLedger {
                initial: fluid.total_mass(),
                ..Default::default()
            },
            times: StageTimes::default(),
        })
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.total.len()
    }

    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.total.is_empty()
    }

    /// Body id of grain `p` in the fluid.
    pub fn body(&self, p: usize) -> u32 {
        self.map.body(p)
    }

    /// Wall time per stage so far.
    pub fn times(&self) -> &StageTimes {
        &self.times
    }

    /// Mutable stage times (the DEM stage is added by the caller).
    pub fn times_mut(&mut self) -> &mut StageTimes {
        &mut self.times
    }

    /// Mass bookkeeping.
    pub fn ledger(&self) -> &MassLedger {
        &self.ledger
    }

    /// Relative fluid mass drift (M(t) − M(0))/M(0), an O(n) sum; M(0) is the mass when
    /// the coupling was built or last [`Self::reset_mass_reference`]d.
    pub fn mass_drift<L: Lattice, T: Real>(&self, fluid: &Fluid<L, T>) -> f64 {
        (fluid.total_mass() - self.ledger.initial) / self.ledger.initial
    }

    /// Takes the fluid's present mass as M(0) of [`Self::mass_drift`]: after a set-up
    /// step that changes the mass on purpose (placing bubbles replaces liquid by vapour),
    /// so that the drift measures only what the dynamics do.
    pub fn reset_mass_reference<L: Lattice, T: Real>(&mut self, fluid: &Fluid<L, T>) {
        self.ledger.initial = fluid.total_mass();
    }

    /// Total hydrodynamic force and torque of the last step (lattice units).
    pub fn forces(&self) -> &[GrainForce] {
        &self.total
    }

    /// The momentum-exchange part of the last step.
    pub fn exchange_forces(&self) -> &[GrainForce] {
        &self.exchange
    }

    /// The isotropic Ladd drag [ζ_t, ζ_r] of each grain at the last step, lattice units
    /// (force per lattice velocity, torque per radian per step).
    pub fn drag(&self) -> &[[f64; 2]] {
        &self.drag
    }

    /// The Shan–Chen (fluid–solid) part of the last step.
    pub fn shan_chen_forces(&self) -> &[GrainForce] {
        &self.shan_chen
    }

    /// The covered/uncovered-node part of the last step.
    pub fn node_change_forces(&self) -> &[GrainForce] {
        &self.node_changes
    }

    /// Solid nodes of grain `p` at the last step.
    pub fn solid_nodes(&self, p: usize) -> &[usize] {
        self.map.owned(p)
    }

    /// One LBM step with the grains at `grains` (lattice units); returns the force and
    /// torque on each grain. `with_moments` records ρ and u in the fluid. The bounce-back
    /// uses the grains' motion as given: [`Self::begin`] and [`Self::finish`] with the
    /// same `grains`.
    pub fn advance<L: Lattice, T: Real>(
        &mut self,
        fluid: &mut Fluid<L, T>,
        grains: &[GrainLu],
        with_moments: bool,
    ) -> Result<&[GrainForce], CouplingError> {
        self.begin(fluid, grains)?;
        self.finish(fluid, grains, with_moments)?;
        Ok(&self.total)
    }

    /// First half of a step, before any population moves: maps the grains at `grains`
    /// (covered and uncovered nodes), brings ψ up to date ([`Fluid::prepare`]) and
    /// computes each grain's force and torque — the momentum exchange with the
    /// populations the coming bounce-back reflects, its Ladd term at the motion in
    /// `grains`, and the Shan–Chen force of the coming step on the solid nodes.
    pub fn begin<L: Lattice, T: Real>(
        &mut self,
        fluid: &mut Fluid<L, T>,
        grains: &[GrainLu],
    ) -> Result<&[GrainForce], CouplingError> {
        if grains.len() != self.len() {
            return Err(CouplingError::invalid(
                "grains",
                grains.len(),
                "the number of grains the coupling was built with",
            ));
        }
        let mut times = self.times;
        timed(&mut times.mapping, || self.map_grains(fluid, grains));
        self.exchange(fluid, &mut times);
        self.times = times;
        for p in 0..self.len() {
            let mut t = self.exchange[p];
            t.add(self.shan_chen[p].force, self.shan_chen[p].torque);
            t.add(self.node_changes[p].force, self.node_changes[p].torque);
            self.total[p] = t;
        }
        Ok(&self.total)
    }

    /// Second half: the stream–collide step, whose bounce-back moves each grain's solid
    /// with the velocity and angular velocity of `motion` (lattice units; the centres
    /// must be those given to [`Self::begin`], whose mapping this step uses).
    pub fn finish<L: Lattice, T: Real>(
        &mut self,
        fluid: &mut Fluid<L, T>,
        motion: &[GrainLu],
        with_moments: bool,
    ) -> Result<(), CouplingError> {
        if motion.len() != self.len() {
            return Err(CouplingError::invalid(
                "grains",
                motion.len(),
                "the number of grains the coupling was built with",
            ));
        }
        for (p, g) in motion.iter().enumerate() {
            fluid.set_body_motion(self.map.body(p), g.motion());
        }
        book_staging(fluid, &mut self.times, |f| {
            if with_moments {
                f.step_with_moments()
            } else {
                f.step()
            }
        });
        Ok(())
    }

    /// Stage 1: body motions, ownership, covered and uncovered nodes.
    fn map_grains<L: Lattice, T: Real>(&mut self, fluid: &mut Fluid<L, T>, grains: &[GrainLu]) {
        for (p, g) in grains.iter().enumerate() {
            fluid.set_body_motion(self.map.body(p), g.motion());
        }
        let changes = self.map.update(fluid, grains);
        self.node_changes.fill(GrainForce::default());
        for &(node, p) in &changes.covered {
            let (imp, ang, m) = refill::cover(fluid, node, &grains[p].motion());
            self.node_changes[p].add(imp, ang);
            self.ledger.covered += m;
            self.ledger.covered_nodes += 1;
        }
        let fresh: Vec<usize> = {
            let mut v: Vec<usize> = changes.uncovered.iter().map(|&(n, _)| n).collect();
            v.sort_unstable();
            v
        };
        let rho: Vec<[f64; 2]> = changes
            .uncovered
            .iter()
            .map(|&(node, _)| {
                refill::neighbour_density(fluid, node, &fresh)
                    .unwrap_or([self.params.fallback_density, 0.0])
            })
            .collect();
        for (&(node, p), &r) in changes.uncovered.iter().zip(&rho) {
            let (imp, ang, m) = refill::refill(fluid, node, r, &grains[p].motion());
            self.node_changes[p].add(imp, ang);
            self.ledger.refilled += m;
            self.ledger.refilled_nodes += 1;
        }
    }

    /// Stages 2 and 4 ([`crate::link_pass`]): the fluid's first staging of the step
    /// ([`Fluid::prepare_with`]) sums the momentum exchange with the populations the
    /// coming bounce-back reflects, node by node as it stages them; then one pass over
    /// the links sums the Shan–Chen force between the fluid and each grain's solid nodes
    /// from the ψ that staging produced.
    fn exchange<L: Lattice, T: Real>(&mut self, fluid: &mut Fluid<L, T>, times: &mut StageTimes) {
        let sc = fluid.params().shan_chen;
        let psi_ref = match (sc, self.params.reference_density) {
            (Some(sc), Some(r)) => sc.potential.psi(r, sc.g),
            _ => 0.0,
        };
        let lp = link_pass::LinkParams {
            first: self.map.body(0),
            count: self.len(),
            rule: self.params.rule,
            rho_ref: self.params.reference_density.unwrap_or(0.0),
            psi_ref,
        };
        // With solids at the constant ψ(ρ_w) the Shan–Chen solid force is summed in the
        // same pass, row by row once the row's ψ is known; neutral wetting (ψ of the
        // solids from the whole pass) takes a pass of its own below.
        let fused_sc = sc.filter(|s| s.wall_psi_is_constant()).map(|s| s.g);
        let hook = link_pass::ExchangeHook {
            params: lp,
            shan_chen_g: fused_sc,
        };
        let planes = book_staging(fluid, times, |f| f.prepare_with(&hook));
        timed(&mut times.momentum_exchange, || {
            self.links.clear();
            self.links.resize(self.len(), link_pass::Acc::default());
            link_pass::reduce(&planes, &mut self.links);
        });
        if let (Some(s), None) = (sc, fused_sc) {
            timed(&mut times.momentum_exchange, || {
                let inp = link_pass::ShanChenInput {
                    grid: fluid.grid(),
                    staged: fluid.staged_links(),
                    bodies: fluid.bodies(),
                    psi: fluid.psi(),
                    g: s.g,
                    gas: s
                        .gas
                        .map(|gas| (fluid.gas_density().unwrap_or(&[]), gas.g_wg)),
                };
                link_pass::reduce(&link_pass::shan_chen::<L>(&inp, &lp), &mut self.links);
            });
        }
        for (p, a) in self.links.iter().enumerate() {
            let x = a.exchange();
            self.exchange[p] = GrainForce {
                force: x.force,
                torque: x.torque,
            };
            self.drag[p] = x.drag;
            self.shan_chen[p] = GrainForce {
                force: a.sc_force,
                torque: a.sc_torque,
            };
        }
    }
}

/// Runs a fluid pass `f`, booking the bounce-back staging inside it (the fluid's
/// thread-summed staging time over the thread count) under `bounce_back` and the rest
/// under `lbm`.
fn book_staging<L: Lattice, T: Real, R>(
    fluid: &mut Fluid<L, T>,
    times: &mut StageTimes,
    f: impl FnOnce(&mut Fluid<L, T>) -> R,
) -> R {
    let busy0 = fluid.staging_seconds();
    let t = std::time::Instant::now();
    let r = f(fluid);
    let wall = t.elapsed().as_secs_f64();
    let share = ((fluid.staging_seconds() - busy0) / rayon::current_num_threads() as f64).min(wall);
    times.bounce_back += share;
    times.lbm += wall - share;
    r
}
