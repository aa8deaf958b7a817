//! The MR film's Gauss quadrature four nodes at a time: the integrand of
//! [`super::mr::MrBearing`]'s film (docs/physics.md, MR bearing; the module doc of [`super::mr`])
//! evaluated over [`F64x4`] lanes, with the nodes' cos/sin from a polynomial over the lanes
//! ([`sin_cos_pi`]) instead of one libm sin_cos per mirrored pair, and the paper's quadratic
//! yield law in closed form (no division per node). The caller compiles it for AVX2 + FMA when
//! the CPU has them (every lane operation one vector instruction) and for the baseline target
//! otherwise; both give the same results. The scalar node loop of [`super::mr`] stays the
//! reference (and the path of a magnetic circuit, whose field solve is warm-started node by node).

use super::lanes::{F64x4, Lane, LANES};
use super::short::atan2_upper;

/// The nonnegative half of a symmetric Gauss rule on [-1, 1] in groups of [`LANES`]: nodes
/// x_j >= 0 and weights; a middle node (odd rule) appears once with half its weight (it is
/// visited on both sides), padding nodes have weight 0.
#[derive(Debug, Clone, Default)]
pub(crate) struct HalfRule {
    pub x: Vec<F64x4>,
    pub w: Vec<F64x4>,
}

impl HalfRule {
    pub fn new(nodes: &[f64], weights: &[f64]) -> Self {
        let n = nodes.len();
        let (mut x, mut w) = (vec![], vec![]);
        for j in n.div_ceil(2)..n {
            x.push(nodes[j]);
            w.push(weights[j]);
        }
        if n % 2 == 1 {
            x.push(0.0);
            w.push(0.5 * weights[n / 2]);
        }
        while x.len() % LANES != 0 {
            x.push(0.0);
            w.push(0.0);
        }
        let group = |v: &[f64]| {
            v.chunks(LANES)
                .map(|c| F64x4([c[0], c[1], c[2], c[3]]))
                .collect()
        };
        Self {
            x: group(&x),
            w: group(&w),
        }
    }
}

/// sin and cos of d for |d| <= pi (absolute error ~3e-16): Taylor polynomials of d / 2 (to
/// degree 21 for sin and 22 for cos, truncation below 2e-18 on [-pi/2, pi/2]), then one angle
/// doubling. No branches, the same operations in every lane.
#[inline(always)]
pub(crate) fn sin_cos_pi<V: Lane>(d: V) -> (V, V) {
    // 1 / n! for the odd (sin) and even (cos) terms, highest first
    const S: [f64; 11] = [
        1.0 / 51_090_942_171_709_440_000.0,
        -1.0 / 121_645_100_408_832_000.0,
        1.0 / 355_687_428_096_000.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 39_916_800.0,
        1.0 / 362_880.0,
        -1.0 / 5_040.0,
        1.0 / 120.0,
        -1.0 / 6.0,
        1.0,
    ];
    const C: [f64; 12] = [
        -1.0 / 1_124_000_727_777_607_680_000.0,
        1.0 / 2_432_902_008_176_640_000.0,
        -1.0 / 6_402_373_705_728_000.0,
        1.0 / 20_922_789_888_000.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 479_001_600.0,
        -1.0 / 3_628_800.0,
        1.0 / 40_320.0,
        -1.0 / 720.0,
        1.0 / 24.0,
        -0.5,
        1.0,
    ];
    let n = V::splat;
    let r = n(0.5) * d;
    let z = r * r;
    let mut ps = n(S[0]);
    for &k in &S[1..] {
        ps = ps * z + n(k);
    }
    let mut pc = n(C[0]);
    for &k in &C[1..] {
        pc = pc * z + n(k);
    }
    let (s, c) = (ps * r, pc);
    (n(2.0) * s * c, (c - s) * (c + s))
}

/// [`super::mr::sommerfeld_arc`] with both angles from one [`atan2_upper`] over the lanes (the
/// sign of y restored: atan2(y, x) = sign(y) atan2(|y|, x); x != 0 here since eps < 1) and the
/// wrap by one comparison instead of a remainder: the same angles to ~1e-16 rad.
#[inline(always)]
pub(crate) fn sommerfeld_arc_lanes(
    ct: f64,
    st: f64,
    eps: f64,
    be: f64,
    cs: f64,
    sn: f64,
) -> (f64, f64) {
    let cp1 = sn * ct - cs * st;
    let sp1 = -(cs * ct + sn * st);
    let (y1, x1, y2, x2) = (be * sp1, cp1 - eps, -be * sp1, -cp1 - eps);
    let a = atan2_upper(
        F64x4([y1.abs(), y2.abs(), 1.0, 1.0]),
        F64x4([x1, x2, 1.0, 1.0]),
    );
    let (p1, p2raw) = (a.0[0].copysign(y1), a.0[1].copysign(y2));
    let d = p2raw - p1;
    (
        p1,
        p1 + if d < 0.0 {
            d + 2.0 * std::f64::consts::PI
        } else {
            d
        },
    )
}

