//! Floquet multipliers of a periodic orbit (the eigenvalues of its monodromy matrix), its
//! stability and the way it is lost.
//!
//! An orbit is asymptotically stable when every nontrivial multiplier lies inside the unit
//! circle. The multiplier of largest modulus (the critical one) says how stability is lost when it
//! leaves the circle (Seydel, *Practical Bifurcation and Stability Analysis*, 2010, ch. 7):
//! through +1 (a fold, or a symmetry-breaking pitchfork), through -1 (period doubling), or as a
//! complex pair `exp(+-i theta)` (Neimark-Sacker: a torus, quasi-periodic motion with the second
//! frequency theta / (2 pi T)). An autonomous orbit (free whirl) has a trivial multiplier 1 (the
//! phase along the orbit), identified as the real multiplier nearest to 1 and excluded.

use faer::{c64, MatRef};

use crate::error::{Error, Result};

/// How stability is lost (or would be) through the critical multiplier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    /// A real multiplier at +1: a fold (or a symmetry-breaking pitchfork).
    Fold,
    /// A real multiplier at -1: period doubling.
    PeriodDoubling,
    /// A complex pair at exp(+-i angle), angle in (0, pi) rad: Neimark-Sacker (torus).
    NeimarkSacker { angle: f64 },
}

/// A multiplier and the crossing it stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Critical {
    /// The multiplier (for a complex pair, the one with positive imaginary part).
    pub value: c64,
    /// |value|.
    pub modulus: f64,
    pub crossing: Crossing,
}

/// The multipliers and the stability of an orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// The nontrivial multipliers, by decreasing modulus.
    pub multipliers: Vec<c64>,
    /// The trivial multiplier of an autonomous orbit (close to 1; its distance to 1 measures the
    /// accuracy of the monodromy).
    pub trivial: Option<c64>,
    /// Every nontrivial multiplier inside the unit circle.
    pub stable: bool,
    /// Number of nontrivial multipliers outside the unit circle.
    pub unstable: usize,
    /// The multiplier of largest modulus.
    pub critical: Option<Critical>,
}

/// A multiplier counts as real when |Im| <= REAL_TOL max(1, |mu|).
pub const REAL_TOL: f64 = 1e-10;

fn modulus(z: c64) -> f64 {
    z.re.hypot(z.im)
}

fn is_real(z: c64) -> bool {
    z.im.abs() <= REAL_TOL * modulus(z).max(1.0)
}

impl Floquet {
    /// The multipliers of `monodromy` (square); `autonomous` excludes the trivial one.
    pub fn new(monodromy: MatRef<'_, f64>, autonomous: bool) -> Result<Self> {
        let m = monodromy.nrows();
        if m == 0 || monodromy.ncols() != m {
            return Err(Error::invalid("monodromy", format!("{}x{}", m, monodromy.ncols()), "must be square and non-empty"));
        }
        if (0..m).any(|j| (0..m).any(|i| !monodromy[(i, j)].is_finite())) {
            return Err(Error::invalid("monodromy", "non-finite", "every entry must be finite"));
        }
        // balanced first: the monodromy mixes displacement and velocity scales
        let mut mu = crate::analysis::eigen::balanced_eigenvalues(&monodromy.to_owned()).map_err(|e| Error::NoConvergence(format!("Floquet multipliers: {e}")))?;
        let trivial = if autonomous {
            let (i, _) = mu
                .iter()
                .enumerate()
                .map(|(i, z)| (i, (z.re - 1.0).hypot(z.im)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("non-empty");
            Some(mu.remove(i))
        } else {
            None
        };
        mu.sort_by(|a, b| modulus(*b).total_cmp(&modulus(*a)).then(b.im.total_cmp(&a.im)));
        let unstable = mu.iter().filter(|z| modulus(**z) > 1.0).count();
        let critical = mu.first().map(|&z| {
            let crossing = if is_real(z) {
                if z.re >= 0.0 {
                    Crossing::Fold
                } else {
                    Crossing::PeriodDoubling
                }
            } else {
                Crossing::NeimarkSacker { angle: z.im.atan2(z.re).abs() }
            };
            let value = if z.im < 0.0 { c64::new(z.re, -z.im) } else { z };
            Critical { value, modulus: modulus(z), crossing }
        });
        Ok(Floquet { stable: unstable == 0 && mu.iter().all(|z| modulus(*z) < 1.0), multipliers: mu, trivial, unstable, critical })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;
    use faer::Mat;

    /// A block-diagonal matrix with the given real eigenvalues and complex pairs
    /// (r, angle) -> r [[cos, -sin], [sin, cos]], hidden by a similarity transform.
    fn with_spectrum(real: &[f64], pairs: &[(f64, f64)]) -> Mat<f64> {
        let m = real.len() + 2 * pairs.len();
        let mut d = Mat::<f64>::zeros(m, m);
        for (i, &r) in real.iter().enumerate() {
            d[(i, i)] = r;
        }
        for (k, &(r, a)) in pairs.iter().enumerate() {
            let i = real.len() + 2 * k;
            d[(i, i)] = r * a.cos();
            d[(i, i + 1)] = -r * a.sin();
            d[(i + 1, i)] = r * a.sin();
            d[(i + 1, i + 1)] = r * a.cos();
        }
        let p = Mat::from_fn(m, m, |i, j| if i == j { 2.0 } else { 0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.5 });
        let pinv = p.partial_piv_lu().inverse();
        &(&p * &d) * &pinv
    }

    #[test]
    fn classification_of_the_critical_multiplier() {
        let f = Floquet::new(with_spectrum(&[0.5, -0.2], &[(0.9, 0.7)]).as_ref(), false).unwrap();
        assert!(f.stable && f.unstable == 0);
        let c = f.critical.unwrap();
        assert!((c.modulus - 0.9).abs() < 1e-12);
        assert!(matches!(c.crossing, Crossing::NeimarkSacker { angle } if (angle - 0.7).abs() < 1e-12));
        assert!(c.value.im > 0.0);
        assert_eq!(f.multipliers.len(), 4);

        let f = Floquet::new(with_spectrum(&[-1.05, 0.3, 0.1], &[(0.5, 2.0)]).as_ref(), false).unwrap();
        assert!(!f.stable && f.unstable == 1);
        assert_eq!(f.critical.unwrap().crossing, Crossing::PeriodDoubling);

        let f = Floquet::new(with_spectrum(&[1.2, 0.3], &[]).as_ref(), false).unwrap();
        assert_eq!(f.critical.unwrap().crossing, Crossing::Fold);

        // autonomous: the multiplier nearest to 1 is the trivial one, even next to a larger one
        let f = Floquet::new(with_spectrum(&[1.0 + 1e-9, 0.95, -0.4], &[(0.3, 1.0)]).as_ref(), true).unwrap();
        assert!((f.trivial.unwrap().re - 1.0).abs() < 1e-8);
        assert!(f.stable);
        assert!((f.critical.unwrap().modulus - 0.95).abs() < 1e-12);
        assert_eq!(f.multipliers.len(), 4);

        assert!(Floquet::new(Mat::<f64>::zeros(2, 3).as_ref(), false).is_err());
        let mut nan = Mat::<f64>::identity(2, 2);
        nan[(0, 1)] = f64::NAN;
        assert!(Floquet::new(nan.as_ref(), false).is_err());
    }
}
