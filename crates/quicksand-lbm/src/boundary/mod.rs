//! Boundaries: solid nodes (static or moving, halfway bounce-back), and a constant
//! pressure (density) face. Periodicity is the default everywhere else.

pub mod bounce_back;
pub mod moving_wall;
pub mod pressure;

/// Owner value of a fluid node.
pub const FLUID: u32 = u32::MAX;

/// Rigid motion of a solid body, lattice units: the wall velocity at a point p is
/// v + ω × (p − c), with p − c taken by minimum image in the periodic box.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyMotion {
    pub velocity: [f64; 3],
    pub omega: [f64; 3],
    pub center: [f64; 3],
}

impl BodyMotion {
    /// A body at rest.
    pub const STATIC: BodyMotion = BodyMotion {
        velocity: [0.0; 3],
        omega: [0.0; 3],
        center: [0.0; 3],
    };

    /// Velocity at point `p` of a box of size `dims` (minimum image for the lever arm).
    #[inline]
    pub fn velocity_at(&self, p: [f64; 3], dims: [f64; 3]) -> [f64; 3] {
        if self.omega == [0.0; 3] {
            return self.velocity;
        }
        self.velocity_with_lever(self.lever(p, dims))
    }

    /// The lever from the centre to point `p` of a box of size `dims`, minimum image.
    #[inline(always)]
    pub fn lever(&self, p: [f64; 3], dims: [f64; 3]) -> [f64; 3] {
        let mut r = [0.0; 3];
        for c in 0..3 {
            let mut d = p[c] - self.center[c];
            // Minimum image. Within 0.49 of the box, d/dims rounds to ±0 and the correction
            // subtracts ±0: skipping it (and its division) gives the same bits.
            if d.abs() >= 0.49 * dims[c] {
                d -= dims[c] * (d / dims[c]).round();
            }
            r[c] = d;
        }
        r
    }

    /// v + ω × r for the lever r ([`Self::velocity_at`] with the lever known).
    #[inline(always)]
    pub fn velocity_with_lever(&self, r: [f64; 3]) -> [f64; 3] {
        if self.omega == [0.0; 3] {
            return self.velocity;
        }
        let w = self.omega;
        [
            self.velocity[0] + w[1] * r[2] - w[2] * r[1],
            self.velocity[1] + w[2] * r[0] - w[0] * r[2],
            self.velocity[2] + w[0] * r[1] - w[1] * r[0],
        ]
    }
}
