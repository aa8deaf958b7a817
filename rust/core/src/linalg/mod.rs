//! Sparse and band linear algebra for the assembled finite-element matrices: their storage
//! ([`sparse::SparseMatrix`]), band orderings ([`order`]) and band products and factorizations
//! ([`band`]), so that large models cost O(n b^2) to factorize and O(n b) per solve.

pub mod band;
pub mod order;
pub mod sparse;

pub use band::{BandLu, BandMatrix};
pub use order::Ordering;
pub use sparse::SparseMatrix;

/// The symmetric pattern (neighbours of each index, without the diagonal) of the union of the
/// patterns of `mats`.
pub fn symmetric_pattern(n: usize, mats: &[&SparseMatrix]) -> Vec<Vec<usize>> {
    let mut adj = vec![Vec::new(); n];
    for m in mats {
        for (i, j, _) in m.iter() {
            if i != j {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    adj
}
