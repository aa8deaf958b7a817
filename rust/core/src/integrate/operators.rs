//! The assembled operators of a stepper: the scheme, the linear part's factorizations per step
//! size and speed ([`LevelCache`]), the band model and the mass solver.

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;

use super::banded::BandModel;
use super::level::LevelCache;
use super::scheme::Scheme;

/// The operators of the linear part.
pub(super) struct Operators {
    pub scheme: Scheme,
    /// G = 0 (no gyroscopic coupling: the speed does not enter the linear part)
    pub g_is_zero: bool,
    pub levels: LevelCache,
    /// the band form of the linear part (None: dense operators)
    pub band: Option<BandModel>,
    /// dense LU of M (without `band`): initial accelerations and the acceleration rows of
    /// tangents
    pub m_lu: Option<PartialPivLu<f64>>,
}

impl Operators {
    /// Solve M x = r in place (original numbering).
    pub fn solve_mass(&self, r: &mut [f64]) {
        match (&self.band, &self.m_lu) {
            (Some(b), _) => b.solve_original(&b.m_lu, r),
            (None, Some(lu)) => {
                let mut m = Mat::from_fn(r.len(), 1, |i, _| r[i]);
                lu.solve_in_place(m.as_mut());
                for (i, ri) in r.iter_mut().enumerate() {
                    *ri = m[(i, 0)];
                }
            }
            (None, None) => unreachable!("a stepper has a dense or a band mass solver"),
        }
    }
}
