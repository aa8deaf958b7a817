//! Arithmetic on one f64 or on four f64 lanes with the same code: a closed-form force law
//! written over [`Lane`] runs as the scalar law for `f64` and, for [`F64x4`], as one
//! straight-line body over four bearings whose every operation is a 4-lane loop that the
//! compiler turns into one vector instruction (AVX2 where the caller is compiled for it). Each
//! lane computes exactly the operations of the scalar code, in the same order.

use std::ops::{Add, Div, Mul, Neg, Sub};

use super::{ForceJacobian, JournalState};

/// Number of lanes of [`F64x4`].
pub const LANES: usize = 4;

/// A value or a vector of values with the operations of the film laws.
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A truth value per lane.
    type Mask: Copy;
    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// |self| with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// Four f64 lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F64x4(pub [f64; LANES]);

#[inline(always)]
fn map2(a: F64x4, b: F64x4, f: impl Fn(f64, f64) -> f64) -> F64x4 {
    F64x4([
        f(a.0[0], b.0[0]),
        f(a.0[1], b.0[1]),
        f(a.0[2], b.0[2]),
        f(a.0[3], b.0[3]),
    ])
}

#[inline(always)]
fn map1(a: F64x4, f: impl Fn(f64) -> f64) -> F64x4 {
    F64x4([f(a.0[0]), f(a.0[1]), f(a.0[2]), f(a.0[3])])
}

macro_rules! binop {
    ($tr:ident, $m:ident, $op:tt) => {
        impl $tr for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $m(self, o: F64x4) -> F64x4 {
                map2(self, o, |a, b| a $op b)
            }
        }
    };
}
binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        map1(self, |a| -a)
    }
}

impl Lane for F64x4 {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x4([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        map1(self, f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        map1(self, f64::abs)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        map2(self, sign, f64::copysign)
    }
    #[inline(always)]
    fn le(self, o: Self) -> [bool; LANES] {
        [
            self.0[0] <= o.0[0],
            self.0[1] <= o.0[1],
            self.0[2] <= o.0[2],
            self.0[3] <= o.0[3],
        ]
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; LANES] {
        [
            self.0[0] > o.0[0],
            self.0[1] > o.0[1],
            self.0[2] > o.0[2],
            self.0[3] > o.0[3],
        ]
    }
    #[inline(always)]
    fn select(m: [bool; LANES], a: Self, b: Self) -> Self {
        F64x4([
            if m[0] { a.0[0] } else { b.0[0] },
            if m[1] { a.0[1] } else { b.0[1] },
            if m[2] { a.0[2] } else { b.0[2] },
            if m[3] { a.0[3] } else { b.0[3] },
        ])
    }
}

/// The journal states `s` (at most [`LANES`]) over the lanes as `[x, y, vx, vy]`, the padding
/// lanes holding a state inside any film (at the centre, moving along x).
#[inline(always)]
pub fn journal_lanes(s: &[JournalState]) -> [F64x4; 4] {
    let (mut x, mut y, mut vx, mut vy) = ([0.0; LANES], [0.0; LANES], [1.0; LANES], [0.0; LANES]);
    for (i, st) in s.iter().enumerate() {
        (x[i], y[i], vx[i], vy[i]) = (st.x, st.y, st.vx, st.vy);
    }
    [F64x4(x), F64x4(y), F64x4(vx), F64x4(vy)]
}

/// Whether lane l of the journal states `[x, y, vx, vy]` and the speed `om` are finite (the
/// state check of a lane kernel).
#[inline(always)]
pub fn finite_lane([x, y, vx, vy]: [F64x4; 4], om: f64, l: usize) -> bool {
    x.0[l].is_finite()
        & y.0[l].is_finite()
        & vx.0[l].is_finite()
        & vy.0[l].is_finite()
        & om.is_finite()
}

/// Lane l of the force `f` and Jacobian `j` into `out[l]` for l < n. Returns the bit mask of
/// the lanes to evaluate with the scalar law instead: those not `regular` and those with a
/// non-finite result (as `check_finite`: v * 0 is 0 for a finite v).
#[inline(always)]
pub fn store_lanes(
    f: [F64x4; 2],
    j: [[F64x4; 4]; 2],
    regular: [bool; LANES],
    n: usize,
    out: &mut [ForceJacobian; LANES],
) -> u32 {
    let zero = F64x4::splat(0.0);
    let z = [
        f[0], f[1], j[0][0], j[0][1], j[0][2], j[0][3], j[1][0], j[1][1], j[1][2], j[1][3],
    ]
    .iter()
    .fold(zero, |z, &v| z + v * zero);
    let mut mask = 0;
    for l in 0..n {
        out[l] = ForceJacobian {
            force: [f[0].0[l], f[1].0[l]],
            jac: [
                [j[0][0].0[l], j[0][1].0[l], j[0][2].0[l], j[0][3].0[l]],
                [j[1][0].0[l], j[1][1].0[l], j[1][2].0[l], j[1][3].0[l]],
            ],
        };
        mask |= (!(regular[l] & (z.0[l] == 0.0)) as u32) << l;
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::type_complexity)]
    fn lanes_compute_the_scalar_operations() {
        let a = F64x4([1.5, -2.0, 0.0, 3e-300]);
        let b = F64x4([0.25, 7.0, -1.0, 2.0]);
        let ops: [(&str, fn(F64x4, F64x4) -> F64x4, fn(f64, f64) -> f64); 6] = [
            ("add", |a, b| a + b, |a, b| a + b),
            ("sub", |a, b| a - b, |a, b| a - b),
            ("mul", |a, b| a * b, |a, b| a * b),
            ("div", |a, b| a / b, |a, b| a / b),
            ("copysign", Lane::copysign, f64::copysign),
            (
                "select le",
                |a, b| F64x4::select(a.le(b), a, b),
                |a, b| if a <= b { a } else { b },
            ),
        ];
        for (name, v, s) in ops {
            let got = v(a, b);
            for l in 0..LANES {
                assert_eq!(
                    got.0[l].to_bits(),
                    s(a.0[l], b.0[l]).to_bits(),
                    "{name} lane {l}"
                );
            }
        }
        let r = (-a).abs().sqrt();
        let g = F64x4::select(a.gt(b), a, b);
        for l in 0..LANES {
            assert_eq!(r.0[l], (-a.0[l]).abs().sqrt());
            assert_eq!(g.0[l], if a.0[l] > b.0[l] { a.0[l] } else { b.0[l] });
        }
    }
}
