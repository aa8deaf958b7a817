//! The constitutive law of an MR fluid, shared by every MR film (the journal bearing of
//! [`super::mr`], the squeeze-film damper of [`super::sfd`], and any film that supplies a local
//! shear rate and field): the yield stress tau0(H) and the bi-viscous Bingham apparent viscosity.
//!
//! Bi-viscous law (the reference paper's eq. 5 with its typo fixed): with the critical shear rate
//! gd_c = tau0 / (mu_p - mu_f),
//!
//! ```text
//! mu = mu_p                 if gd <= gd_c   (pre-yield: the structured fluid creeps at mu_p)
//! mu = mu_f + tau0 / gd     if gd >  gd_c   (post-yield: Bingham, continuous at gd_c)
//! ```
//!
//! Yield laws of the field H in the fluid (A/m): tau0 = A H^2 (the paper), k |H|^n, or
//! tau_s tanh(A H^2 / tau_s) (quadratic at low field, saturating at tau_s).

use crate::model::YieldLaw;

/// Apparent viscosity at one point of a film and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viscosity {
    /// Pa s
    pub mu: f64,
    /// dmu / d(shear rate), Pa s^2 (0 pre-yield)
    pub d_shear_rate: f64,
    /// dmu / d tau0, s (0 pre-yield)
    pub d_yield_stress: f64,
    /// True on the pre-yield branch (mu = mu_p).
    pub pre_yield: bool,
}

/// An MR fluid: post-yield viscosity mu_f, pre-yield cap mu_p > mu_f and the yield law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MrFluid {
    /// Pa s
    pub mu_f: f64,
    /// Pa s
    pub mu_p: f64,
    pub yield_law: YieldLaw,
}

impl MrFluid {
    /// Coefficient of the yield law (A or k); 0 means a Newtonian fluid.
    pub fn coefficient(&self) -> f64 {
        match self.yield_law {
            YieldLaw::Quadratic { coefficient }
            | YieldLaw::Power { coefficient, .. }
            | YieldLaw::Saturating { coefficient, .. } => coefficient,
        }
    }

    /// Yield stress tau0 (Pa) at the field H (A/m, sign ignored) and d tau0 / d|H| (Pa m / A).
    #[inline]
    pub fn yield_stress(&self, field: f64) -> (f64, f64) {
        let h = field.abs();
        match self.yield_law {
            YieldLaw::Quadratic { coefficient } => (coefficient * h * h, 2.0 * coefficient * h),
            YieldLaw::Power {
                coefficient,
                exponent,
            } => {
                if h == 0.0 {
                    return (0.0, 0.0);
                }
                let t = coefficient * h.powf(exponent);
                (t, exponent * t / h)
            }
            YieldLaw::Saturating {
                coefficient,
                saturation,
            } => {
                let t = (coefficient * h * h / saturation).tanh();
                (saturation * t, 2.0 * coefficient * h * (1.0 - t * t))
            }
        }
    }

    /// True where the film is pre-yield: (mu_p - mu_f) gd < tau0 (no division, valid at gd = 0;
    /// never without a yield stress: the field-free fluid is Newtonian with mu_f).
    #[inline]
    pub fn is_pre_yield(&self, shear_rate: f64, tau0: f64) -> bool {
        (self.mu_p - self.mu_f) * shear_rate < tau0
    }