/// Sums of the film integrand over the nodes (force, position and damping moments), per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moments {
    pub f1: F64x4,
    pub f2: F64x4,
    pub q11: F64x4,
    pub q12: F64x4,
    pub q22: F64x4,
    pub m11: F64x4,
    pub m12: F64x4,
    pub m22: F64x4,
}

impl Moments {
    pub fn zero() -> Self {
        let z = F64x4::splat(0.0);
        Self {
            f1: z,
            f2: z,
            q11: z,
            q12: z,
            q22: z,
            m11: z,
            m12: z,
            m22: z,
        }
    }

    /// The lane sums [f1, f2, q11, q12, q22, m11, m12, m22].
    #[inline(always)]
    pub fn total(&self) -> [f64; 8] {
        let s = |v: F64x4| (v.0[0] + v.0[1]) + (v.0[2] + v.0[3]);
        [
            s(self.f1),
            s(self.f2),
            s(self.q11),
            s(self.q12),
            s(self.q22),
            s(self.m11),
            s(self.m12),
            s(self.m22),
        ]
    }
}

/// The journal and the Sommerfeld map of one evaluation: h = cbe2 / (1 + eps cos psi), journal
/// direction (ct, st), wedge/squeeze coefficients g = ga cos T + gb sin T, iw0 = 1 / (c^3 be^5).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Film {
    pub eps: f64,
    pub be: f64,
    pub cbe2: f64,
    pub ct: f64,
    pub st: f64,
    pub ga: f64,
    pub gb: f64,
    pub iw0: f64,
}

/// The viscosity on one sub-arc: (mu, dmu/dh) at four film thicknesses h with 1 / h = ih.
pub(crate) enum ArcViscosity<'a> {
    /// Pre-yield, or a yield-free film: mu constant.
    Constant(f64),
    /// Post-yield, paper field H = u / h with tau0 = A H^2: mu = mu_f + kq / h,
    /// dmu/dh = -kq / h^2 with kq = A u^2 / (R |Omega|).
    Quadratic { mu_f: f64, kq: f64 },
    /// Post-yield, any other law: the scalar law per lane, `law(h) = (mu, dmu/dh)`.
    PerNode(&'a dyn Fn(f64) -> (f64, f64)),
}

/// Add the nodes of the sub-arc pm +- hl (a symmetric rule `rule`, `(spm, cpm)` = sin_cos(pm)) to
/// `acc`: the same integrand as the scalar node loop of [`super::mr`].
#[inline(always)]
pub(crate) fn add_arc(
    acc: &mut Moments,
    rule: &HalfRule,
    f: &Film,
    hl: f64,
    sc: (f64, f64),
    visc: &ArcViscosity,
) {
    let n = F64x4::splat;
    match *visc {
        ArcViscosity::Constant(mu) => add_nodes(acc, rule, f, hl, sc, |_, _| (n(mu), n(0.0))),
        ArcViscosity::Quadratic { mu_f, kq } => add_nodes(acc, rule, f, hl, sc, |ih, _| {
            let t = n(kq) * ih;
            (n(mu_f) + t, -(t * ih))
        }),
        ArcViscosity::PerNode(law) => add_nodes(acc, rule, f, hl, sc, |_, h| {
            let (mut mu, mut dmu) = ([0.0; LANES], [0.0; LANES]);
            for l in 0..LANES {
                (mu[l], dmu[l]) = law(h.0[l]);
            }
            (F64x4(mu), F64x4(dmu))
        }),
    }
}

