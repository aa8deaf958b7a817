//! Finite-length bearing: force + Jacobian by a direct solve of the 72 x 24 grid (Gumbel and
//! Reynolds cavitation, MR film) and by the force table, for the paper's Table 1 bearing at
//! eps ~ 0.5 with nonzero velocities; and Newmark steps of the paper's Table 1 rotor on four
//! short bearings against the same rotor on four finite bearings with the force table.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mrrotor_core::bearing::finite::{
    Cache, Cavitation, FiniteBearing, FiniteBearingSpec, FiniteMrSpec, TableChoice, TableSpec,
};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::run;
use std::hint::black_box;

use mrrotor_core::reference::{
    equilibrium_start, journal_state, sparse_recording, table1_rotor_on,
};

mod common;
use common::bench_law;
use std::time::Duration;

fn finite(cr: &mut Criterion) {
    let speed = 500.0;
    let c = 0.42e-3;
    let s = journal_state(c, speed);
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut spec = FiniteBearingSpec::plain(0, 11.5e-3, 14e-3, c, 0.2);
        spec.cavitation = cav;
        let direct = FiniteBearing::direct(&spec).unwrap();
        let name = format!("finite_direct_72x24_{cav:?}").to_lowercase();
        bench_law(cr, &name, &direct, &s, speed);
        spec.table = TableChoice::Table(TableSpec::default());
        let tab = FiniteBearing::with_cache(&spec, &Cache::Default).unwrap();
        let name = format!("finite_table_{cav:?}").to_lowercase();
        bench_law(cr, &name, &tab, &s, speed);
    }
    let mut mr = FiniteBearingSpec::plain(0, 33.35e-3, 0.1, 10e-6, 0.09);
    mr.cavitation = Cavitation::Gumbel;
    mr.mr = Some(FiniteMrSpec::quadratic(
        1.0,
        570.0,
        20.0,
        1e-10,
        5.0 * 4e-7 * std::f64::consts::PI,
    ));
    let b = FiniteBearing::direct(&mr).unwrap();
    let s = journal_state(10e-6, speed);
    bench_law(cr, "finite_direct_72x24_mr_gumbel", &b, &s, speed);
}

fn newmark(cr: &mut Criterion) {
    let steps = 20_000;
    let speed = 500.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 256.0;
    let mut group = cr.benchmark_group("finite_newmark");
    group.throughput(Throughput::Elements(steps as u64));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    for (label, finite) in [
        ("table1_short", None),
        ("table1_finite_table_gumbel", Some(Cavitation::Gumbel)),
        ("table1_finite_table_reynolds", Some(Cavitation::Reynolds)),
    ] {
        let asm = table1_rotor_on(finite);
        let initial = equilibrium_start(&asm, speed);
        let mut sim = run::simulator(&asm, sparse_recording()).expect("simulator");
        let profile = SpeedProfile::Constant(speed);
        let t_end = steps as f64 * dt;
        let out = sim.run(&profile, t_end, dt, &initial);
        assert!(out.error.is_none(), "{label}: {:?}", out.error);
        let st = &out.stats;
        eprintln!(
            "{label}: {:.2} bearing-set evaluations and {:.3} factorizations per step, {} substeps",
            st.newton_evaluations as f64 / st.steps as f64,
            st.factorizations as f64 / st.steps as f64,
            st.substeps
        );
        group.bench_with_input(BenchmarkId::new(label, steps), &steps, |b, _| {
            b.iter(|| black_box(sim.run(&profile, t_end, dt, &initial).response.q.len()))
        });
    }
    group.finish();
}

criterion_group!(benches, finite, newmark);
criterion_main!(benches);
