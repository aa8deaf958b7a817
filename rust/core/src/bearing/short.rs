//! Short journal bearing (Ocvirk), Newtonian film, Gumbel (pi-film) condition on the moving
//! positive arc, in closed form.
//!
//! # Model (docs/physics.md, short bearing)
//! Film thickness h(T) = c - x cos T - y sin T. The short-bearing pressure is
//! p = (3 mu / h^3) (z^2 - L^2/4) (Omega dh/dT + 2 dh/dt). After the exact axial integral
//! (int (z^2 - L^2/4) dz = -L^3/6) the force on the journal is
//!
//! ```text
//! F = -k * int_{g > 0} g(T) (cos T, sin T) / h(T)^3 dT,     k = mu R L^3 / 2,
//! g(T) = A cos T + B sin T,   A = 2 vx + Omega y,   B = 2 vy - Omega x,
//! ```
//!
//! because p > 0 exactly where g = -(Omega dh/dT + 2 dh/dt) > 0 (Gumbel keeps only that part).
//! With G = |(A, B)| and T* = atan2(B, A), g = G cos(T - T*), so the pressurised arc is the
//! half circle [T* - pi/2, T* + pi/2]; it turns with the velocities.
//!
//! # Closed form
//! In the frame rotated by T* (journal position (a, b) there), with
//! J(a, b) = int_{-pi/2}^{pi/2} dphi / (c - a cos phi - b sin phi) = 2 psi / D,
//! D = sqrt(c^2 - e^2), psi = atan2(D, -a), the moments are derivatives of J:
//! int u_i u_j / h^3 = J_ij / 2 and int u_i u_j u_k / h^4 = J_ijk / 6. Hence
//! F_i = -(k/2) G J_ia, and, because the integrand vanishes at both ends of the arc (g = 0 there),
//! the Jacobian is the integral of the derivative of the integrand with the arc held fixed:
//! third derivatives of J for the position block, second derivatives for the velocity
//! (damping) block. The cost is two square roots, one atan2 and a few dozen flops.
//!
//! With Omega > 0 (spin from +x towards +y) and v = 0, the film pressure sits on the half circle
//! that lags the minimum film by 90 degrees..0, and the tangential force points in the direction of
//! rotation (it drives forward whirl); the radial force points to the bearing centre.
//!
//! # Accuracy
//! Against an adaptive quadrature of the raw pressure: ~1e-14 relative. When the arc faces the
//! thick side of the film (a < 0) at high eccentricity, the closed form cancels terms of size
//! D^-5..D^-7: the relative error of the (small) force there is ~1e-13 at eps = 0.95, ~1e-11 at
//! 0.99 and ~1e-9 (force) / 1e-6 (Jacobian entries) at 0.999, always small against the force scale
//! of the opposite side.
//!
//! # Degenerate state
//! A = B = 0 (no squeeze and no wedge action, e.g. a journal at rest with Omega = 0): the force is
//! zero. The force is not differentiable there (the arc direction is undefined); the Jacobian
//! returned is the average over all arc directions: the full-film (2 pi) coefficients halved.

use super::batch::LaneKernel;
pub use super::lanes::LANES;
use super::lanes::{finite_lane, journal_lanes, store_lanes, F64x4, Lane};
use super::{check_finite, check_state, require_positive, Bearing, ForceJacobian, JournalState};
use crate::error::Result;
use crate::model::ShortBearingSpec;

/// Short journal bearing with a Newtonian film (closed-form Ocvirk pi-film force and Jacobian).
#[derive(Debug, Clone)]
pub struct ShortBearing {
    pub spec: ShortBearingSpec,
    /// mu R L^3 / 2 (N s / m^... : force = -k * int g u / h^3)
    k: f64,
}

impl ShortBearing {
    /// Validate the parameters and precompute the constants.
    pub fn new(spec: &ShortBearingSpec) -> Result<Self> {
        let who = format!("short bearing at node {}", spec.node);
        require_positive("radius", spec.radius, &who)?;
        require_positive("length", spec.length, &who)?;
        require_positive("clearance", spec.clearance, &who)?;
        require_positive("viscosity", spec.viscosity, &who)?;
        let k = 0.5 * spec.viscosity * spec.radius * spec.length.powi(3);
        if !k.is_finite() || k <= 0.0 {
            return Err(crate::Error::invalid(
                "viscosity",
                spec.viscosity,
                format!("{who}: mu R L^3 is not representable"),
            ));
        }
        Ok(Self { spec: *spec, k })
    }

    /// Messages about the validity of the model for these parameters (empty when none): the
    /// short-bearing approximation weakens for L / D > 0.5.
    pub fn warnings(&self) -> Vec<String> {
        length_ratio_warning(&self.name(), self.spec.length, self.spec.radius)
            .into_iter()
            .collect()
    }
}

pub(crate) fn length_ratio_warning(name: &str, length: f64, radius: f64) -> Option<String> {
    let r = length / (2.0 * radius);
    (r > 0.5).then(|| {
        format!("{name}: L/D = {r:.3} > 0.5, the short-bearing (Ocvirk) approximation overestimates the film forces")
    })
}

impl Bearing for ShortBearing {
    fn clearance(&self) -> f64 {
        self.spec.clearance
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        let c = self.spec.clearance;
        let e = check_state(|| self.name(), s, speed, c)?;
        check_finite(|| self.name(), s, newtonian_film(self.k, c, e, s, speed))
    }
    fn name(&self) -> String {
        format!("short bearing at node {}", self.spec.node)
    }
    fn as_short(&self) -> Option<&ShortBearing> {
        Some(self)
    }
}

