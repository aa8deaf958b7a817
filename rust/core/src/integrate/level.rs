//! The integration scheme's coefficients and the solution operators of one factorization level
//! (one step size and speed), and the cache of levels.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::banded::{BandLevel, BandModel};
use super::newton::Fail;
use crate::fe::assemble::Assembled;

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

/// Solution operators for one (speed, dt): dense, column-major, or (`band`) the band LU of
/// K_hat, with which `md`, `y`, `hw`, `hu`, `kinv` and `eqv` stay empty (the step applies M, D
/// and G in the band and solves instead).
#[derive(Debug)]
pub(super) struct Level {
    pub dt: f64,
    pub speed: f64,
    pub c: Coefs,
    /// K_hat^-1 [M, D]: n x 2n
    pub md: Vec<f64>,
    /// K_hat^-1 G: n x n (empty when G = 0)
    pub y: Vec<f64>,
    /// K_hat^-1 W
    pub hw: Vec<f64>,
    /// K_hat^-1 [e_x, e_y] per unbalance: n x 2 nu
    pub hu: Vec<f64>,
    /// K_hat^-1 P_B: n x nb (P_B: the columns e_d, or e_d - e_s for a bearing on a support)
    pub z: Vec<f64>,
    /// Z_BB: nb x nb
    pub s: Vec<f64>,
    /// K_hat^-1 [:, ext_rows] (only with an external load): n x ext_rows.len()
    pub kinv: Vec<f64>,
    /// [E | a2 K_hat^-1 M], E = 2 (a0 K_hat^-1 M + a1 K_hat^-1 D) - I: n x 2n, made by the
    /// tangent of average acceleration on first use (empty until then)
    pub eqv: Vec<f64>,
    /// the band path's factors
    pub band: Option<BandLevel>,
}

