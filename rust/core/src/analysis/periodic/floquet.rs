//! Floquet multipliers of a periodic orbit (the eigenvalues of its monodromy matrix), its
//! stability and the way it is lost.
//!
//! An orbit is asymptotically stable when every nontrivial multiplier lies inside the unit
//! circle. The multiplier of largest modulus (the critical one) says how stability is lost when it
//! leaves the circle (Seydel, *Practical Bifurcation and Stability Analysis*, 2010, ch. 7):
//! through +1 (a fold, or a symmetry-breaking pitchfork), through -1 (period doubling), or as a
//! complex pair `exp(+-i theta)` (Neimark-Sacker: a torus, quasi-periodic motion with the second
//! frequency theta / (2 pi T)). An autonomous orbit (free whirl) has a trivial multiplier 1 (the
//! phase along the orbit), excluded. The modes the time step does not resolve are kept out of the
//! verdict ([`crate::analysis::spectrum`]).

use faer::{c64, MatRef};

use crate::analysis::spectrum::{multiplier_spectrum, MapContext, Spectrum};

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
    /// Per multiplier: the time step resolves its mode (see [`crate::analysis::spectrum`]); the
    /// verdict uses only these.
    pub resolved: Vec<bool>,
    /// Per multiplier: the frequency of its mode, rad/s (|v| / |q| of its eigenvector; NaN
    /// without a map context).
    pub frequencies: Vec<f64>,
    /// The trivial multiplier of an autonomous orbit (close to 1; its distance to 1 measures the
    /// accuracy of the monodromy).
    pub trivial: Option<c64>,
    /// No resolved nontrivial multiplier outside the unit circle (one on it, within
    /// [`crate::analysis::spectrum::MULTIPLIER_TOL`], counts as not outside).
    pub stable: bool,
    /// Number of resolved nontrivial multipliers outside the unit circle.
    pub unstable: usize,
    /// Multipliers of unresolved modes outside the unit circle (not in the verdict: a transient
    /// with the same step would show them; more steps per period remove them).
    pub unresolved_unstable: usize,
    /// The resolved multiplier of largest modulus.
    pub critical: Option<Critical>,
    /// Every value with its mode.
    pub spectrum: Spectrum,
}

fn modulus(z: c64) -> f64 {
    z.re.hypot(z.im)
}

/// A multiplier counts as real when |Im| <= REAL_TOL max(1, |mu|).
pub const REAL_TOL: f64 = 1e-10;

fn is_real(z: c64) -> bool {
    z.im.abs() <= REAL_TOL * modulus(z).max(1.0)
}

impl Floquet {
    /// The multipliers of `monodromy` (square); `autonomous` excludes the trivial one. Every
    /// multiplier counts as resolved and the trivial one is the real one nearest 1: use
    /// [`Floquet::with_context`] for the multipliers of a rotor's period map.
    pub fn new(monodromy: MatRef<'_, f64>, autonomous: bool) -> Result<Self> {
        Self::build(monodromy, autonomous, None)
    }

    /// The multipliers of a period map's monodromy, with the modes its time step does not
    /// resolve kept out of the verdict and the trivial multiplier found by its eigenvector.
    pub fn with_context(
        monodromy: MatRef<'_, f64>,
        autonomous: bool,
        ctx: &MapContext,
    ) -> Result<Self> {
        Self::build(monodromy, autonomous, Some(ctx))
    }

    fn build(
        monodromy: MatRef<'_, f64>,
        autonomous: bool,
        ctx: Option<&MapContext>,
    ) -> Result<Self> {
        let m = monodromy.nrows();
        if m == 0 || monodromy.ncols() != m {
            return Err(Error::invalid(
                "monodromy",
                format!("{}x{}", m, monodromy.ncols()),
                "must be square and non-empty",
            ));
        }
        if (0..m).any(|j| (0..m).any(|i| !monodromy[(i, j)].is_finite())) {
            return Err(Error::invalid(
                "monodromy",
                "non-finite",
                "every entry must be finite",
            ));
        }
        // balanced first: the monodromy mixes displacement and velocity scales
        let spectrum = multiplier_spectrum(&monodromy.to_owned(), autonomous, ctx)?;
        Ok(Self::from_spectrum(spectrum))
    }

    /// The verdict of a classified spectrum of multipliers.
    pub fn from_spectrum(spectrum: Spectrum) -> Self {
        let critical = spectrum.modes.iter().find(|m| m.resolved).map(|md| {
            let z = md.value;
            let crossing = if is_real(z) {
                if z.re >= 0.0 {
                    Crossing::Fold
                } else {
                    Crossing::PeriodDoubling
                }
            } else {
                Crossing::NeimarkSacker {
                    angle: z.im.atan2(z.re).abs(),
                }
            };
            let value = if z.im < 0.0 { c64::new(z.re, -z.im) } else { z };
            Critical {
                value,
                modulus: modulus(z),
                crossing,
            }
        });
        Floquet {
            multipliers: spectrum.values(),
            resolved: spectrum.modes.iter().map(|m| m.resolved).collect(),
            frequencies: spectrum.modes.iter().map(|m| m.omega).collect(),
            trivial: spectrum.trivial.as_ref().map(|m| m.value),
            stable: spectrum.stable(),
            unstable: spectrum.unstable,
            unresolved_unstable: spectrum.unresolved_unstable,
            critical,
            spectrum,
        }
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
        let p = Mat::from_fn(m, m, |i, j| {
            if i == j {
                2.0
            } else {
                0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.5
            }
        });
        let pinv = p.partial_piv_lu().inverse();
        &(&p * &d) * &pinv
    }

    #[test]
    fn classification_of_the_critical_multiplier() {
        let f = Floquet::new(with_spectrum(&[0.5, -0.2], &[(0.9, 0.7)]).as_ref(), false).unwrap();
        assert!(f.stable && f.unstable == 0);
        let c = f.critical.unwrap();
        assert!((c.modulus - 0.9).abs() < 1e-12);
        assert!(
            matches!(c.crossing, Crossing::NeimarkSacker { angle } if (angle - 0.7).abs() < 1e-12)
        );
        assert!(c.value.im > 0.0);
        assert_eq!(f.multipliers.len(), 4);

        let f = Floquet::new(
            with_spectrum(&[-1.05, 0.3, 0.1], &[(0.5, 2.0)]).as_ref(),
            false,
        )
        .unwrap();
        assert!(!f.stable && f.unstable == 1);
        assert_eq!(f.critical.unwrap().crossing, Crossing::PeriodDoubling);

        let f = Floquet::new(with_spectrum(&[1.2, 0.3], &[]).as_ref(), false).unwrap();
        assert_eq!(f.critical.unwrap().crossing, Crossing::Fold);

        // autonomous: the multiplier nearest to 1 is the trivial one, even next to a larger one
        let f = Floquet::new(
            with_spectrum(&[1.0 + 1e-9, 0.95, -0.4], &[(0.3, 1.0)]).as_ref(),
            true,
        )
        .unwrap();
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