/// Closed-form Newtonian pi-film force and Jacobian: F = -k int_{g>0} g u / h^3 dT with
/// k = mu R L^3 / 2. `e` is |(x, y)| < c (checked by the caller).
#[inline]
pub(crate) fn newtonian_film(k: f64, c: f64, e: f64, s: &JournalState, om: f64) -> ForceJacobian {
    let (x, y) = (s.x, s.y);
    let ga = 2.0 * s.vx + om * y;
    let gb = 2.0 * s.vy - om * x;
    let g2 = ga * ga + gb * gb;
    // D^2 = c^2 - e^2, written as a product for accuracy near the wall.
    let w = (c - e) * (c + e);
    // The squares overflow (or underflow) at extreme but representable speeds and velocities.
    let g = if g2.is_normal() {
        g2.sqrt()
    } else {
        ga.hypot(gb)
    };
    if g == 0.0 {
        return degenerate(k, w, x, y, om);
    }
    film_arc(k, w, x, y, ga, gb, g, om, f64::atan2)
}

/// The closed form for a pressurised arc of direction (ga, gb) / g (g > 0), w = c^2 - e^2 > 0;
/// `atan2(d, -a)` is asked for d > 0 only.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn film_arc(
    k: f64,
    w: f64,
    x: f64,
    y: f64,
    ga: f64,
    gb: f64,
    g: f64,
    om: f64,
    atan2: impl Fn(f64, f64) -> f64,
) -> ForceJacobian {
    let (force, jac) = film_arc_lanes(k, w, x, y, ga, gb, g, om, atan2);
    ForceJacobian { force, jac }
}

/// [`film_arc`] on values of any [`Lane`] type: force and Jacobian per lane.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn film_arc_lanes<V: Lane>(
    k: V,
    w: V,
    x: V,
    y: V,
    ga: V,
    gb: V,
    g: V,
    om: V,
    atan2: impl Fn(V, V) -> V,
) -> ([V; 2], [[V; 4]; 2]) {
    let n = V::splat;
    let (cs, sn) = (ga / g, gb / g);
    // Journal position in the frame of the arc centre T*.
    let a = x * cs + y * sn;
    let b = -x * sn + y * cs;
    let d = w.sqrt();
    let psi = atan2(d, -a);
    let (a2, b2) = (a * a, b * b);
    let s2 = w + a2; // = c^2 - b^2 > 0
    let is2 = n(1.0) / s2;
    let id = n(1.0) / d;
    let id2 = id * id;
    let id5 = id2 * id2 * id;
    let id7 = id5 * id2;
    let dpsi2 = n(2.0) * psi;
    let jaa = (dpsi2 * (w + n(3.0) * a2) + n(6.0) * d * a) * id5;
    let jab = b * (n(3.0) * a * dpsi2 + n(2.0) * d * (n(2.0) * w + n(3.0) * a2) * is2) * id5;
    let jbb = (dpsi2 * (w + n(3.0) * b2)
        + n(2.0) * d * a * (w * s2 + b2 * (n(5.0) * w + n(3.0) * a2)) * is2 * is2)
        * id5;
    let jaaa = (n(3.0) * a * dpsi2 * (n(3.0) * w + n(5.0) * a2)
        + n(2.0) * d * (n(4.0) * w + n(15.0) * a2))
        * id7;
    let jaab = b
        * (n(3.0) * dpsi2 * (w + n(5.0) * a2)
            + n(2.0) * d * a * (n(13.0) * w + n(15.0) * a2) * is2)
        * id7;
    let jabb = (n(3.0) * a * dpsi2 * (w + n(5.0) * b2)
        + n(2.0)
            * d
            * (w * (n(2.0) * w + n(3.0) * a2) * is2
                + b2 * (n(8.0) * w * w + n(25.0) * w * a2 + n(15.0) * a2 * a2) * is2 * is2))
        * id7;
    let hk = n(0.5) * k;
    let fa = -hk * g * jaa;
    let fb = -hk * g * jab;
    // Jacobian in the arc frame: (a, b) positions, then velocities.
    let p = [
        [-hk * (g * jaaa - om * jab), -hk * (g * jaab + om * jaa)],
        [-hk * (g * jaab - om * jbb), -hk * (g * jabb + om * jab)],
    ];
    let v = [[-k * jaa, -k * jab], [-k * jab, -k * jbb]];
    let rot = [[cs, -sn], [sn, cs]];
    let force = [cs * fa - sn * fb, sn * fa + cs * fb];
    let pp = rotate2(&rot, &p);
    let vv = rotate2(&rot, &v);
    (
        force,
        [
            [pp[0][0], pp[0][1], vv[0][0], vv[0][1]],
            [pp[1][0], pp[1][1], vv[1][0], vv[1][1]],
        ],
    )
}

/// Up to [`LANES`] short bearings evaluated together: the same closed form as
/// [`newtonian_film`] lane by lane, as one straight-line body over [`F64x4`] lanes (no call per
/// bearing; the pressurised arc's angle comes from [`atan2_upper`] instead of the libm atan2).
/// Lanes whose state needs the checks or the degenerate branch of the scalar law are flagged
/// for it.
#[derive(Debug, Clone, Copy)]
pub struct ShortBatch {
    k: F64x4,
    c: F64x4,
    n: usize,
}

impl ShortBatch {
    /// The batch of `bearings` (None for none or more than [`LANES`]).
    pub fn new(bearings: &[&ShortBearing]) -> Option<Self> {
        if bearings.is_empty() || bearings.len() > LANES {
            return None;
        }
        // padding lanes: a unit film, results unused
        let (mut k, mut c) = ([0.0; LANES], [1.0; LANES]);
        for (i, b) in bearings.iter().enumerate() {
            k[i] = b.k;
            c[i] = b.spec.clearance;
        }
        Some(ShortBatch {
            k: F64x4(k),
            c: F64x4(c),
            n: bearings.len(),
        })
    }
}