impl Level {
    /// Factorize K_hat for (dt, speed) and build the operators. `band`: the band model (None:
    /// dense operators), `bd`: the bearing DOFs, `bs`: the support DOF each of them is relative
    /// to (None: ground; the force's column is then e_d - e_s), `ext_rows`: the DOFs of the
    /// external load's columns (empty without one), `with_g`: keep K_hat^-1 G.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        asm: &Assembled,
        band: Option<&BandModel>,
        bd: &[usize],
        bs: &[Option<usize>],
        ext_rows: &[usize],
        with_g: bool,
        sc: &Scheme,
        dt: f64,
        speed: f64,
    ) -> Result<Level, Fail> {
        match band {
            Some(model) => Self::build_band(asm, model, bd, bs, sc, dt, speed),
            None => Self::build_dense(asm, bd, bs, ext_rows, with_g, sc, dt, speed),
        }
    }

    /// The band path: the LU of K_hat and Z = K_hat^-1 P_B by nb band solves.
    fn build_band(
        asm: &Assembled,
        model: &BandModel,
        bd: &[usize],
        bs: &[Option<usize>],
        sc: &Scheme,
        dt: f64,
        speed: f64,
    ) -> Result<Level, Fail> {
        let n = asm.n_dof;
        let c = Coefs::new(dt, sc);
        let bl = BandLevel::new(asm, model, &c, speed).map_err(|_| Fail::Singular { dt, speed })?;
        let nb = bd.len();
        let mut z = vec![0.0; n * nb];
        for (k, &dof) in bd.iter().enumerate() {
            let col = &mut z[k * n..(k + 1) * n];
            col[dof] = 1.0;
            if let Some(sd) = bs[k] {
                col[sd] -= 1.0;
            }
            model.solve_original(&bl.lu, col);
        }
        if z.iter().any(|x| !x.is_finite()) {
            return Err(Fail::Singular { dt, speed });
        }
        let mut s = vec![0.0; nb * nb];
        for j in 0..nb {
            for (i, &dof) in bd.iter().enumerate() {
                s[j * nb + i] = z[j * n + dof] - bs[i].map_or(0.0, |sd| z[j * n + sd]);
            }
        }
        Ok(Level {
            dt,
            speed,
            c,
            md: vec![],
            y: vec![],
            hw: vec![],
            hu: vec![],
            z,
            s,
            kinv: vec![],
            eqv: vec![],
            band: Some(bl),
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn build_dense(
        asm: &Assembled,
        bd: &[usize],
        bs: &[Option<usize>],
        ext_rows: &[usize],
        with_g: bool,
        sc: &Scheme,
        dt: f64,
        speed: f64,
    ) -> Result<Level, Fail> {
        let n = asm.n_dof;
        let c = Coefs::new(dt, sc);
        let (m, g, k, cm) = (
            asm.m.to_dense(),
            asm.g.to_dense(),
            asm.k.to_dense(),
            asm.c.to_dense(),
        );
        let d = Mat::from_fn(n, n, |i, j| speed * g[(i, j)] + cm[(i, j)]);
        let kh = Mat::from_fn(n, n, |i, j| c.m0 * m[(i, j)] + c.a1 * d[(i, j)] + k[(i, j)]);
        let lu = kh.partial_piv_lu();
        let u = lu.U();
        if (0..n).any(|i| u[(i, i)] == 0.0 || !u[(i, i)].is_finite()) {
            return Err(Fail::Singular { dt, speed });
        }
        let nu = asm.unbalances.len();
        let nb = bd.len();
        let ny = if with_g { n } else { 0 };
        let nk = ext_rows.len();
        let ncols = 2 * n + ny + 1 + 2 * nu + nb + nk;
        let mut rhs = Mat::<f64>::zeros(n, ncols);
        for j in 0..n {
            for i in 0..n {
                rhs[(i, j)] = m[(i, j)];
                rhs[(i, n + j)] = d[(i, j)];
                if ny > 0 {
                    rhs[(i, 2 * n + j)] = g[(i, j)];
                }
            }
        }
        let cw = 2 * n + ny;
        for i in 0..n {
            rhs[(i, cw)] = asm.gravity[i];
        }
        for (k, u) in asm.unbalances.iter().enumerate() {
            rhs[(u.dof_x, cw + 1 + 2 * k)] = 1.0;
            rhs[(u.dof_y, cw + 2 + 2 * k)] = 1.0;
        }
        let cz = cw + 1 + 2 * nu;
        for (k, &dof) in bd.iter().enumerate() {
            rhs[(dof, cz + k)] = 1.0;
            if let Some(sd) = bs[k] {
                rhs[(sd, cz + k)] -= 1.0;
            }
        }
        let ck = cz + nb;
        for (k, &dof) in ext_rows.iter().enumerate() {
            rhs[(dof, ck + k)] = 1.0;
        }
        lu.solve_in_place(rhs.as_mut());
        let cols = |from: usize, count: usize| -> Vec<f64> {
            let mut v = Vec::with_capacity(n * count);
            for j in from..from + count {
                v.extend((0..n).map(|i| rhs[(i, j)]));
            }
            v
        };
        let md = cols(0, 2 * n);
        if md.iter().any(|x| !x.is_finite()) {
            return Err(Fail::Singular { dt, speed });
        }
        let z = cols(cz, nb);
        let mut s = vec![0.0; nb * nb];
        for j in 0..nb {
            for (i, &dof) in bd.iter().enumerate() {
                s[j * nb + i] = z[j * n + dof] - bs[i].map_or(0.0, |sd| z[j * n + sd]);
            }
        }
        Ok(Level {
            dt,
            speed,
            c,
            md,
            y: cols(2 * n, ny),
            hw: cols(cw, 1),
            hu: cols(cw + 1, 2 * nu),
            z,
            s,
            kinv: cols(ck, nk),
            eqv: vec![],
            band: None,
        })
    }
}

/// Levels for one base step size: depth k holds the factorization at dt / 2^k.
#[derive(Debug)]
struct LevelSet {
    /// base step size (NaN: unused)
    dt: f64,
    levels: Vec<Option<Level>>,
    last_use: u64,
}

/// Two sets of levels, for the two most recently used base step sizes (the run's step and its
/// shortened last step, or a caller alternating between two sizes): changing the step size
/// back and forth does not refactorize.
#[derive(Debug)]
pub(super) struct LevelCache {
    sets: [LevelSet; 2],
    uses: u64,
}

/// Two step sizes are the same level when they agree to 1e-9 (rounding of t0 + k dt).
#[inline]
pub(super) fn same_dt(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs()
}

impl LevelCache {
    pub fn new(depths: usize) -> Self {
        let set = || LevelSet {
            dt: f64::NAN,
            levels: (0..depths).map(|_| None).collect(),
            last_use: 0,
        };
        LevelCache {
            sets: [set(), set()],
            uses: 0,
        }
    }

    /// Forget every factorization.
    pub fn clear(&mut self) {
        for s in &mut self.sets {
            s.dt = f64::NAN;
            s.levels.iter_mut().for_each(|l| *l = None);
        }
    }

    /// The set for the nominal base step `dt` (exact match), reusing the least recently used one
    /// if none matches.
    #[inline]
    pub fn select(&mut self, dt: f64) -> usize {
        self.uses += 1;
        let i = if self.sets[0].dt == dt {
            0
        } else if self.sets[1].dt == dt {
            1
        } else {
            let i = if self.sets[0].last_use <= self.sets[1].last_use {
                0
            } else {
                1
            };
            self.sets[i].dt = dt;
            self.sets[i].levels.iter_mut().for_each(|l| *l = None);
            i
        };
        self.sets[i].last_use = self.uses;
        i
    }

    #[inline]
    pub fn get(&self, set: usize, depth: usize) -> Option<&Level> {
        self.sets[set].levels[depth].as_ref()
    }

    #[inline]
    pub fn slot(&mut self, set: usize, depth: usize) -> &mut Option<Level> {
        &mut self.sets[set].levels[depth]
    }
}
