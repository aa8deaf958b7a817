//! The solution operators of one factorization level (one step size and speed), and the cache
//! of levels.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::banded::{BandLevel, BandModel};
use super::fail::Fail;
pub(super) use super::scheme::Coefs;
pub use super::scheme::{Scheme, BETA, GAMMA};
use crate::fe::assemble::Assembled;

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
        if let Some(model) = band {
            return Self::build_band(asm, model, bd, bs, sc, dt, speed);
        }
        // the dense path: K_hat^-1 applied to [M, D, G, W, the unbalance and bearing columns,
        // the external load's columns] in one solve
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
        Ok(Level {
            md,
            y: cols(2 * n, ny),
            hw: cols(cw, 1),
            hu: cols(cw + 1, 2 * nu),
            kinv: cols(ck, nk),
            ..Level::with_z(dt, speed, c, cols(cz, nb), bd, bs)
        })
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
        Ok(Level {
            band: Some(bl),
            ..Level::with_z(dt, speed, c, z, bd, bs)
        })
    }

    /// The level with Z (n x nb, column-major) and its bearing block S = Z_BB (row i of column
    /// j: Z at bearing DOF i, less Z at its support DOF), every other operator empty.
    fn with_z(
        dt: f64,
        speed: f64,
        c: Coefs,
        z: Vec<f64>,
        bd: &[usize],
        bs: &[Option<usize>],
    ) -> Level {
        let nb = bd.len();
        let n = z.len().checked_div(nb).unwrap_or(0);
        let mut s = vec![0.0; nb * nb];
        for j in 0..nb {
            for (i, &dof) in bd.iter().enumerate() {
                s[j * nb + i] = z[j * n + dof] - bs[i].map_or(0.0, |sd| z[j * n + sd]);
            }
        }
        Level {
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
            band: None,
        }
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
