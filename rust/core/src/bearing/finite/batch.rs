//! Up to [`LANES`] finite bearings evaluated together through their force tables: the
//! operations of [`super::FiniteBearing::force_jacobian_at`] on the table path (the state
//! checks, the reduced state, [`ForceTable::eval`], the map back to the physical force and
//! Jacobian, the finiteness check) as one straight-line body over [`F64x4`] lanes, with the
//! per-lane cell lookup and coefficient gather in between. Each lane computes the operations of
//! the scalar path in the same order, except the angle psi: [`atan2_upper`] (within a few ulp
//! of libm) on the half plane of |eta| instead of the libm atan2.

use std::f64::consts::PI;
use std::sync::Arc;

use super::table::{unreduce, ForceTable, EPS_MIN};
use super::FiniteBearing;
use crate::bearing::batch::LaneKernel;
use crate::bearing::lanes::{finite_lane, journal_lanes, store_lanes, F64x4, Lane, LANES};
use crate::bearing::short::atan2_upper;
use crate::bearing::{ForceJacobian, JournalState};

/// Finite bearings with force tables (Newtonian film, no coil) evaluated together.
#[derive(Debug, Clone)]
pub struct TableBatch {
    /// per lane (padding lanes: the first bearing's)
    tables: [Arc<ForceTable>; LANES],
    c: F64x4,
    kf: F64x4,
    eps_max: F64x4,
    n: usize,
}

impl LaneKernel for TableBatch {
    fn len(&self) -> usize {
        self.n
    }

    /// Flagged: a non-finite input, contact, a state outside the table or with A = B = 0, a
    /// non-finite result (the scalar law decides: its direct solve outside the table).
    #[inline(always)]
    fn eval(&self, s: &[JournalState], om: f64, out: &mut [ForceJacobian; LANES]) -> u32 {
        self.eval_with(s, om, out, angle)
    }
}

impl TableBatch {
    /// The batch of `bearings` (None for none, more than [`LANES`], or a bearing that is not
    /// on the table path at every state inside the table: see
    /// [`FiniteBearing::batchable`]).
    pub fn new(bearings: &[&FiniteBearing]) -> Option<Self> {
        if bearings.is_empty() || bearings.len() > LANES || !bearings.iter().all(|b| b.batchable())
        {
            return None;
        }
        let table = |l: usize| {
            bearings[l.min(bearings.len() - 1)]
                .table
                .clone()
                .expect("batchable")
        };
        let tables = [table(0), table(1), table(2), table(3)];
        let (mut c, mut kf) = ([1.0; LANES], [1.0; LANES]);
        for (l, b) in bearings.iter().enumerate() {
            c[l] = b.spec.clearance;
            kf[l] = b.kf;
        }
        let eps_max = F64x4([0, 1, 2, 3].map(|l| tables[l].max_eccentricity()));
        Some(TableBatch {
            tables,
            c: F64x4(c),
            kf: F64x4(kf),
            eps_max,
            n: bearings.len(),
        })
    }