/// [`add_arc`] for one viscosity law `visc(1 / h, h) = (mu, dmu/dh)` on four nodes.
#[inline(always)]
fn add_nodes(
    acc: &mut Moments,
    rule: &HalfRule,
    f: &Film,
    hl: f64,
    (spm, cpm): (f64, f64),
    visc: impl Fn(F64x4, F64x4) -> (F64x4, F64x4),
) {
    let n = F64x4::splat;
    let (eps, be, cbe2, ct, st, ga, gb) = (
        n(f.eps),
        n(f.be),
        n(f.cbe2),
        n(f.ct),
        n(f.st),
        n(f.ga),
        n(f.gb),
    );
    let (one, three, icbe2) = (n(1.0), n(3.0), n(1.0 / f.cbe2));
    let hlw = n(hl * f.iw0);
    let (spm, cpm, hl) = (n(spm), n(cpm), n(hl));
    let mut a = *acc;
    for (&xj, &wj) in rule.x.iter().zip(&rule.w) {
        let (sd, cd) = sin_cos_pi(hl * xj);
        let (a1, a2) = (cpm * cd, spm * sd);
        let (b1, b2) = (spm * cd, cpm * sd);
        for (cp, sp) in [(a1 - a2, b1 + b2), (a1 + a2, b1 - b2)] {
            let den = one + eps * cp;
            let iden = one / den;
            let cf = (cp + eps) * iden;
            let sf = be * sp * iden;
            let ctt = ct * cf - st * sf;
            let stt = st * cf + ct * sf;
            // h = cbe2 / den, 1 / h = den / cbe2
            let ih = den * icbe2;
            let wt = wj * hlw * den * den;
            let g = ga * ctt + gb * stt;
            let (mu, dmu) = visc(ih, cbe2 * iden);
            let fm = mu * g * wt;
            a.f1 = a.f1 + fm * ctt;
            a.f2 = a.f2 + fm * stt;
            let q = (three * mu * ih - dmu) * g * wt;
            let mm = mu * wt;
            let (c2, cs2, s2) = (ctt * ctt, ctt * stt, stt * stt);
            a.q11 = a.q11 + q * c2;
            a.q12 = a.q12 + q * cs2;
            a.q22 = a.q22 + q * s2;
            a.m11 = a.m11 + mm * c2;
            a.m12 = a.m12 + mm * cs2;
            a.m22 = a.m22 + mm * s2;
        }
    }
    *acc = a;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::mr::gauss_legendre;
    use crate::bearing::test_support::uniform;
    use std::f64::consts::PI;

    #[test]
    fn sin_cos_pi_matches_libm() {
        let mut worst: f64 = 0.0;
        let m = 20_000;
        for i in 0..=m {
            let d = PI * (2.0 * i as f64 / m as f64 - 1.0);
            let (s, c) = sin_cos_pi(d);
            worst = worst.max((s - d.sin()).abs()).max((c - d.cos()).abs());
            // the lanes compute the scalar operations
            let (sv, cv) = sin_cos_pi(F64x4([d, -d, 0.5 * d, 0.0]));
            for (l, dl) in [d, -d, 0.5 * d, 0.0].into_iter().enumerate() {
                let (sl, cl) = sin_cos_pi(dl);
                assert_eq!(
                    (sv.0[l].to_bits(), cv.0[l].to_bits()),
                    (sl.to_bits(), cl.to_bits())
                );
            }
        }
        eprintln!("sin_cos_pi on [-pi, pi]: worst absolute error {worst:.1e}");
        assert!(worst < 1e-15, "{worst:e}");
        assert_eq!(sin_cos_pi(0.0), (0.0, 1.0));
    }

    #[test]
    fn sommerfeld_arc_lanes_matches_libm() {
        use crate::bearing::mr::sommerfeld_arc;
        let mut u = uniform(7);
        let mut worst: f64 = 0.0;
        for k in 0..20_000 {
            let (th, ts) = (PI * (2.0 * u() - 1.0), PI * (2.0 * u() - 1.0));
            // exact axis directions too (y = 0 in the atan2)
            let ts = if k % 10 == 0 {
                th + [0.0, PI / 2.0, -PI / 2.0, PI][k % 4]
            } else {
                ts
            };
            let eps = if k % 3 == 0 {
                1.0 - 10f64.powf(-8.0 * u())
            } else {
                u()
            };
            let be = ((1.0 - eps) * (1.0 + eps)).sqrt();
            let (a, b) = (
                sommerfeld_arc(th.cos(), th.sin(), eps, be, ts.cos(), ts.sin()),
                sommerfeld_arc_lanes(th.cos(), th.sin(), eps, be, ts.cos(), ts.sin()),
            );
            worst = worst.max((a.0 - b.0).abs()).max((a.1 - b.1).abs());
            assert!(b.1 > b.0 && b.1 - b.0 <= 2.0 * PI, "{b:?}");
        }
        eprintln!("Sommerfeld arc ends, lane atan2 vs libm: worst {worst:.1e} rad");
        assert!(worst < 4e-15, "{worst:e}");
    }

    #[test]
    fn half_rule_integrates_like_the_full_rule() {
        for n in [1usize, 2, 5, 16, 24, 40, 41] {
            let (x, w) = gauss_legendre(n);
            let r = HalfRule::new(&x, &w);
            assert_eq!(r.x.len(), n.div_ceil(2).div_ceil(LANES));
            // int_{-1}^{1} f over both sides of the half rule, f = exp (not symmetric)
            let mut half = 0.0;
            for (xs, ws) in r.x.iter().zip(&r.w) {
                for l in 0..LANES {
                    half += ws.0[l] * (xs.0[l].exp() + (-xs.0[l]).exp());
                }
            }
            let full: f64 = x.iter().zip(&w).map(|(x, w)| w * x.exp()).sum();
            assert!(
                (half - full).abs() < 1e-14 * full,
                "n {n}: {half} vs {full}"
            );
        }
    }
}
