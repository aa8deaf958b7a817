//! The integration scheme: Newmark's average acceleration or the generalized-alpha method, and
//! the update coefficients of one step size.

/// Newmark parameters of the average acceleration (trapezoidal) rule.
pub const BETA: f64 = 0.25;
/// See [`BETA`].
pub const GAMMA: f64 = 0.5;

/// The parameters of the generalized-alpha method (Chung & Hulbert 1993) for a spectral radius
/// `rho_inf` at infinite step: `alpha_m = (2 rho - 1) / (rho + 1)`, `alpha_f = rho / (rho + 1)`,
/// `gamma = 1/2 - alpha_m + alpha_f`, `beta = (1 - alpha_m + alpha_f)^2 / 4`. `rho_inf = 1` gives
/// Newmark's average acceleration (beta = 1/4, gamma = 1/2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheme {
    pub rho_inf: f64,
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl Scheme {
    pub fn new(rho_inf: f64) -> Self {
        if rho_inf == 1.0 {
            return Scheme {
                rho_inf,
                alpha_m: 0.5,
                alpha_f: 0.5,
                beta: BETA,
                gamma: GAMMA,
            };
        }
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        Scheme {
            rho_inf,
            alpha_m,
            alpha_f,
            beta,
            gamma,
        }
    }

    /// True for Newmark's average acceleration: the acceleration is then a function of (q, v)
    /// (the equation of motion holds at every step) and carries no state of its own.
    pub fn is_average_acceleration(&self) -> bool {
        self.rho_inf == 1.0
    }
}

/// The coefficients of the generalized-alpha acceleration average
/// `(1 - am) a_{n+1} + am a_n = (1 - af) qdd_{n+1} + af qdd_n`, solved for
/// `qdd_{n+1} = cm a_{n+1} + ba a_n - bq qdd_n`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Alpha {
    pub cm: f64,
    pub ba: f64,
    pub bq: f64,
}

/// The update coefficients for one dt: `a_{n+1} = a0 dq - a2 v_n - a3 a_n`,
/// `v_{n+1} = a1 dq - a4 v_n - a5 a_n` with `dq = q_{n+1} - q_n`, and K_hat = m0 M + a1 D + K.
#[derive(Debug, Clone, Copy)]
pub(super) struct Coefs {
    pub a0: f64,
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    pub a4: f64,
    pub a5: f64,
    /// coefficient of M in K_hat (a0 for Newmark, cm a0 for generalized alpha)
    pub m0: f64,
    pub alpha: Option<Alpha>,
}

impl Coefs {
    pub fn new(dt: f64, sc: &Scheme) -> Self {
        let (beta, gamma) = (sc.beta, sc.gamma);
        let a0 = 1.0 / (beta * dt * dt);
        let alpha = (!sc.is_average_acceleration()).then(|| {
            let (am, af) = (sc.alpha_m, sc.alpha_f);
            Alpha {
                cm: (1.0 - am) / (1.0 - af),
                ba: am / (1.0 - af),
                bq: af / (1.0 - af),
            }
        });
        Coefs {
            a0,
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 1.0 / (2.0 * beta) - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt * (gamma / (2.0 * beta) - 1.0),
            m0: alpha.map_or(a0, |al| al.cm * a0),
            alpha,
        }
    }
}