    /// [`LaneKernel::eval`] with the angle psi(eta, xi) in [0, 2 pi] from `psi_of`.
    #[inline(always)]
    fn eval_with(
        &self,
        s: &[JournalState],
        om: f64,
        out: &mut [ForceJacobian; LANES],
        psi_of: impl Fn(F64x4, F64x4) -> F64x4,
    ) -> u32 {
        let n = self.n;
        let [x, y, vx, vy] = journal_lanes(&s[..n]);
        let (omv, c) = (F64x4::splat(om), self.c);
        let (zero, one, two) = (F64x4::splat(0.0), F64x4::splat(1.0), F64x4::splat(2.0));
        // check_state, then the reduced state of FiniteBearing::force_jacobian_at
        let e = (x * x + y * y).sqrt();
        let (xx, yy, eps) = (x / c, y / c, e / c);
        let a = two * vx + omv * y;
        let b = two * vy - omv * x;
        // ForceTable::eval
        let g2 = a * a + b * b;
        let mut regular = [false; LANES];
        for (l, r) in regular.iter_mut().enumerate() {
            *r = finite_lane([x, y, vx, vy], om, l)
                & (e.0[l] < c.0[l])
                & (eps.0[l] <= self.eps_max.0[l])
                & (g2.0[l] > 0.0)
                & g2.0[l].is_finite();
        }
        // irregular lanes compute on a harmless state (their results are discarded)
        let (g2, eps) = (
            F64x4::select(regular, g2, one),
            F64x4::select(regular, eps, F64x4::splat(0.5 * EPS_MIN)),
        );
        let g = g2.sqrt();
        let (cg, sg) = (a / g, b / g);
        let xi = xx * cg + yy * sg;
        let eta = -xx * sg + yy * cg;
        let big = eps.gt(F64x4::splat(EPS_MIN));
        let psi = F64x4::select(big, psi_of(eta, xi), zero);
        let e = F64x4::select(big, eps, F64x4::splat(EPS_MIN));
        let cp = F64x4::select(big, xi / eps, one);
        let sp = F64x4::select(big, eta / eps, zero);
        let [phi, d_x, d_y, d_a, d_b] = unreduce(g, cg, sg, cp, sp, e, self.interp(e, psi));
        // FiniteBearing::to_physical
        let k = -self.kf;
        let ic = one / c;
        let mut force = [zero; 2];
        let mut jac = [[zero; 4]; 2];
        for i in 0..2 {
            force[i] = k * phi[i];
            jac[i] = [
                k * (d_x[i] * ic - omv * d_b[i]),
                k * (d_y[i] * ic + omv * d_a[i]),
                two * k * d_a[i],
                two * k * d_b[i],
            ];
        }
        store_lanes(force, jac, regular, n, out)
    }

    /// [`ForceTable::interp`] per lane: the cells located and their coefficients gathered lane
    /// by lane, the bicubic evaluated over the lanes.
    #[inline(always)]
    fn interp(&self, e: F64x4, psi: F64x4) -> ([F64x4; 2], [F64x4; 2], [F64x4; 2]) {
        // (one call per lane written out: a closure over the lanes is not inlined)
        let l0 = self.tables[0].locate(e.0[0], psi.0[0]);
        let l1 = self.tables[1].locate(e.0[1], psi.0[1]);
        let l2 = self.tables[2].locate(e.0[2], psi.0[2]);
        let l3 = self.tables[3].locate(e.0[3], psi.0[3]);
        let cells = [l0.0, l1.0, l2.0, l3.0];
        let (t, s) = (
            F64x4([l0.1, l1.1, l2.1, l3.1]),
            F64x4([l0.2, l1.2, l2.2, l3.2]),
        );
        let (ihe, idp) = (
            F64x4([l0.3, l1.3, l2.3, l3.3]),
            F64x4([l0.4, l1.4, l2.4, l3.4]),
        );
        let coef = |m: usize| F64x4([cells[0][m], cells[1][m], cells[2][m], cells[3][m]]);
        let (two, three) = (F64x4::splat(2.0), F64x4::splat(3.0));
        let zero = F64x4::splat(0.0);
        let (mut f, mut fe, mut fp) = ([zero; 2], [zero; 2], [zero; 2]);
        for k in 0..2 {
            let mut r = [zero; 4];
            let mut rs = [zero; 4];
            for m in 0..4 {
                let o = 16 * k + 4 * m;
                let (c0, c1, c2, c3) = (coef(o), coef(o + 1), coef(o + 2), coef(o + 3));
                r[m] = ((c3 * s + c2) * s + c1) * s + c0;
                rs[m] = (three * c3 * s + two * c2) * s + c1;
            }
            f[k] = ((r[3] * t + r[2]) * t + r[1]) * t + r[0];
            fe[k] = ((three * r[3] * t + two * r[2]) * t + r[1]) * ihe;
            fp[k] = (((rs[3] * t + rs[2]) * t + rs[1]) * t + rs[0]) * idp;
        }
        (f, fe, fp)
    }
}

