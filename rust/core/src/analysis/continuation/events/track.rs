//! Following every mode from one point of a branch to the next: each eigenvalue or multiplier
//! is matched to its continuation by its value and by the overlap of its eigenvector, so that a
//! test function reads the mode that crosses, not whichever value happens to lie nearest the
//! boundary.

use faer::c64;

use crate::analysis::spectrum::Mode;

/// How many modes nearest the boundary are matched by their eigenvectors too.
const WINDOW: usize = 40;

/// A value counts in the window when its relative margin exceeds this (|mu| > 0.5, or a damping
/// ratio below 0.5).
pub const WINDOW_MARGIN: f64 = -0.5;

/// The distance of two values in units comparable across modes: |mu_a - mu_b| for multipliers,
/// |lambda_a - lambda_b| / max(|lambda|) for eigenvalues.
pub fn distance(a: c64, b: c64, discrete: bool) -> f64 {
    let d = (a - b).norm();
    if discrete {
        d
    } else {
        d / a.norm().max(b.norm()).max(f64::MIN_POSITIVE)
    }
}

/// |<u, v>| of two unit vectors.
pub fn overlap(u: &[c64], v: &[c64]) -> f64 {
    u.iter()
        .zip(v)
        .map(|(a, b)| a.conj() * b)
        .sum::<c64>()
        .norm()
}

/// For each mode of `a` the mode of `b` it continues to.
#[derive(Debug, Clone)]
pub struct Matching {
    pub to: Vec<usize>,
    /// A second candidate about as near in value and in vector (not the conjugate of the chosen
    /// one): the match is not clear where the two lie on different sides of the boundary.
    pub alternative: Vec<Option<usize>>,
}

/// The cost of continuing mode `x` as mode `y`: the distance of the values plus the lack of
/// overlap of the vectors.
fn cost(x: &Mode, y: &Mode, discrete: bool) -> f64 {
    distance(x.value, y.value, discrete) + (1.0 - overlap(&x.vector, &y.vector)).max(0.0)
}

/// Match the modes of `a` to those of `b` (same length): the modes of either window (nearest the
/// boundary) by value and vector, greedily by increasing cost; the others by value.
pub fn assign(a: &[Mode], b: &[Mode], discrete: bool) -> Matching {
    let n = a.len().min(b.len());
    let mut to = vec![usize::MAX; a.len()];
    let mut alternative = vec![None; a.len()];
    let mut taken = vec![false; b.len()];
    // the windows (a prefix: modes are sorted by decreasing margin), widened by a few modes so
    // that a mode entering one window is found in the other
    let win = |m: &[Mode]| {
        m.iter()
            .take_while(|x| x.relative_margin(discrete) > WINDOW_MARGIN)
            .count()
            .min(WINDOW)
    };
    let k = (win(a).max(win(b)) + 8).min(n);
    let mut cand: Vec<(f64, usize, usize)> = Vec::with_capacity(k * k);
    for (i, x) in a.iter().enumerate().take(k) {
        for (j, y) in b.iter().enumerate().take(k) {
            cand.push((cost(x, y, discrete), i, j));
        }
    }
    cand.sort_by(|x, y| x.0.total_cmp(&y.0));
    for &(c, i, j) in &cand {
        if to[i] != usize::MAX || taken[j] {
            continue;
        }
        to[i] = j;
        taken[j] = true;
        // a second free candidate nearly as good makes the match unclear, unless it is the
        // conjugate of the chosen one (swapping the members of a pair changes no margin)
        let conj = |jj: usize| {
            distance(b[jj].value, b[j].value.conj(), discrete) <= 1e-9 + 1e-6 * b[j].value.norm()
        };
        let second = cand
            .iter()
            .filter(|&&(_, ii, jj)| ii == i && jj != j && !taken[jj] && !conj(jj))
            .min_by(|x, y| x.0.total_cmp(&y.0));
        alternative[i] = second.filter(|x| x.0 < 1.1 * c + 1e-9).map(|x| x.2);
    }
    // the rest by value, nearest first
    let mut rest: Vec<(f64, usize, usize)> = vec![];
    for i in (0..a.len()).filter(|&i| to[i] == usize::MAX) {
        for j in (0..b.len()).filter(|&j| !taken[j]) {
            rest.push((distance(a[i].value, b[j].value, discrete), i, j));
        }
    }
    rest.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (_, i, j) in rest {
        if to[i] == usize::MAX && !taken[j] {
            to[i] = j;
            taken[j] = true;
        }
    }
    Matching { to, alternative }
}

/// The mode of `modes` that continues `reference` (by value and vector), with its cost.
pub fn find(reference: &Mode, modes: &[Mode], discrete: bool) -> Option<(usize, f64)> {
    modes
        .iter()
        .enumerate()
        .map(|(j, m)| (j, cost(reference, m, discrete)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(value: c64, vector: Vec<c64>) -> Mode {
        let n = vector.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        Mode {
            value,
            vector: vector.into_iter().map(|z| z / n).collect(),
            omega: 1.0,
            resolved: true,
            tol: 1e-8,
        }
    }

    #[test]
    fn two_values_that_pass_each_other_are_told_apart_by_their_vectors() {
        let (e1, e2) = (
            vec![c64::new(1.0, 0.0), c64::new(0.0, 0.0)],
            vec![c64::new(0.0, 0.0), c64::new(1.0, 0.0)],
        );
        // mode 1 moves from 0.90 to 0.98 and mode 2 from 0.97 to 0.91: by value alone they swap
        let a = vec![
            mode(c64::new(0.97, 0.0), e2.clone()),
            mode(c64::new(0.90, 0.0), e1.clone()),
        ];
        let b = vec![mode(c64::new(0.98, 0.0), e1), mode(c64::new(0.91, 0.0), e2)];
        let m = assign(&a, &b, true);
        assert_eq!(m.to, vec![1, 0]);
        assert!(m.alternative.iter().all(Option::is_none));
    }
}