impl LaneKernel for ShortBatch {
    fn len(&self) -> usize {
        self.n
    }

    /// Flagged: a non-finite input, contact, A = B = 0 or squares out of the normal range, a
    /// non-finite result (the scalar law decides: its checks, its degenerate branch).
    #[inline(always)]
    fn eval(&self, s: &[JournalState], om: f64, out: &mut [ForceJacobian; LANES]) -> u32 {
        let n = self.n;
        let [x, y, vx, vy] = journal_lanes(&s[..n]);
        let (omv, c) = (F64x4::splat(om), self.c);
        let two = F64x4::splat(2.0);
        let e = (x * x + y * y).sqrt();
        let ga = two * vx + omv * y;
        let gb = two * vy - omv * x;
        let g2 = ga * ga + gb * gb;
        let w = (c - e) * (c + e);
        let mut regular = [false; LANES];
        for (l, r) in regular.iter_mut().enumerate() {
            *r = finite_lane([x, y, vx, vy], om, l) & (e.0[l] < c.0[l]) & g2.0[l].is_normal();
        }
        // irregular lanes compute on a harmless state (their results are discarded)
        let one = F64x4::splat(1.0);
        let (w, g2) = (
            F64x4::select(regular, w, one),
            F64x4::select(regular, g2, one),
        );
        let (f, j) = film_arc_lanes(self.k, w, x, y, ga, gb, g2.sqrt(), omv, atan2_upper);
        store_lanes(f, j, regular, n, out)
    }
}

/// atan2(y, x) for y > 0 (the range (0, pi)) without branches: the argument reduced to
/// [0, 1] by the octant, then Cephes' atan (S. L. Moshier, Cephes Math Library, atan.c: the
/// reduction at 0.66 and the rational approximation of degree 4/5, relative error ~1e-16).
#[inline(always)]
#[allow(clippy::excessive_precision)] // Cephes' published digits
pub fn atan2_upper<V: Lane>(y: V, x: V) -> V {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    const P: [f64; 5] = [
        -8.750608600031904122785e-1,
        -1.615753718733365076637e1,
        -7.500855792314704667340e1,
        -1.228866684490136173410e2,
        -6.485021904942025371773e1,
    ];
    const Q: [f64; 5] = [
        2.485846490142306297962e1,
        1.650270098316988542046e2,
        4.328810604912902668951e2,
        4.853903996359136964868e2,
        1.945506571482613964425e2,
    ];
    // pi/4 - fl(pi/4), the bits the reduction's constant misses
    const MOREBITS: f64 = 0.5 * 6.123233995736765886130e-17;
    let n = V::splat;
    let ax = x.abs();
    let steep = ax.le(y);
    let r = V::select(steep, ax, y) / V::select(steep, y, ax);
    // atan(r), r in [0, 1]
    let big = r.gt(n(0.66));
    let t = V::select(big, (r - n(1.0)) / (r + n(1.0)), r);
    let z = t * t;
    let p = (((n(P[0]) * z + n(P[1])) * z + n(P[2])) * z + n(P[3])) * z + n(P[4]);
    let q = ((((z + n(Q[0])) * z + n(Q[1])) * z + n(Q[2])) * z + n(Q[3])) * z + n(Q[4]);
    let at = t * (z * p / q) + t;
    let at = V::select(big, n(FRAC_PI_4) + (at + n(MOREBITS)), at);
    let flat = V::select(x.gt(n(0.0)), at, n(PI) - at);
    V::select(steep, n(FRAC_PI_2) - at.copysign(x), flat)
}

/// R M R^T for a 2 x 2 rotation R.
#[inline]
pub(crate) fn rotate2<V: Lane>(r: &[[V; 2]; 2], m: &[[V; 2]; 2]) -> [[V; 2]; 2] {
    let mut rm = [[V::splat(0.0); 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            rm[i][j] = r[i][0] * m[0][j] + r[i][1] * m[1][j];
        }
    }
    let mut out = [[V::splat(0.0); 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            out[i][j] = rm[i][0] * r[j][0] + rm[i][1] * r[j][1];
        }
    }
    out
}

