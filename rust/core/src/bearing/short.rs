//! Short journal bearing (Ocvirk), Newtonian film, Gumbel condition on the moving positive arc.
//! STUB: to be implemented.

use super::{Bearing, ForceJacobian, JournalState};
use crate::error::Result;
use crate::model::ShortBearingSpec;

#[derive(Debug, Clone)]
pub struct ShortBearing {
    pub spec: ShortBearingSpec,
}

impl ShortBearing {
    pub fn new(spec: &ShortBearingSpec) -> Result<Self> {
        Ok(Self { spec: *spec })
    }
}

impl Bearing for ShortBearing {
    fn clearance(&self) -> f64 {
        self.spec.clearance
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, _s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        todo!("short bearing")
    }
    fn name(&self) -> String {
        format!("short bearing at node {}", self.spec.node)
    }
}
