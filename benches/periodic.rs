//! Periodic orbits by shooting on the paper's Table 1 rotor (28 DOFs, four short bearings, 2 um
//! coupling offset) at 300 rad/s (a stable period-1 orbit; 500 rad/s is above its whirl
//! threshold), 256 steps per revolution:
//!
//! * one period of the integrator (the trajectory of a shooting residual);
//! * one period with the monodromy matrix (the trajectory and its tangent, 56 columns);
//! * one Newton iteration of shooting: the monodromy, the solve and the line search's trajectory;
//! * a converged orbit with its Floquet multipliers, from the static equilibrium.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use faer::linalg::solvers::Solve;
use faer::Mat;
use mrrotor_core::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use mrrotor_core::analysis::periodic::{periodic_orbit, Period, PeriodMap, ShootingOptions};
use mrrotor_core::integrate::NewmarkOptions;

use mrrotor_core::reference::table1_rotor;

fn shooting(c: &mut Criterion) {
    let asm = table1_rotor(2e-6);
    let (w, steps) = (300.0, 256);
    let period = std::f64::consts::TAU / w;
    let n = asm.n_dof;
    let eq = static_equilibrium(&asm, w, 0.0, None, &EquilibriumOptions::default())
        .expect("equilibrium");
    let mut guess = eq.q.clone();
    guess.resize(2 * n, 0.0);
    let opts = ShootingOptions {
        steps_per_period: steps,
        ..Default::default()
    };
    let forced = Period::Forced { revolutions: 1 };
    let orbit = periodic_orbit(&asm, w, &forced, &guess, &opts).expect("orbit");
    eprintln!(
        "Table 1 rotor at {w} rad/s: orbit in {} Newton updates ({} monodromies, {} trajectories), residual {:.1e}; \
         critical multiplier {:?}, stable {}",
        orbit.iterations, orbit.monodromies, orbit.trajectories, orbit.residual, orbit.floquet.critical, orbit.floquet.stable
    );
    // the integrator options periodic_orbit uses (its Newton tolerance tightened to the shooting's)
    let newmark = NewmarkOptions {
        newton_rel_tol: 1e-10f64.min(opts.tol * std::f64::consts::PI / (10.0 * steps as f64)),
        ..Default::default()
    };
    let mut map = PeriodMap::new(&asm, w, steps, newmark).expect("map");
    let x = orbit.x0.clone();
    let mut group = c.benchmark_group("periodic");
    group.sample_size(30);
    group.measurement_time(Duration::from_secs(6));
    group.bench_function("table1_300rad_s/trajectory_256", |b| {
        b.iter(|| std::hint::black_box(map.eval(&x, period).unwrap()))
    });
    group.bench_function("table1_300rad_s/monodromy_256", |b| {
        b.iter(|| std::hint::black_box(map.eval_tangent(&x, period, &[]).unwrap()))
    });
    // a Newton iteration near (not at) the orbit
    let mut near = x.clone();
    near[1] += 1e-8;
    group.bench_function("table1_300rad_s/newton_iteration_256", |b| {
        b.iter(|| {
            let t = map.eval_tangent(&near, period, &[]).unwrap();
            let a = Mat::from_fn(2 * n, 2 * n, |i, j| t.monodromy[(i, j)] - f64::from(i == j));
            let dx = a
                .partial_piv_lu()
                .solve(&Mat::from_fn(2 * n, 1, |i, _| near[i] - t.x_end[i]));
            let trial: Vec<f64> = (0..2 * n).map(|i| near[i] + dx[(i, 0)]).collect();
            std::hint::black_box(map.eval(&trial, period).unwrap())
        })
    });
    group.bench_function(
        "table1_300rad_s/orbit_with_multipliers_from_equilibrium",
        |b| {
            b.iter(|| {
                std::hint::black_box(
                    periodic_orbit(&asm, w, &forced, &guess, &opts)
                        .unwrap()
                        .floquet
                        .stable,
                )
            })
        },
    );
    group.finish();
}

criterion_group!(benches, shooting);
criterion_main!(benches);