/// A = B = 0: no force; Jacobian averaged over the arc directions (half the full-film values).
/// Full film: int_0^{2 pi} u_i u_j / h^3 = (1/2) d^2/dx_i dx_j (2 pi / sqrt(c^2 - e^2))
/// = pi (delta_ij w^{-3/2} + 3 x_i x_j w^{-5/2}).
fn degenerate(k: f64, w: f64, x: f64, y: f64, om: f64) -> ForceJacobian {
    let iw = 1.0 / w;
    let iw32 = iw * iw.sqrt();
    let q = std::f64::consts::PI * iw32;
    let r = 3.0 * q * iw;
    // m_ij = (1/2) * int_0^{2pi} u_i u_j / h^3
    let m = [
        [0.5 * (q + r * x * x), 0.5 * r * x * y],
        [0.5 * r * x * y, 0.5 * (q + r * y * y)],
    ];
    // dF_i/dv_j = -2 k m_ij ; dF_i/dx = k om m_i2 ; dF_i/dy = -k om m_i1
    ForceJacobian {
        force: [0.0, 0.0],
        jac: [
            [
                k * om * m[0][1],
                -k * om * m[0][0],
                -2.0 * k * m[0][0],
                -2.0 * k * m[0][1],
            ],
            [
                k * om * m[1][1],
                -k * om * m[1][0],
                -2.0 * k * m[1][0],
                -2.0 * k * m[1][1],
            ],
        ],
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
pub(crate) mod tests {
    use super::*;
    use crate::bearing::test_support::{assert_finite, st, uniform};
    use crate::error::Error;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    pub(crate) fn table1() -> ShortBearingSpec {
        crate::reference::table1_bearing(0)
    }

    /// The integral of `f` over [0, 2 pi] in pieces split where `a` or `b` changes its value (the
    /// changes bisected on 1440 intervals), each piece integrated by [`adaptive`] to 1e-13 of the
    /// largest piece (test reference for integrands with kinks).
    pub(crate) fn piecewise_circle(
        f: &dyn Fn(f64) -> [f64; 2],
        a: &dyn Fn(f64) -> bool,
        b: &dyn Fn(f64) -> bool,
    ) -> [f64; 2] {
        use std::f64::consts::PI;
        let n = 1440;
        let mut brk = vec![0.0];
        for k in 0..n {
            let (a0, b0) = (
                2.0 * PI * k as f64 / n as f64,
                2.0 * PI * (k + 1) as f64 / n as f64,
            );
            for test in [a, b] {
                let (mut lo, mut hi) = (a0, b0);
                if test(lo) != test(hi) {
                    let ta = test(lo);
                    for _ in 0..200 {
                        let m = 0.5 * (lo + hi);
                        if m <= lo || m >= hi {
                            break;
                        }
                        if test(m) == ta {
                            lo = m
                        } else {
                            hi = m
                        }
                    }
                    brk.push(0.5 * (lo + hi));
                }
            }
        }
        brk.push(2.0 * PI);
        brk.sort_by(|a, b| a.total_cmp(b));
        integrate_pieces(f, &brk)
    }

    /// The integral of `f` over the pieces between the sorted break points `brk`, each by
    /// [`adaptive`] to 1e-13 of the largest piece.
    fn integrate_pieces(f: &dyn Fn(f64) -> [f64; 2], brk: &[f64]) -> [f64; 2] {
        let parts: Vec<[f64; 2]> = brk
            .windows(2)
            .map(|w| adaptive(f, w[0], w[1], f64::INFINITY))
            .collect();
        let scale = parts
            .iter()
            .map(|p| p[0].abs() + p[1].abs())
            .fold(0.0, f64::max);
        let mut out = [0.0; 2];
        for w in brk.windows(2) {
            let q = adaptive(f, w[0], w[1], 1e-13 * scale);
            out[0] += q[0];
            out[1] += q[1];
        }
        out
    }

    /// Adaptive Gauss-Kronrod (15-point) quadrature of a vector-valued function (test reference).
    #[allow(clippy::excessive_precision)]
    pub(crate) fn adaptive<const N: usize>(
        f: &dyn Fn(f64) -> [f64; N],
        a: f64,
        b: f64,
        tol: f64,
    ) -> [f64; N] {
        const XK: [f64; 8] = [
            0.991455371120812639206854697526329,
            0.949107912342758524526189684047851,
            0.864864423359769072789712788640926,
            0.741531185599394439863864773280788,
            0.586087235467691130294144845693013,
            0.405845151377397166906606412076961,
            0.207784955007898467600689403773245,
            0.000000000000000000000000000000000,
        ];
        const WK: [f64; 8] = [
            0.022935322010529224963732008058970,
            0.063092092629978553290700663189204,
            0.104790010322250183839876322541518,
            0.140653259715525918745189590510238,
            0.169004726639267902826583426598550,
            0.190350578064785409913256402421014,
            0.204432940075298892414161999234649,
            0.209482141084727828012999174891714,
        ];
        fn k15<const N: usize>(f: &dyn Fn(f64) -> [f64; N], a: f64, b: f64) -> [f64; N] {
            let m = 0.5 * (a + b);
            let hl = 0.5 * (b - a);
            let mut k = [0.0; N];
            for i in 0..8 {
                let pts: &[f64] = if i == 7 {
                    &[m]
                } else {
                    &[m - hl * XK[i], m + hl * XK[i]]
                };
                for &t in pts {
                    let v = f(t);
                    for n in 0..N {
                        k[n] += WK[i] * v[n] * hl;
                    }
                }
            }
            k
        }
        // Error estimate: one Kronrod panel against its two halves (robust across the kinks of
        // max(p, 0), where the Gauss/Kronrod pair can agree by accident).
        fn rec<const N: usize>(
            f: &dyn Fn(f64) -> [f64; N],
            a: f64,
            b: f64,
            whole: [f64; N],
            tol: f64,
            depth: u32,
            out: &mut [f64; N],
        ) {
            let m = 0.5 * (a + b);
            let l = k15(f, a, m);
            let r = k15(f, m, b);
            let err: f64 = (0..N)
                .map(|n| (l[n] + r[n] - whole[n]).abs())
                .fold(0.0, f64::max);
            if (err <= tol && depth >= 3) || depth > 40 {
                for n in 0..N {
                    out[n] += l[n] + r[n];
                }
            } else {
                rec(f, a, m, l, 0.5 * tol, depth + 1, out);
                rec(f, m, b, r, 0.5 * tol, depth + 1, out);
            }
        }
        let mut out = [0.0; N];
        if tol.is_infinite() {
            return k15(f, a, b);
        }
        rec(f, a, b, k15(f, a, b), tol, 0, &mut out);
        out
    }

    /// Brute force: the raw pressure p(T, z) with max(p, 0), z by 3-point Gauss (exact for the
    /// quadratic profile), T adaptively over [0, 2 pi).
    fn brute(spec: &ShortBearingSpec, s: &JournalState, om: f64) -> [f64; 2] {
        let (c, l, r, mu) = (spec.clearance, spec.length, spec.radius, spec.viscosity);
        let zg = [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()];
        let wg = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
        let f = |t: f64| {
            let (ct, sn) = (t.cos(), t.sin());
            let h = c - s.x * ct - s.y * sn;
            let dh_dt_ang = s.x * sn - s.y * ct;
            let dh_dt = -s.vx * ct - s.vy * sn;
            let mut pz = 0.0;
            for i in 0..3 {
                let z = 0.5 * l * zg[i];
                let p =
                    3.0 * mu / (h * h * h) * (z * z - l * l / 4.0) * (om * dh_dt_ang + 2.0 * dh_dt);
                pz += wg[i] * 0.5 * l * p.max(0.0);
            }
            [-r * pz * ct, -r * pz * sn]
        };
        // Breakpoints: the sign changes of the raw pressure p(T, 0), found by sampling and
        // bisection (an adaptive rule cannot see a kink of max(p, 0) between its nodes).
        let p0 = |t: f64| {
            let (ct, sn) = (t.cos(), t.sin());
            om * (s.x * sn - s.y * ct) + 2.0 * (-s.vx * ct - s.vy * sn)
        };
        let n = 720;
        let mut brk = vec![0.0];
        for k in 0..n {
            let (mut a, mut b) = (
                2.0 * PI * k as f64 / n as f64,
                2.0 * PI * (k + 1) as f64 / n as f64,
            );
            if p0(a) * p0(b) < 0.0 {
                for _ in 0..200 {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if p0(a) * p0(m) <= 0.0 {
                        b = m
                    } else {
                        a = m
                    }
                }
                brk.push(0.5 * (a + b));
            }
        }
        brk.push(2.0 * PI);
        integrate_pieces(&f, &brk)
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn ocvirk_steady_closed_forms() {
        let spec = table1();
        let b = ShortBearing::new(&spec).unwrap();
        let (mu, r, l, c) = (spec.viscosity, spec.radius, spec.length, spec.clearance);
        let om = 314.0;
        let mut worst: f64 = 0.0;
        for i in 0..=90 {
            let eps = 0.05 + 0.01 * i as f64;
            for th in [0.0, 0.7, 2.0, -2.5] {
                let e = eps * c;
                let (ux, uy) = (f64::cos(th), f64::sin(th));
                let f = b.force(&st(e * ux, e * uy, 0.0, 0.0), om).unwrap();
                let fr = f[0] * ux + f[1] * uy; // outward radial component
                let ft = -f[0] * uy + f[1] * ux; // component in the direction of rotation
                let q = 1.0 - eps * eps;
                let fr_ex = -mu * om * r * l.powi(3) * eps * eps / (c * c * q * q);
                let ft_ex = mu * om * r * l.powi(3) * PI * eps / (4.0 * c * c * q.powf(1.5));
                let att = ft.atan2(-fr);
                let att_ex = (PI * q.sqrt() / (4.0 * eps)).atan();
                // Load capacity vs Sommerfeld number: S (L/D)^2 = (1-eps^2)^2 / (pi eps sqrt(16 eps^2 + pi^2 (1 - eps^2)))
                let w = f[0].hypot(f[1]);
                let n_rps = om / (2.0 * PI);
                let somm = mu * n_rps * l * 2.0 * r / w * (r / c).powi(2);
                let somm_ex = q * q
                    / (PI * eps * (16.0 * eps * eps + PI * PI * q).sqrt())
                    / (l / (2.0 * r)).powi(2);
                for err in [
                    rel(fr, fr_ex),
                    rel(ft, ft_ex),
                    rel(att, att_ex),
                    rel(somm, somm_ex),
                ] {
                    worst = worst.max(err);
                }
                assert!(rel(fr, fr_ex) < 1e-9, "eps {eps} fr {fr} vs {fr_ex}");
                assert!(rel(ft, ft_ex) < 1e-9, "eps {eps} ft {ft} vs {ft_ex}");
                assert!(rel(att, att_ex) < 1e-9, "eps {eps}");
                assert!(rel(somm, somm_ex) < 1e-9, "eps {eps}");
            }
        }
        eprintln!("Ocvirk closed forms: worst relative error {worst:e}");
    }

    #[test]
    fn steady_tangential_force_follows_rotation() {
        let spec = table1();
        let b = ShortBearing::new(&spec).unwrap();
        let c = spec.clearance;
        // Journal displaced along +x, spin +x -> +y: the film pushes it along +y and back to -x.
        let f = b.force(&st(0.5 * c, 0.0, 0.0, 0.0), 100.0).unwrap();
        assert!(f[0] < 0.0 && f[1] > 0.0, "{f:?}");
        // Reversed spin mirrors the tangential force.
        let g = b.force(&st(0.5 * c, 0.0, 0.0, 0.0), -100.0).unwrap();
        assert!(
            (g[0] - f[0]).abs() < 1e-12 * f[0].abs() && (g[1] + f[1]).abs() < 1e-12 * f[1].abs()
        );
    }

    #[test]
    fn pure_squeeze_closed_form() {
        let spec = table1();
        let b = ShortBearing::new(&spec).unwrap();
        let (mu, r, l, c) = (spec.viscosity, spec.radius, spec.length, spec.clearance);
        // At the centre, moving radially with v: F = -pi mu R L^3 v / (2 c^3).
        for (dir, v) in [(0.0, 1e-3), (1.0, 0.3), (-2.0, 2e-2)] {
            let (ux, uy) = (f64::cos(dir), f64::sin(dir));
            let f = b.force(&st(0.0, 0.0, v * ux, v * uy), 0.0).unwrap();
            let ex = -PI * mu * r * l.powi(3) * v / (2.0 * c * c * c);
            assert!(
                (f[0] - ex * ux).hypot(f[1] - ex * uy) < 1e-12 * ex.abs(),
                "{f:?} {ex}"
            );
        }
        // Eccentric journal (e along the direction of motion) moving radially outward, Omega = 0:
        // F_r = -mu R L^3 v / c^3 * I2,  I2 = int_{-pi/2}^{pi/2} cos^2 T / (1 - eps cos T)^3 dT
        //     = (K3 - 2 K2 + K1) / eps^2,  K_n = int (1 - eps cos T)^{-n},
        // K1 = 2 acos(-eps) / beta, K_{n+1} = K_n + eps / n * dK_n/deps (beta = sqrt(1 - eps^2)).
        for eps in [0.1f64, 0.3, 0.6, 0.9, 0.95] {
            let be = (1.0 - eps * eps).sqrt();
            let k1 = 2.0 * (-eps).acos() / be;
            // dK1/deps = 2/be^2 * (1 + eps acos(-eps)/be)  (d acos(-eps)/deps = 1/be)
            let dk1 = 2.0 / (be * be) + 2.0 * eps * (-eps).acos() / be.powi(3);
            let k2 = k1 + eps * dk1;
            // d2K1/deps2 from differentiating dk1 = 2 be^-2 + 2 eps acos(-eps) be^-3
            let ac = (-eps).acos();
            let d2k1 = 4.0 * eps / be.powi(4)
                + 2.0 * ac / be.powi(3)
                + 2.0 * eps / be.powi(4)
                + 6.0 * eps * eps * ac / be.powi(5);
            let dk2 = dk1 + dk1 + eps * d2k1;
            let k3 = k2 + 0.5 * eps * dk2;
            let i2 = (k3 - 2.0 * k2 + k1) / (eps * eps);
            let v = 1e-3;
            let f = b.force(&st(eps * c, 0.0, v, 0.0), 0.0).unwrap();
            let ex = -mu * r * l.powi(3) * v / c.powi(3) * i2;
            assert!(
                rel(f[0], ex) < 1e-9 && f[1].abs() < 1e-12 * ex.abs(),
                "eps {eps}: {f:?} vs {ex}"
            );
        }
    }

    #[test]
    fn zero_motion_gives_zero_force() {
        let b = ShortBearing::new(&table1()).unwrap();
        let c = b.spec.clearance;
        for (x, y) in [(0.0, 0.0), (0.3 * c, -0.5 * c)] {
            let fj = b.force_jacobian(&st(x, y, 0.0, 0.0), 0.0).unwrap();
            assert_eq!(fj.force, [0.0, 0.0]);
            assert!(fj.jac.iter().flatten().all(|v| v.is_finite()));
            // Damping = half the full-film damping; at the centre pi mu R L^3 / (2 c^3) per axis.
            if x == 0.0 {
                let s = &b.spec;
                let cc = PI * s.viscosity * s.radius * s.length.powi(3) / (2.0 * c.powi(3));
                assert!(rel(-fj.jac[0][2], cc) < 1e-12 && rel(-fj.jac[1][3], cc) < 1e-12);
            }
        }
    }

    #[test]
    fn bad_input_errors() {
        let mut spec = table1();
        let b = ShortBearing::new(&spec).unwrap();
        let c = spec.clearance;
        for s in [
            st(f64::NAN, 0.0, 0.0, 0.0),
            st(0.0, f64::INFINITY, 0.0, 0.0),
            st(0.0, 0.0, f64::NAN, 0.0),
            st(0.0, 0.0, 0.0, -f64::INFINITY),
        ] {
            assert!(matches!(b.force(&s, 10.0), Err(Error::InvalidState { .. })));
        }
        assert!(matches!(
            b.force(&st(0.0, 0.0, 0.0, 0.0), f64::NAN),
            Err(Error::InvalidState { .. })
        ));
        match b.force(&st(0.8 * c, 0.6 * c, 0.0, 0.0), 10.0) {
            Err(Error::Contact {
                eccentricity_ratio, ..
            }) => assert!((eccentricity_ratio - 1.0).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            b.force(&st(2.0 * c, 0.0, 0.0, 0.0), 10.0),
            Err(Error::Contact { .. })
        ));
        for (field, val) in [
            ("radius", 0.0),
            ("length", -1.0),
            ("clearance", f64::NAN),
            ("viscosity", 0.0),
        ] {
            spec = table1();
            match field {
                "radius" => spec.radius = val,
                "length" => spec.length = val,
                "clearance" => spec.clearance = val,
                _ => spec.viscosity = val,
            }
            match ShortBearing::new(&spec) {
                Err(Error::InvalidModel { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{other:?}"),
            }
        }
        // Very close to the wall: finite.
        let fj = b
            .force_jacobian(&st((1.0 - 1e-12) * c, 0.0, 0.1, 0.0), 100.0)
            .unwrap();
        assert_finite(&fj);
    }

    #[test]
    fn length_ratio_warning() {
        // Table 1 has L/D = 14/23 > 0.5.
        assert_eq!(ShortBearing::new(&table1()).unwrap().warnings().len(), 1);
        let mut s = table1();
        s.length = 10e-3;
        assert!(ShortBearing::new(&s).unwrap().warnings().is_empty());
    }

    /// Central finite differences of `f` against the analytic Jacobian; error relative to the
    /// largest entry of each 2 x 2 block.
    pub(crate) fn fd_check(b: &dyn Bearing, s: &JournalState, om: f64, vscale: f64) -> f64 {
        let fj = b.force_jacobian(s, om).unwrap();
        let c = b.clearance();
        let steps = [1e-6 * c, 1e-6 * c, 1e-6 * vscale, 1e-6 * vscale];
        let mut num = [[0.0; 4]; 2];
        for j in 0..4 {
            let mut sp = *s;
            let mut sm = *s;
            let comp = |st: &mut JournalState, d: f64| match j {
                0 => st.x += d,
                1 => st.y += d,
                2 => st.vx += d,
                _ => st.vy += d,
            };
            comp(&mut sp, steps[j]);
            comp(&mut sm, -steps[j]);
            let fp = b.force(&sp, om).unwrap();
            let fm = b.force(&sm, om).unwrap();
            for i in 0..2 {
                num[i][j] = (fp[i] - fm[i]) / (2.0 * steps[j]);
            }
        }
        let mut worst: f64 = 0.0;
        for blk in [0usize, 2] {
            let scale = (0..2)
                .flat_map(|i| (blk..blk + 2).map(move |j| (i, j)))
                .map(|(i, j)| fj.jac[i][j].abs())
                .fold(0.0, f64::max);
            for i in 0..2 {
                for j in blk..blk + 2 {
                    worst = worst.max((num[i][j] - fj.jac[i][j]).abs() / scale);
                }
            }
        }
        worst
    }

    fn arb_state() -> impl Strategy<Value = (f64, f64, f64, f64, f64)> {
        // (eps, angle, vx / (c |Om|), vy / (c |Om|), Omega)
        (
            0.0..0.95f64,
            -PI..PI,
            -2.0..2.0f64,
            -2.0..2.0f64,
            prop_oneof![Just(0.0), -800.0..800.0f64],
        )
    }

    /// The force at the state `s` turned by the angle `rot` against the force at `s` turned by
    /// `rot` (the law of a round bearing is invariant): the error and the size of the force.
    pub(crate) fn rotation_error(
        b: &dyn Bearing,
        s: &JournalState,
        om: f64,
        rot: f64,
    ) -> (f64, f64) {
        let (c, sn) = (rot.cos(), rot.sin());
        let r = |x: f64, y: f64| (c * x - sn * y, sn * x + c * y);
        let (x, y) = r(s.x, s.y);
        let (vx, vy) = r(s.vx, s.vy);
        let f = b.force(s, om).unwrap();
        let g = b.force(&st(x, y, vx, vy), om).unwrap();
        let (fx, fy) = r(f[0], f[1]);
        let scale = f[0].hypot(f[1]).max(1e-300);
        ((fx - g[0]).hypot(fy - g[1]), scale)
    }

    /// The state of a test point (eps, angle, vx, vy in units of c max(|Omega|, 100), Omega) in a
    /// film of clearance `c`: the state, the speed and the velocity scale.
    pub(crate) fn make_state(
        c: f64,
        (eps, th, vx, vy, om): (f64, f64, f64, f64, f64),
    ) -> (JournalState, f64, f64) {
        let vs = c * om.abs().max(100.0);
        (
            st(eps * c * th.cos(), eps * c * th.sin(), vx * vs, vy * vs),
            om,
            vs,
        )
    }

    /// Deterministic pseudo-random states (for the accuracy reports).
    pub(crate) fn lcg_states(n: usize, seed: u64) -> Vec<(f64, f64, f64, f64, f64)> {
        let mut u = uniform(seed);
        (0..n)
            .map(|_| {
                (
                    0.95 * u(),
                    PI * (2.0 * u() - 1.0),
                    4.0 * u() - 2.0,
                    4.0 * u() - 2.0,
                    1600.0 * u() - 800.0,
                )
            })
            .collect()
    }

    #[test]
    fn atan2_upper_matches_libm() {
        // y > 0 over many magnitudes and both signs of x, octant boundaries included
        let mut worst = 0.0f64;
        let mut z = 11u64;
        for i in 0..200_000 {
            z = z
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            let ang = PI * u;
            let r = 10f64.powi((i % 40) - 20);
            let (y, x) = if i % 97 == 0 {
                (r, [r, -r, 0.0, -0.0, 0.66 * r, -0.66 * r][(i % 6) as usize])
            } else {
                (r * ang.sin().max(1e-300), r * ang.cos())
            };
            let (got, want) = (atan2_upper(y, x), y.atan2(x));
            worst = worst.max((got - want).abs() / want);
        }
        eprintln!("atan2_upper vs libm atan2: max relative difference {worst:.2e}");
        assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
    }

    fn batch_err(a: &ForceJacobian, b: &ForceJacobian) -> f64 {
        let fs = b.force[0].hypot(b.force[1]);
        let js = b.jac.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let ef = (a.force[0] - b.force[0]).hypot(a.force[1] - b.force[1]) / fs;
        let ej = a
            .jac
            .iter()
            .flatten()
            .zip(b.jac.iter().flatten())
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / js;
        ef.max(ej)
    }

    #[test]
    fn batch_equals_the_scalar_law_to_rounding() {
        // four different bearings, the lanes filled from the same state list
        let specs: Vec<ShortBearingSpec> = (0..LANES)
            .map(|i| ShortBearingSpec {
                node: i,
                clearance: [0.42e-3, 0.3e-3, 0.1e-3, 1e-3][i],
                viscosity: [0.2, 0.05, 0.01, 0.5][i],
                ..table1()
            })
            .collect();
        let bearings: Vec<ShortBearing> = specs
            .iter()
            .map(|s| ShortBearing::new(s).unwrap())
            .collect();
        let refs: Vec<&ShortBearing> = bearings.iter().collect();
        let mut states = lcg_states(20_000, 5);
        // high eccentricity, both sides of the arc
        states.extend(
            lcg_states(4_000, 6)
                .into_iter()
                .map(|(_, th, vx, vy, om)| (0.99, th, vx, vy, om)),
        );
        let mut worst = [0.0f64; 2];
        for n in 1..=LANES {
            let batch = ShortBatch::new(&refs[..n]).unwrap();
            assert_eq!(batch.len(), n);
            for chunk in states.chunks_exact(n) {
                let om = chunk[0].4;
                let st: Vec<JournalState> = chunk
                    .iter()
                    .zip(&bearings)
                    .map(|(p, b)| make_state(b.spec.clearance, (p.0, p.1, p.2, p.3, om)).0)
                    .collect();
                let mut out = [ForceJacobian::default(); LANES];
                let mask = batch.eval(&st, om, &mut out);
                assert_eq!(mask, 0, "{st:?}");
                for (i, b) in bearings[..n].iter().enumerate() {
                    let want = b.force_jacobian(&st[i], om).unwrap();
                    let e = batch_err(&out[i], &want);
                    let hi = (st[i].x.hypot(st[i].y) / b.spec.clearance > 0.96) as usize;
                    worst[hi] = worst[hi].max(e);
                }
            }
        }
        eprintln!("batch vs scalar short bearing: max relative difference {:.2e} (eps <= 0.95), {:.2e} (eps = 0.99)", worst[0], worst[1]);
        // The lanes differ from the scalar law only in psi (atan2_upper within 4 ulp of libm);
        // on the thick side of the film the closed form amplifies that by its cancellation,
        // as it does its own rounding: the bounds are those it keeps against the quadrature
        // (accuracy_report: 1e-11 for eps <= 0.95; the module docs: ~1e-9 near the wall).
        assert!(worst[0] < 1e-11 && worst[1] < 1e-8, "{worst:?}");
    }

    #[test]
    fn batch_flags_the_states_of_the_scalar_checks() {
        let b = ShortBearing::new(&table1()).unwrap();
        let batch = ShortBatch::new(&[&b, &b, &b, &b]).unwrap();
        let c = b.spec.clearance;
        let good = st(0.3 * c, -0.2 * c, 0.01, 0.02);
        let cases = [
            (st(c, 0.0, 0.0, 0.0), 300.0),         // contact
            (st(f64::NAN, 0.0, 0.0, 0.0), 300.0),  // non-finite
            (st(0.0, 0.0, 0.0, 0.0), 0.0),         // A = B = 0: degenerate
            (st(0.5 * c, 0.0, 1e300, 0.0), 300.0), // squares overflow
        ];
        for (k, &(bad, om)) in cases.iter().enumerate() {
            let s = [good, bad, good, good];
            let mut out = [ForceJacobian::default(); LANES];
            assert_eq!(batch.eval(&s, om, &mut out), 0b10, "case {k}");
            let want = b.force_jacobian(&good, om).unwrap();
            for i in [0, 2, 3] {
                assert!(batch_err(&out[i], &want) < 1e-13, "case {k}, lane {i}");
            }
        }
        assert!(ShortBatch::new(&[]).is_none() && ShortBatch::new(&[&b; LANES + 1]).is_none());
    }

    #[test]
    fn accuracy_report() {
        let spec = table1();
        let b = ShortBearing::new(&spec).unwrap();
        let (mut wb, mut wf) = (0.0f64, 0.0f64);
        for p in lcg_states(200, 7) {
            let (s, om, vs) = make_state(spec.clearance, p);
            let f = b.force(&s, om).unwrap();
            let r = brute(&spec, &s, om);
            let eb = (f[0] - r[0]).hypot(f[1] - r[1]) / f[0].hypot(f[1]);
            wb = wb.max(eb);
            wf = wf.max(fd_check(&b, &s, om, vs));
        }
        eprintln!("short bearing: brute-force quadrature worst rel. error {wb:e}, FD Jacobian worst rel. error {wf:e}");
        assert!(wb < 1e-11 && wf < 1e-6);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn closed_form_matches_brute_force(p in arb_state()) {
            let spec = table1();
            let b = ShortBearing::new(&spec).unwrap();
            let (s, om, _) = make_state(spec.clearance, p);
            let f = b.force(&s, om).unwrap();
            let r = brute(&spec, &s, om);
            let scale = f[0].hypot(f[1]);
            prop_assume!(scale > 0.0);
            let err = (f[0] - r[0]).hypot(f[1] - r[1]) / scale;
            prop_assert!(err < 1e-11, "err {err:e}: {f:?} vs {r:?}");
        }

        #[test]
        fn jacobian_matches_finite_differences(p in arb_state()) {
            let spec = table1();
            let b = ShortBearing::new(&spec).unwrap();
            let (s, om, vs) = make_state(spec.clearance, p);
            // Keep away from the non-differentiable A = B = 0 state.
            let g = (2.0 * s.vx + om * s.y).hypot(2.0 * s.vy - om * s.x);
            prop_assume!(g > 1e-2 * vs);
            let err = fd_check(&b, &s, om, vs);
            prop_assert!(err < 1e-6, "FD error {err:e}");
        }

        #[test]
        fn rotational_invariance(p in arb_state(), rot in -PI..PI) {
            let spec = table1();
            let b = ShortBearing::new(&spec).unwrap();
            let (s, om, _) = make_state(spec.clearance, p);
            let (err, scale) = rotation_error(&b, &s, om, rot);
            prop_assert!(err <= 1e-11 * scale);
        }
    }
}
