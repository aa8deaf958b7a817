//! Force + Jacobian of one bearing: the Newtonian short bearing (paper Table 1, closed form) and
//! the MR bearing (paper Table 2, Gauss quadrature), at eps ~ 0.5 with nonzero velocities.

use criterion::{criterion_group, criterion_main, Criterion};
use mrrotor_core::bearing::mr::MrBearing;
use mrrotor_core::bearing::short::ShortBearing;
use mrrotor_core::bearing::{Bearing, JournalState};
use mrrotor_core::model::{MmfConvention, MrBearingSpec, ShortBearingSpec, YieldLawKind};
use std::hint::black_box;

fn bearings(cr: &mut Criterion) {
    let speed = 500.0;
    let short = ShortBearing::new(&ShortBearingSpec {
        node: 0,
        support: None,
        radius: 11.5e-3,
        length: 14e-3,
        clearance: 0.42e-3,
        viscosity: 0.2,
    })
    .unwrap();
    let c = 0.42e-3;
    let s = JournalState { x: 0.4 * c, y: -0.3 * c, vx: 0.2 * c * speed, vy: -0.1 * c * speed };
    cr.bench_function("short_force_jacobian", |b| b.iter(|| black_box(&short).force_jacobian(black_box(&s), black_box(speed)).unwrap()));

    let mr_spec = MrBearingSpec {
        node: 0,
        support: None,
        radius: 33.35e-3,
        length: 0.1,
        clearance: 10e-6,
        viscosity: 0.09,
        current: 1.0,
        turns: 570.0,
        plastic_viscosity_ratio: 20.0,
        yield_law: YieldLawKind::Quadratic,
        yield_coefficient: 1e-10,
        yield_exponent: 2.0,
        yield_saturation: None,
        permeability: 5.0 * 4e-7 * std::f64::consts::PI,
        mmf: MmfConvention::HalfTurns,
    };
    let mr = MrBearing::new(&mr_spec).unwrap();
    let c = mr_spec.clearance;
    let s = JournalState { x: 0.4 * c, y: -0.3 * c, vx: 0.2 * c * speed, vy: -0.1 * c * speed };
    cr.bench_function("mr_force_jacobian", |b| b.iter(|| black_box(&mr).force_jacobian(black_box(&s), black_box(speed)).unwrap()));
    // A low speed puts a yield switch point inside the arc (two sub-arcs).
    let s_low = JournalState { x: 0.4 * c, y: -0.3 * c, vx: 0.2 * c * 20.0, vy: -0.1 * c * 20.0 };
    cr.bench_function("mr_force_jacobian_split_arc", |b| b.iter(|| black_box(&mr).force_jacobian(black_box(&s_low), black_box(20.0)).unwrap()));
}

criterion_group!(benches, bearings);
criterion_main!(benches);
