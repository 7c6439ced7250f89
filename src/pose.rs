//! Placement in the world: `x = c + R(θ) p` with a translation c and a unit quaternion
//! θ = (s, w1, w2, w3), scalar first (paper eq. 1, spec §5.2).
//!
//! The rotational Jacobian is `B = ∂(R p)/∂θ = −R [p]× G(θ)` with `G = 2 [−w | s I − [w]×]`;
//! `B θ = 0` and B is the exact Jacobian of `R(θ/|θ|) p` at a unit θ.

use crate::math::{Mat3, Vec3};
use nalgebra::{Matrix3x4, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// Translation and rotation of a model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Translation c (user units).
    pub center: [f64; 3],
    /// Unit quaternion (w, x, y, z), scalar first. Normalised on use.
    pub rotation: [f64; 4],
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// The skew matrix `[a]×` with `[a]× b = a × b`.
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

impl Pose {
    /// No translation, no rotation.
    pub const IDENTITY: Self = Self {
        center: [0.0; 3],
        rotation: [1.0, 0.0, 0.0, 0.0],
    };

    /// From a translation and a rotation matrix-free unit quaternion.
    pub fn new(center: Vec3, q: UnitQuaternion<f64>) -> Self {
        Self {
            center: center.into(),
            rotation: [q.w, q.i, q.j, q.k],
        }
    }

    /// The translation as a vector.
    pub fn c(&self) -> Vec3 {
        Vec3::from(self.center)
    }

    /// The rotation as a unit quaternion (normalising the stored one).
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        let [w, x, y, z] = self.rotation;
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
    }

    /// R(θ/|θ|) (spec §5.2 matrix).
    pub fn rotation_matrix(&self) -> Mat3 {
        self.quaternion().to_rotation_matrix().into_inner()
    }

    /// Renormalises the quaternion in place (after a step); a zero or non-finite one becomes identity.
    pub fn normalize(&mut self) {
        let n = self.rotation.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n.is_finite() && n > 1e-12 {
            self.rotation.iter_mut().for_each(|x| *x /= n);
        } else {
            self.rotation = [1.0, 0.0, 0.0, 0.0];
        }
    }

    /// `G(θ) = 2 [−w | s I − [w]×]` (3×4) for the stored (unit) quaternion.
    pub fn g_matrix(&self) -> Matrix3x4<f64> {
        let [s, w1, w2, w3] = self.rotation;
        let w = Vec3::new(w1, w2, w3);
        let m = Mat3::identity() * s - skew(&w);
        let mut g = Matrix3x4::zeros();
        g.set_column(0, &(-w * 2.0));
        for k in 0..3 {
            g.set_column(k + 1, &(m.column(k) * 2.0));
        }
        g
    }

    /// `B(p) = −R [p]× G` (3×4), the Jacobian of `R p` with respect to θ.
    pub fn b_matrix(&self, r: &Mat3, g: &Matrix3x4<f64>, p: &Vec3) -> Matrix3x4<f64> {
        -(r * skew(p)) * g
    }

    /// World point `c + R p`.
    pub fn apply(&self, p: &Vec3) -> Vec3 {
        self.c() + self.rotation_matrix() * p
    }

    /// Body point `Rᵀ (x − c)`.
    pub fn inverse_apply(&self, x: &Vec3) -> Vec3 {
        self.rotation_matrix().transpose() * (x - self.c())
    }
}
