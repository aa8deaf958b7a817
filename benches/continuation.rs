//! Continuation on the paper's Table 1 rotor (28 DOFs, four short bearings, 2 um coupling
//! offset), 256 steps per revolution:
//!
//! * one corrector iteration of a forced orbit over the speed (the period map with its
//!   monodromy and the speed column, the bordered solve);
//! * one continuation step: predictor, corrector to convergence, tangent and multipliers;
//! * the whole branch over 100-1000 rad/s (printed once: points, special points, time).
//!
//! With `MRROTOR_CORRECTOR_ITERATIONS=k` it runs k corrector iterations after the branch and
//! exits (for instruction and cycle counts).

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use mrrotor_core::analysis::continuation::engine::Engine;
use mrrotor_core::analysis::continuation::{
    continuation, ContinuationOptions, Family, Kind, PeriodicProblem, Problem,
};

use mrrotor_core::reference::table1_rotor;

fn bench(c: &mut Criterion) {
    let asm = table1_rotor(2e-6);
    let family = Family::over_speed(&asm);
    let opts = ContinuationOptions {
        observe: vec![(asm.node_dof[4], asm.node_dof[4] + 1)],
        ..Default::default()
    };
    let t0 = Instant::now();
    let out = continuation(
        &family,
        Kind::Periodic,
        100.0,
        1000.0,
        None,
        &opts,
        &mut |_| true,
    )
    .expect("branch");
    let elapsed = t0.elapsed();
    let b = &out.branches[0];
    eprintln!(
        "Table 1 rotor, speed 100-1000 rad/s: {} points in {:.2} s ({:.1} ms per point), end: {}; special points {:?}",
        b.points.len(),
        elapsed.as_secs_f64(),
        1e3 * elapsed.as_secs_f64() / b.points.len() as f64,
        b.end,
        out.special_points.iter().map(|s| (s.kind.name(), s.parameter)).collect::<Vec<_>>()
    );
    // a point of the branch near 300 rad/s and its neighbour
    let k = b
        .points
        .iter()
        .position(|p| p.parameter > 300.0)
        .expect("a point above 300 rad/s");
    let nm = {
        let mut nm = opts.newmark.clone();
        nm.newton_rel_tol = nm
            .newton_rel_tol
            .min(opts.tol * std::f64::consts::PI / (10.0 * 256.0));
        nm
    };
    let mut pb = PeriodicProblem::new(
        &family,
        false,
        1,
        256,
        nm,
        100.0,
        f64::NAN,
        900.0,
        opts.min_steps_per_cycle,
    )
    .expect("problem");
    let p = &b.points[k];
    let mut eng = Engine::new(&mut pb, &opts, 100.0 / 900.0, 1000.0 / 900.0);
    let w = eng.scaled(&p.state, p.parameter);
    let lin = eng.linearize(&w).expect("linearization");
    let m = eng.problem.dim();
    let e: Vec<f64> = (0..=m).map(|i| f64::from(i == m)).collect();
    let t = eng.tangent(&lin, &e).expect("tangent");
    let ds = b.points[k + 1].step;
    let pred: Vec<f64> = w.iter().zip(&t).map(|(a, b)| a + ds * b).collect();
    let cv: f64 = t.iter().zip(&pred).map(|(a, b)| a * b).sum();
    // a fixed number of corrector iterations and no timing, for counting instructions and
    // cycles (`perf stat -e instructions:u,cycles:u`, `valgrind --tool=callgrind`) on a busy
    // machine
    if let Some(k) = std::env::var("MRROTOR_CORRECTOR_ITERATIONS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    {
        let t0 = Instant::now();
        for _ in 0..k {
            std::hint::black_box(eng.linearize(&pred).unwrap().r[0]);
        }
        eprintln!(
            "{k} corrector iterations in {:.3} s",
            t0.elapsed().as_secs_f64()
        );
        std::process::exit(0);
    }
    let mut group = c.benchmark_group("continuation");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(6));
    group.bench_function("table1_300rad_s/corrector_iteration_256", |bch| {
        bch.iter(|| std::hint::black_box(eng.linearize(&pred).unwrap().r[0]))
    });
    group.bench_function(
        "table1_300rad_s/continuation_point_with_multipliers_256",
        |bch| {
            bch.iter(|| {
                let s = eng.correct(pred.clone(), &t, cv, opts.tol).unwrap();
                let tan = eng.tangent(&s.lin, &t).unwrap();
                let spectrum = eng.problem.spectrum(&s.lin).unwrap();
                std::hint::black_box((tan[0], spectrum.unstable))
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