    /// Bi-viscous apparent viscosity at the shear rate gd >= 0 (1/s) and yield stress tau0 >= 0.
    #[inline]
    pub fn viscosity(&self, shear_rate: f64, tau0: f64) -> Viscosity {
        if self.is_pre_yield(shear_rate, tau0) {
            Viscosity {
                mu: self.mu_p,
                d_shear_rate: 0.0,
                d_yield_stress: 0.0,
                pre_yield: true,
            }
        } else if tau0 == 0.0 {
            Viscosity {
                mu: self.mu_f,
                d_shear_rate: 0.0,
                d_yield_stress: 0.0,
                pre_yield: false,
            }
        } else {
            let ig = 1.0 / shear_rate;
            Viscosity {
                mu: self.mu_f + tau0 * ig,
                d_shear_rate: -tau0 * ig * ig,
                d_yield_stress: ig,
                pre_yield: false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::test_support::yield_laws;

    /// The MR bearing's laws and one that saturates within the fields of the tests.
    fn laws() -> Vec<YieldLaw> {
        let mut laws = yield_laws();
        laws.push(YieldLaw::Saturating {
            coefficient: 3.8e-6,
            saturation: 5e4,
        });
        laws
    }

    #[test]
    fn yield_stress_by_hand_and_derivative() {
        let f = |law| MrFluid {
            mu_f: 0.1,
            mu_p: 2.0,
            yield_law: law,
        };
        assert_eq!(
            f(YieldLaw::Quadratic { coefficient: 1e-10 })
                .yield_stress(-3e5)
                .0,
            1e-10 * 9e10
        );
        let p = f(YieldLaw::Power {
            coefficient: 2.0,
            exponent: 1.5,
        })
        .yield_stress(4.0)
        .0;
        assert!((p - 16.0).abs() < 1e-14);
        let s = f(YieldLaw::Saturating {
            coefficient: 1e-6,
            saturation: 4e4,
        })
        .yield_stress(1e6)
        .0;
        assert!((s - 4e4 * (25.0f64).tanh()).abs() < 1e-9);
        for law in laws() {
            let fl = f(law);
            for h in [1e3, 5e4, 2e5, 1e6] {
                let d = 1e-6 * h;
                let num = (fl.yield_stress(h + d).0 - fl.yield_stress(h - d).0) / (2.0 * d);
                let (_, an) = fl.yield_stress(h);
                assert!(
                    (num - an).abs() <= 1e-7 * an.abs().max(1e-30),
                    "{law:?} H {h}: {num} vs {an}"
                );
            }
            assert_eq!(fl.yield_stress(0.0), (0.0, 0.0));
        }
    }

    #[test]
    fn bi_viscous_branches_and_continuity() {
        let fl = MrFluid {
            mu_f: 0.1,
            mu_p: 2.0,
            yield_law: YieldLaw::Quadratic { coefficient: 1e-10 },
        };
        let tau0 = 1.9e4;
        let gdc = tau0 / (fl.mu_p - fl.mu_f);
        let below = fl.viscosity(0.999 * gdc, tau0);
        assert!(below.pre_yield && below.mu == 2.0);
        let above = fl.viscosity(1.001 * gdc, tau0);
        assert!(!above.pre_yield && (above.mu - (0.1 + tau0 / (1.001 * gdc))).abs() < 1e-14);
        assert!((above.mu - 2.0).abs() < 3e-3);
        assert!(fl.viscosity(0.0, tau0).pre_yield);
        // Without yield stress the post-yield branch is Newtonian mu_f at any rate > 0.
        assert_eq!(fl.viscosity(1.0, 0.0).mu, 0.1);
        assert_eq!(fl.viscosity(0.0, 0.0).mu, 0.1);
        // Derivatives of the post-yield branch.
        let gd = 3.0 * gdc;
        let v = fl.viscosity(gd, tau0);
        let d = 1e-6 * gd;
        let num = (fl.viscosity(gd + d, tau0).mu - fl.viscosity(gd - d, tau0).mu) / (2.0 * d);
        assert!((num - v.d_shear_rate).abs() < 1e-7 * v.d_shear_rate.abs());
        let dt = 1e-6 * tau0;
        let num = (fl.viscosity(gd, tau0 + dt).mu - fl.viscosity(gd, tau0 - dt).mu) / (2.0 * dt);
        assert!((num - v.d_yield_stress).abs() < 1e-7 * v.d_yield_stress);
    }
}
