//! Cost against model size: a uniform shaft on four short bearings (`reference::uniform_shaft`),
//! 28 to 772 DOFs, at 500 rad/s and 256 steps per revolution from the static equilibrium, on
//! dense and on band operators; and a 2,000-element shaft (8,004 DOFs): assembly, static
//! equilibrium and 100,000 steps recording one node (peak memory from /proc).
//!
//! `cargo bench -p mrrotor-core --bench scale` prints the tables (one run: compare ratios) and
//! then runs the criterion group; `-- --table` prints the tables only.

use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput};
use mrrotor_core::fe::assemble::Assembled;
use mrrotor_core::integrate::newmark::{InitialState, NewmarkOptions, RecordOptions, Simulator};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::LinearAlgebra;

use mrrotor_core::reference::{equilibrium_start, uniform_shaft};

const SPEED: f64 = 500.0;
const ELEMENTS: [usize; 6] = [6, 12, 24, 48, 96, 192];

fn dt() -> f64 {
    2.0 * std::f64::consts::PI / SPEED / 256.0
}

fn opts(la: LinearAlgebra, record: Vec<usize>) -> NewmarkOptions {
    NewmarkOptions {
        linear_algebra: la,
        record: RecordOptions {
            dofs: Some(record),
            decimation: 1,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Steps per second of `steps` steps (best of 3 runs; factorization excluded).
fn rate(asm: &Assembled, la: LinearAlgebra, steps: usize, initial: &InitialState) -> f64 {
    let mut sim = Simulator::new(asm, opts(la, vec![0, 1])).expect("simulator");
    let profile = SpeedProfile::Constant(SPEED);
    let t_end = steps as f64 * dt();
    let out = sim.run(&profile, t_end, dt(), initial);
    assert!(out.error.is_none(), "{:?}", out.error);
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t0 = Instant::now();
        let out = sim.run(&profile, t_end, dt(), initial);
        best = best.min(t0.elapsed().as_secs_f64());
        assert!(out.error.is_none());
    }
    steps as f64 / best
}

fn peak_rss_mb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn size_table() {
    println!("size sweep: uniform shaft on 4 short bearings, {SPEED} rad/s, 256 steps/rev (steps/s, best of 3)");
    println!(
        "{:>6} {:>12} {:>12} {:>8}",
        "DOF", "dense", "band", "band/dense"
    );
    let mut pts = Vec::new();
    for &ne in &ELEMENTS {
        let asm = uniform_shaft(ne);
        let initial = equilibrium_start(&asm, SPEED);
        let steps = (4_000_000 / asm.n_dof).clamp(5_000, 100_000);
        let dense = rate(&asm, LinearAlgebra::Dense, steps, &initial);
        let band = rate(&asm, LinearAlgebra::Band, steps, &initial);
        println!(
            "{:>6} {:>12.0} {:>12.0} {:>8.2}",
            asm.n_dof,
            dense,
            band,
            band / dense
        );
        pts.push((asm.n_dof as f64, band));
    }
    // least-squares slope of log(cost) against log(n)
    let m = pts.len() as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (n, r)| (a + n.ln(), b - r.ln()));
    let (mx, my) = (sx / m, sy / m);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (n, r)| {
        (
            a + (n.ln() - mx) * (-r.ln() - my),
            b + (n.ln() - mx).powi(2),
        )
    });
    println!(
        "fitted cost exponent of the band path over 28-772 DOFs: {:.2}",
        num / den
    );
}

fn large_model() {
    let t0 = Instant::now();
    let asm = uniform_shaft(2000);
    let t_asm = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let initial = equilibrium_start(&asm, SPEED);
    let t_eq = t0.elapsed().as_secs_f64();
    let steps = 100_000;
    let node = asm.n_nodes() / 2;
    let t0 = Instant::now();
    let mut sim = Simulator::new(
        &asm,
        opts(
            LinearAlgebra::Auto,
            vec![asm.dof(node, 0), asm.dof(node, 1)],
        ),
    )
    .expect("simulator");
    let out = sim.run(
        &SpeedProfile::Constant(SPEED),
        steps as f64 * dt(),
        dt(),
        &initial,
    );
    let t_run = t0.elapsed().as_secs_f64();
    assert!(out.error.is_none(), "{:?}", out.error);
    println!(
        "2,000-element shaft ({} DOFs): assembly {:.3} s, static equilibrium {:.3} s, {} steps recording one node {:.2} s ({:.0} steps/s), peak memory {:.0} MB",
        asm.n_dof,
        t_asm,
        t_eq,
        steps,
        t_run,
        steps as f64 / t_run,
        peak_rss_mb()
    );
}

fn criterion_sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("scale");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    for &ne in &[6usize, 48, 192] {
        let asm = uniform_shaft(ne);
        let initial = equilibrium_start(&asm, SPEED);
        let steps = 5_000;
        group.throughput(Throughput::Elements(steps as u64));
        for (name, la) in [
            ("dense", LinearAlgebra::Dense),
            ("band", LinearAlgebra::Band),
        ] {
            let mut sim = Simulator::new(&asm, opts(la, vec![0, 1])).expect("simulator");
            let profile = SpeedProfile::Constant(SPEED);
            group.bench_with_input(BenchmarkId::new(name, asm.n_dof), &steps, |b, &s| {
                b.iter(|| {
                    std::hint::black_box(
                        sim.run(&profile, s as f64 * dt(), dt(), &initial)
                            .response
                            .q
                            .len(),
                    )
                })
            });
        }
    }
    group.finish();
}

fn main() {
    let table_only = std::env::args().any(|a| a == "--table");
    let large = std::env::args().any(|a| a == "--large");
    if large {
        large_model();
        return;
    }
    if let Some(i) = std::env::args().position(|a| a == "--profile") {
        // one size on the band path only (for a profiler)
        let ne: usize = std::env::args()
            .nth(i + 1)
            .and_then(|v| v.parse().ok())
            .unwrap_or(192);
        let asm = uniform_shaft(ne);
        let initial = equilibrium_start(&asm, SPEED);
        println!(
            "{} DOFs, band: {:.0} steps/s",
            asm.n_dof,
            rate(&asm, LinearAlgebra::Band, 50_000, &initial)
        );
        return;
    }
    size_table();
    if table_only {
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    criterion_sweep(&mut c);
    c.final_summary();
}
