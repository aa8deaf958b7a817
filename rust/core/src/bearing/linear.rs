//! Linear bearing: F = -K q - C q' with 8 coefficients. Assembled into the global matrices; this
//! module also gives it the [`super::Bearing`] interface for uniform force evaluation.

use super::{Bearing, ForceJacobian, JournalState};
use crate::error::Result;
use crate::model::LinearBearing;

impl Bearing for LinearBearing {
    fn clearance(&self) -> f64 {
        f64::INFINITY
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        let jac = [
            [-self.kxx, -self.kxy, -self.cxx, -self.cxy],
            [-self.kyx, -self.kyy, -self.cyx, -self.cyy],
        ];
        let st = [s.x, s.y, s.vx, s.vy];
        let f = |r: &[f64; 4]| r.iter().zip(st.iter()).map(|(a, b)| a * b).sum::<f64>();
        Ok(ForceJacobian { force: [f(&jac[0]), f(&jac[1])], jac })
    }
    fn name(&self) -> String {
        format!("linear bearing at node {}", self.node)
    }
}
