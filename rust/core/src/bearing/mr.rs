//! MR squeeze-film bearing: bi-viscous Bingham film (quadrature on the positive arc) + magnetic pull.
//! STUB: to be implemented.

use super::{Bearing, ForceJacobian, JournalState};
use crate::error::Result;
use crate::model::MrBearingSpec;

#[derive(Debug, Clone)]
pub struct MrBearing {
    pub spec: MrBearingSpec,
}

impl MrBearing {
    pub fn new(spec: &MrBearingSpec) -> Result<Self> {
        Ok(Self { spec: *spec })
    }
}

impl Bearing for MrBearing {
    fn clearance(&self) -> f64 {
        self.spec.clearance
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, _s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        todo!("MR bearing")
    }
    fn name(&self) -> String {
        format!("MR bearing at node {}", self.spec.node)
    }
}
