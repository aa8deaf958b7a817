//! What the force-law benches share (the rotors, start states and options of all benches are the
//! core's reference models, `mrrotor_core::reference`).

use std::hint::black_box;

use criterion::Criterion;
use mrrotor_core::bearing::{Bearing, JournalState};

/// Benchmark the force and Jacobian of `law` at `s` and `speed` (statically dispatched).
pub fn bench_law<B: Bearing>(
    cr: &mut Criterion,
    name: &str,
    law: &B,
    s: &JournalState,
    speed: f64,
) {
    cr.bench_function(name, |b| {
        b.iter(|| {
            black_box(law)
                .force_jacobian(black_box(s), black_box(speed))
                .unwrap()
        })
    });
}