/// atan2(eta, xi) in [0, 2 pi] (the scalar path's psi to a few ulp): [`atan2_upper`] on the
/// upper half plane, pi + atan2(-eta, -xi) on the lower one.
#[inline(always)]
fn angle(eta: F64x4, xi: F64x4) -> F64x4 {
    let lower = F64x4::splat(0.0).gt(eta);
    let at = atan2_upper(eta.abs(), F64x4::select(lower, -xi, xi));
    F64x4::select(lower, at + F64x4::splat(PI), at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::finite::tests::table1;
    use crate::bearing::finite::{Cache, Cavitation, TableChoice, TableSpec};
    use crate::bearing::test_support::{st, uniform};
    use crate::bearing::Bearing;
    use std::f64::consts::TAU;

    /// A table bearing of the paper's Table 1 geometry with L/D scaled by `ld` (another table).
    fn bearing(cav: Cavitation, ld: f64, clearance: f64, viscosity: f64) -> FiniteBearing {
        let mut spec = table1(32, 8, cav);
        spec.length *= ld;
        spec.clearance = clearance;
        spec.viscosity = viscosity;
        spec.table = TableChoice::Table(TableSpec {
            eccentricity_points: 20,
            angle_points: 32,
            max_eccentricity: 0.95,
        });
        FiniteBearing::with_cache(&spec, &Cache::Off).unwrap()
    }

    /// Largest difference of force and of each Jacobian block (positions, velocities) relative
    /// to the largest entry of that part of the reference.
    fn rel_err(a: &ForceJacobian, b: &ForceJacobian) -> [f64; 3] {
        let part = |cols: std::ops::Range<usize>,
                    get: &dyn Fn(&ForceJacobian, usize, usize) -> f64| {
            let (mut d, mut m) = (0.0f64, 0.0f64);
            for i in 0..2 {
                for j in cols.clone() {
                    d = d.max((get(a, i, j) - get(b, i, j)).abs());
                    m = m.max(get(b, i, j).abs());
                }
            }
            d / m
        };
        [
            part(0..1, &|f, i, _| f.force[i]),
            part(0..2, &|f, i, j| f.jac[i][j]),
            part(2..4, &|f, i, j| f.jac[i][j]),
        ]
    }

    /// Four bearings of two geometries (two tables), clearances and viscosities, at states
    /// drawn over the whole table (eccentricity ratio up to its end, every direction of the
    /// squeeze-wedge vector, speeds from 0): the batch gives the scalar table path to rounding,
    /// lane by lane, for batches of 1..4.
    #[test]
    fn batch_equals_the_scalar_table_path() {
        for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
            let laws = [
                bearing(cav, 1.0, 0.42e-3, 0.2),
                bearing(cav, 1.6, 0.1e-3, 0.05),
                bearing(cav, 1.0, 0.3e-3, 0.1),
                bearing(cav, 1.6, 0.42e-3, 0.2),
            ];
            assert_ne!(laws[0].table().unwrap().key, laws[1].table().unwrap().key);
            let refs: Vec<&FiniteBearing> = laws.iter().collect();
            let mut u = uniform(17);
            let mut worst = [0.0f64; 3];
            for n in 1..=LANES {
                let batch = TableBatch::new(&refs[..n]).unwrap();
                assert_eq!(batch.len(), n);
                for k in 0..1500 {
                    let om = if k % 10 == 0 { 0.0 } else { 1000.0 * u() };
                    let st: Vec<JournalState> = laws
                        .iter()
                        .map(|b| {
                            let c = b.spec.clearance;
                            let (eps, th) = (0.95 * u(), TAU * u());
                            let v = c * 300.0;
                            JournalState {
                                x: eps * c * th.cos(),
                                y: eps * c * th.sin(),
                                vx: v * (2.0 * u() - 1.0),
                                vy: v * (2.0 * u() - 1.0),
                            }
                        })
                        .collect();
                    let mut out = [ForceJacobian::default(); LANES];
                    assert_eq!(
                        batch.eval(&st, om, &mut out),
                        0,
                        "{cav:?} {k}: a regular state flagged"
                    );
                    for l in 0..n {
                        let want = laws[l].force_jacobian(&st[l], om).unwrap();
                        let e = rel_err(&out[l], &want);
                        for p in 0..3 {
                            worst[p] = worst[p].max(e[p]);
                        }
                    }
                }
            }
            eprintln!("table batch vs scalar ({cav:?}): max relative difference force {:.2e}, position block {:.2e}, velocity block {:.2e}", worst[0], worst[1], worst[2]);
            // the lanes differ from the scalar path by psi's last bits (atan2_upper)
            assert!(worst.iter().all(|&w| w < 1e-13), "{worst:?}");
        }
    }

    /// With the scalar path's angle (libm atan2 lane by lane) the batch computes exactly its
    /// operations: equal to the last bit.
    #[test]
    fn batch_with_the_libm_angle_is_the_scalar_path_bit_for_bit() {
        let libm = |eta: F64x4, xi: F64x4| {
            F64x4([0, 1, 2, 3].map(|l| {
                let p = eta.0[l].atan2(xi.0[l]);
                if p < 0.0 {
                    p + TAU
                } else {
                    p
                }
            }))
        };
        for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
            let laws = [
                bearing(cav, 1.0, 0.42e-3, 0.2),
                bearing(cav, 1.6, 0.1e-3, 0.05),
            ];
            let refs = [&laws[0], &laws[1], &laws[1], &laws[0]];
            let batch = TableBatch::new(&refs).unwrap();
            let mut u = uniform(5);
            for k in 0..3000 {
                let om = if k % 10 == 0 { 0.0 } else { 1000.0 * u() };
                let st: [JournalState; LANES] = std::array::from_fn(|l| {
                    let c = refs[l].spec.clearance;
                    // eccentricity ratios up to the table's end, the centre included
                    let eps = if k % 50 == 0 { 0.0 } else { 0.95 * u() };
                    let th = TAU * u();
                    JournalState {
                        x: eps * c * th.cos(),
                        y: eps * c * th.sin(),
                        vx: c * 300.0 * (2.0 * u() - 1.0),
                        vy: c * 300.0 * (2.0 * u() - 1.0),
                    }
                });
                let mut out = [ForceJacobian::default(); LANES];
                assert_eq!(batch.eval_with(&st, om, &mut out, libm), 0);
                for l in 0..LANES {
                    assert_eq!(
                        out[l],
                        refs[l].force_jacobian(&st[l], om).unwrap(),
                        "{cav:?} {k} lane {l}"
                    );
                }
            }
        }
    }

    /// The states the scalar path sends elsewhere (checks, the direct solve) are flagged: the
    /// results there are the scalar law's business; the other lanes are unaffected.
    #[test]
    fn batch_flags_the_states_off_the_table_path() {
        let b = bearing(Cavitation::Gumbel, 1.0, 0.42e-3, 0.2);
        let batch = TableBatch::new(&[&b, &b, &b, &b]).unwrap();
        let c = b.spec.clearance;
        let om = 400.0;
        let good = st(0.3 * c, -0.2 * c, 0.1 * c * om, 0.05 * c * om);
        let bad = [
            JournalState {
                x: f64::NAN,
                ..good
            },
            JournalState {
                vy: f64::INFINITY,
                ..good
            },
            JournalState {
                x: c,
                y: 0.0,
                ..good
            },
            JournalState {
                x: 0.97 * c,
                y: 0.0,
                ..good
            },
            // A = 2 vx + om y = 0, B = 2 vy - om x = 0
            JournalState {
                x: 0.2 * c,
                y: 0.1 * c,
                vx: -0.5 * om * 0.1 * c,
                vy: 0.5 * om * 0.2 * c,
            },
            JournalState { vx: 1e300, ..good },
        ];
        let want = b.force_jacobian(&good, om).unwrap();
        for (k, s) in bad.iter().enumerate() {
            let mut out = [ForceJacobian::default(); LANES];
            assert_eq!(
                batch.eval(&[good, *s, good, good], om, &mut out),
                0b10,
                "case {k}"
            );
            for l in [0, 2, 3] {
                assert!(
                    rel_err(&out[l], &want).iter().all(|&e| e < 1e-13),
                    "case {k}, lane {l}"
                );
            }
        }
        let mut out = [ForceJacobian::default(); LANES];
        assert_eq!(batch.eval(&[good; LANES], f64::NAN, &mut out), 0b1111);
        // the centre of the bearing (the polar frame's singular point) is on the table path
        let centre = JournalState {
            x: 0.0,
            y: 0.0,
            ..good
        };
        assert_eq!(batch.eval(&[centre; LANES], om, &mut out), 0);
        assert!(rel_err(&out[0], &b.force_jacobian(&centre, om).unwrap())
            .iter()
            .all(|&e| e < 1e-13));
        assert!(TableBatch::new(&[]).is_none() && TableBatch::new(&[&b; LANES + 1]).is_none());
        assert!(TableBatch::new(&[&FiniteBearing::direct(&b.spec).unwrap()]).is_none());
    }
}
