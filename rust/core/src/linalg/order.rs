//! DOF orderings for band storage: the reverse Cuthill-McKee ordering (George & Liu 1981,
//! "Computer solution of large sparse positive definite systems", ch. 4) of a symmetric pattern,
//! kept only when it narrows the band of the given numbering (a shaft line is banded as
//! numbered; a branched model, e.g. with support masses numbered last, is not).

use std::collections::VecDeque;

/// A permutation of the DOFs: `old[k]` is the DOF at new position k, `new[i]` the new position
/// of DOF i.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ordering {
    old: Vec<usize>,
    new: Vec<usize>,
}

impl Ordering {
    pub fn identity(n: usize) -> Self {
        Ordering {
            old: (0..n).collect(),
            new: (0..n).collect(),
        }
    }

    /// From the list of old indices in their new order.
    pub fn from_old(old: Vec<usize>) -> Self {
        let mut new = vec![usize::MAX; old.len()];
        for (k, &o) in old.iter().enumerate() {
            new[o] = k;
        }
        debug_assert!(new.iter().all(|&k| k != usize::MAX), "not a permutation");
        Ordering { old, new }
    }

    pub fn len(&self) -> usize {
        self.old.len()
    }

    pub fn is_empty(&self) -> bool {
        self.old.is_empty()
    }

    pub fn is_identity(&self) -> bool {
        self.old.iter().enumerate().all(|(k, &o)| k == o)
    }

    #[inline]
    pub fn old_of(&self, k: usize) -> usize {
        self.old[k]
    }

    #[inline]
    pub fn new_of(&self, i: usize) -> usize {
        self.new[i]
    }

    /// Old index per new position.
    pub fn old(&self) -> &[usize] {
        &self.old
    }

    /// Half bandwidth of the symmetric pattern `adj` in this numbering.
    pub fn bandwidth(&self, adj: &[Vec<usize>]) -> usize {
        let mut b = 0;
        for (i, nb) in adj.iter().enumerate() {
            for &j in nb {
                b = b.max(self.new[i].abs_diff(self.new[j]));
            }
        }
        b
    }
}

/// The ordering of smaller half bandwidth among the given numbering and reverse Cuthill-McKee,
/// for the symmetric pattern `adj` (neighbours of each DOF), and that bandwidth.
pub fn band_ordering(adj: &[Vec<usize>]) -> (Ordering, usize) {
    let id = Ordering::identity(adj.len());
    let b0 = id.bandwidth(adj);
    let rcm = reverse_cuthill_mckee(adj);
    let b1 = rcm.bandwidth(adj);
    if b1 < b0 {
        (rcm, b1)
    } else {
        (id, b0)
    }
}

/// Reverse Cuthill-McKee, each connected component started from a pseudo-peripheral vertex
/// (the last vertex of a breadth-first search from a vertex of minimum degree, repeated while
/// the eccentricity grows).
pub fn reverse_cuthill_mckee(adj: &[Vec<usize>]) -> Ordering {
    let n = adj.len();
    let mut seen = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let deg = |i: usize| adj[i].len();
    let mut by_degree: Vec<usize> = (0..n).collect();
    by_degree.sort_by_key(|&i| deg(i));
    let levels = |start: usize, mark: &mut Vec<u32>, stamp: u32| -> (usize, usize) {
        // (last vertex of the deepest level with minimum degree, depth)
        let mut q = VecDeque::from([(start, 0usize)]);
        mark[start] = stamp;
        let (mut last, mut depth) = (start, 0);
        while let Some((v, d)) = q.pop_front() {
            if d > depth || (d == depth && deg(v) < deg(last)) {
                last = v;
                depth = d;
            }
            for &w in &adj[v] {
                if mark[w] != stamp {
                    mark[w] = stamp;
                    q.push_back((w, d + 1));
                }
            }
        }
        (last, depth)
    };
    let mut mark = vec![0u32; n];
    let mut stamp = 0u32;
    for &s0 in &by_degree {
        if seen[s0] {
            continue;
        }
        let mut start = s0;
        stamp += 1;
        let (mut far, mut ecc) = levels(start, &mut mark, stamp);
        for _ in 0..8 {
            stamp += 1;
            let (f2, e2) = levels(far, &mut mark, stamp);
            if e2 <= ecc {
                break;
            }
            start = far;
            (far, ecc) = (f2, e2);
        }
        let first = order.len();
        order.push(start);
        seen[start] = true;
        let mut head = first;
        while head < order.len() {
            let v = order[head];
            head += 1;
            let mut next: Vec<usize> = adj[v].iter().copied().filter(|&w| !seen[w]).collect();
            next.sort_by_key(|&w| deg(w));
            next.dedup();
            for w in next {
                if !seen[w] {
                    seen[w] = true;
                    order.push(w);
                }
            }
        }
    }
    order.reverse();
    Ordering::from_old(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path_adj(perm: &[usize]) -> Vec<Vec<usize>> {
        // a path through the vertices in the order `perm`
        let n = perm.len();
        let mut adj = vec![Vec::new(); n];
        for w in perm.windows(2) {
            adj[w[0]].push(w[1]);
            adj[w[1]].push(w[0]);
        }
        adj
    }

    #[test]
    fn rcm_recovers_a_scrambled_path_and_keeps_a_banded_numbering() {
        let perm = [3, 7, 0, 9, 4, 1, 8, 2, 6, 5];
        let adj = path_adj(&perm);
        assert!(Ordering::identity(10).bandwidth(&adj) > 1);
        let (o, b) = band_ordering(&adj);
        assert_eq!(b, 1);
        assert_eq!(o.bandwidth(&adj), 1);
        for k in 0..10 {
            assert_eq!(o.new_of(o.old_of(k)), k);
        }
        let id: Vec<usize> = (0..10).collect();
        let (o, b) = band_ordering(&path_adj(&id));
        assert!(o.is_identity() && b == 1);
    }

    #[test]
    fn rcm_orders_every_component() {
        // two paths and an isolated vertex
        let mut adj = vec![Vec::new(); 6];
        for (a, b) in [(0, 4), (4, 2), (1, 5)] {
            adj[a].push(b);
            adj[b].push(a);
        }
        let o = reverse_cuthill_mckee(&adj);
        let mut seen: Vec<usize> = o.old().to_vec();
        seen.sort();
        assert_eq!(seen, (0..6).collect::<Vec<_>>());
        assert!(o.bandwidth(&adj) <= 1);
    }
}
