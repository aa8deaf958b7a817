//! Roots of a scalar function on an interval, for the yield switch points of the MR films.

/// Most roots returned by [`roots_by_sampling`].
pub const MAX_ROOTS: usize = 8;

/// Roots of `f` on [a, b]: the sign changes between `samples` + 1 equally spaced points, each
/// refined by the Illinois (modified regula falsi) method to a bracket of width <= `tol` (at
/// least 4 eps (|a| + |b|)). Two roots
/// closer than the sample spacing may be missed together (the films that use this lose only the
/// contribution of that thin region, of second order in its width). Returns the count; the roots
/// are in `out[..count]`, increasing. Bounded work: at most `samples` + 1 + 100 per root calls.
pub fn roots_by_sampling(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    b: f64,
    samples: usize,
    tol: f64,
    out: &mut [f64; MAX_ROOTS],
) -> usize {
    let mut n = 0;
    if b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater) || samples == 0 {
        return 0;
    }
    let tol = tol.max(4.0 * f64::EPSILON * (a.abs() + b.abs()));
    let step = (b - a) / samples as f64;
    let mut x0 = a;
    let mut f0 = f(a);
    for k in 1..=samples {
        let x1 = if k == samples { b } else { a + step * k as f64 };
        let f1 = f(x1);
        if n < MAX_ROOTS && ((f0 < 0.0 && f1 > 0.0) || (f0 > 0.0 && f1 < 0.0)) {
            out[n] = illinois(f, x0, f0, x1, f1, tol);
            n += 1;
        }
        x0 = x1;
        f0 = f1;
    }
    n
}

/// Illinois iteration on a bracket with f(lo) f(hi) < 0.
fn illinois(
    f: &mut dyn FnMut(f64) -> f64,
    mut lo: f64,
    mut flo: f64,
    mut hi: f64,
    mut fhi: f64,
    tol: f64,
) -> f64 {
    let mut side = 0i8;
    for _ in 0..100 {
        if hi - lo <= tol {
            break;
        }
        let mut x = (lo * fhi - hi * flo) / (fhi - flo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == (flo < 0.0) {
            lo = x;
            flo = fx;
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = x;
            fhi = fx;
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    // the end with the smaller residual
    if flo.abs() < fhi.abs() {
        lo
    } else {
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_simple_roots_to_rounding() {
        let mut out = [0.0; MAX_ROOTS];
        let mut calls = 0;
        let mut f = |x: f64| {
            calls += 1;
            (x - 0.3) * (x - 1.7) * (x + 2.0)
        };
        let n = roots_by_sampling(&mut f, -1.0, 3.0, 16, 0.0, &mut out);
        assert_eq!(n, 2);
        assert!((out[0] - 0.3).abs() < 1e-14 && (out[1] - 1.7).abs() < 1e-14);
        assert!(calls < 17 + 2 * 40, "{calls} calls");
        // A looser tolerance costs fewer calls and still brackets the root.
        let mut calls_loose = 0;
        let n = roots_by_sampling(
            &mut |x: f64| {
                calls_loose += 1;
                (x - 0.3) * (x - 1.7) * (x + 2.0)
            },
            -1.0,
            3.0,
            16,
            1e-9,
            &mut out,
        );
        assert!(n == 2 && (out[0] - 0.3).abs() < 1e-9 && (out[1] - 1.7).abs() < 1e-9);
        assert!(calls_loose <= calls);
        // Steep and flat: exp(40 x) - 2.
        let n = roots_by_sampling(
            &mut |x: f64| (40.0 * x).exp() - 2.0,
            0.0,
            1.0,
            8,
            0.0,
            &mut out,
        );
        assert_eq!(n, 1);
        assert!((out[0] - 2f64.ln() / 40.0).abs() < 1e-14);
        // No sign change, empty or reversed interval: nothing.
        assert_eq!(
            roots_by_sampling(&mut |x: f64| x * x + 1.0, -1.0, 1.0, 8, 0.0, &mut out),
            0
        );
        assert_eq!(
            roots_by_sampling(&mut |x: f64| x, 1.0, -1.0, 8, 0.0, &mut out),
            0
        );
        assert_eq!(
            roots_by_sampling(&mut |x: f64| x, f64::NAN, 1.0, 8, 0.0, &mut out),
            0
        );
    }
}
