//! Newmark-Newton throughput, steps per second:
//!
//! * the paper's Table 1 rotor (`python/mrrotor/model/examples/misaligned_rotor.toml` with a 2 um radial
//!   offset: 28 DOFs, four short bearings, coupling misalignment load) at 500 rad/s, started from
//!   the static equilibrium, through `integrate::run::simulator`; also through
//!   `integrate::run::simulate` recording node 0 every step (the path the Python binding takes);
//! * a hand-built 28-DOF rotor (7 nodes) with 4 cheap nonlinear test bearings, and without them.

use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_group, BenchmarkGroup, BenchmarkId, Criterion, Throughput};
use faer::Mat;
use mrrotor_core::bearing::{Bearing, ForceJacobian, JournalState};
use mrrotor_core::error::{Error, Result};
use mrrotor_core::fe::assemble::{Assembled, NonlinearBearing, Unbalance};
use mrrotor_core::integrate::newmark::{InitialState, NewmarkOptions, RecordOptions, Simulator};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::run;
use mrrotor_core::linalg::SparseMatrix;
use mrrotor_core::model::RotorSpec;

use mrrotor_core::reference::{equilibrium_start, sparse_recording, table1_rotor, table2_rotor};

/// Cubic-hardening spring-damper with cross-coupling (cheap: a few ns per evaluation).
#[derive(Debug)]
struct CubicLaw {
    k1: f64,
    k3: f64,
    kc: f64,
    cd: f64,
    clearance: f64,
}

impl Bearing for CubicLaw {
    fn clearance(&self) -> f64 {
        self.clearance
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        let r2 = s.x * s.x + s.y * s.y;
        if r2 >= self.clearance * self.clearance {
            return Err(Error::Contact {
                bearing: self.name(),
                eccentricity_ratio: r2.sqrt() / self.clearance,
            });
        }
        let ks = self.k1 + self.k3 * r2;
        Ok(ForceJacobian {
            force: [
                -ks * s.x - self.kc * s.y - self.cd * s.vx,
                -ks * s.y + self.kc * s.x - self.cd * s.vy,
            ],
            jac: [
                [
                    -ks - 2.0 * self.k3 * s.x * s.x,
                    -2.0 * self.k3 * s.x * s.y - self.kc,
                    -self.cd,
                    0.0,
                ],
                [
                    -2.0 * self.k3 * s.x * s.y + self.kc,
                    -ks - 2.0 * self.k3 * s.y * s.y,
                    0.0,
                    -self.cd,
                ],
            ],
        })
    }
    fn name(&self) -> String {
        "cubic bench bearing".into()
    }
}

/// Steel shaft of 6 Euler-Bernoulli elements (7 nodes, 28 DOFs), two disks, 4 nonlinear bearings
/// (two per shaft end region), gravity and an unbalance.
fn hand_built_rotor(n_bearings: usize) -> Assembled {
    let (n_el, l, d) = (6usize, 0.1f64, 0.03f64);
    let nn = n_el + 1;
    let n = 4 * nn;
    let (rho, e) = (7800.0, 2.1e11);
    let area = std::f64::consts::PI * d * d / 4.0;
    let inertia = std::f64::consts::PI * d.powi(4) / 64.0;
    let mut m = Mat::<f64>::zeros(n, n);
    let mut k = Mat::<f64>::zeros(n, n);
    let mut g = Mat::<f64>::zeros(n, n);
    let fk = e * inertia / l.powi(3);
    let fm = rho * area * l / 420.0;
    let ke = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    let me = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ];
    for el in 0..n_el {
        let (a, b) = (4 * el, 4 * (el + 1));
        let xz = [(a, 1.0), (a + 3, 1.0), (b, 1.0), (b + 3, 1.0)];
        let yz = [(a + 1, 1.0), (a + 2, -1.0), (b + 1, 1.0), (b + 2, -1.0)];
        for plane in [xz, yz] {
            for (i, &(di, si)) in plane.iter().enumerate() {
                for (j, &(dj, sj)) in plane.iter().enumerate() {
                    k[(di, dj)] += si * sj * fk * ke[i][j];
                    m[(di, dj)] += si * sj * fm * me[i][j];
                }
            }
        }
    }
    for (node, md, id, ip) in [(2usize, 4.0, 0.01, 0.02), (4, 6.0, 0.015, 0.03)] {
        let dn = 4 * node;
        m[(dn, dn)] += md;
        m[(dn + 1, dn + 1)] += md;
        m[(dn + 2, dn + 2)] += id;
        m[(dn + 3, dn + 3)] += id;
        g[(dn + 2, dn + 3)] += ip;
        g[(dn + 3, dn + 2)] -= ip;
    }
    let c = Mat::from_fn(n, n, |i, j| 1e-5 * k[(i, j)]);
    let gravity = (0..n)
        .map(|i| if i % 4 == 1 { -9.81 * m[(i, i)] } else { 0.0 })
        .collect();
    let nodes = [0usize, 1, 5, 6];
    let bearings = nodes[..n_bearings]
        .iter()
        .map(|&node| NonlinearBearing {
            node,
            dof_x: 4 * node,
            dof_y: 4 * node + 1,
            support: None,
            law: Box::new(CubicLaw {
                k1: 5e6,
                k3: 5e14,
                kc: 1e6,
                cd: 2e3,
                clearance: 1e-4,
            }),
        })
        .collect();
    Assembled {
        spec: RotorSpec::from_json(r#"{"shafts": [{"elements": [{"length": 0.1, "outer_diameter": 0.03, "material": {"density": 7800, "youngs_modulus": 2.1e11, "poisson_ratio": 0.3}}]}]}"#)
            .expect("spec"),
        n_dof: n,
        node_dof: (0..nn).map(|i| 4 * i).collect(),
        m: SparseMatrix::from_dense(&m),
        g: SparseMatrix::from_dense(&g),
        k: SparseMatrix::from_dense(&k),
        c: SparseMatrix::from_dense(&c),
        gravity,
        unbalances: vec![Unbalance { dof_x: 8, dof_y: 9, me: 1e-4, phase: 0.0 }],
        bearings,
        couplings: vec![],
    }
}

fn report(label: &str, asm: &Assembled, out: &mrrotor_core::integrate::newmark::Outcome) {
    let stats = &out.stats;
    let q = &out.response.final_state.q;
    eprintln!(
        "{label}: {} DOFs, {} nonlinear bearings, {:.3} bearing evaluations per step (max {}), {} speed passes; \
         final q[0] = {:.15e}, q[1] = {:.15e}",
        asm.n_dof,
        asm.bearings.len(),
        stats.newton_evaluations as f64 / stats.steps as f64,
        stats.max_evaluations,
        stats.speed_passes,
        q[0],
        q[1]
    );
}

/// The benchmark group of runs of `steps` steps (throughput in steps, 20 samples of 5 s).
fn steps_group(c: &mut Criterion, steps: usize) -> BenchmarkGroup<'_, WallTime> {
    let mut group = c.benchmark_group("newmark");
    group.throughput(Throughput::Elements(steps as u64));
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(5));
    group
}

/// A benchmarked run: `steps` steps of `dt` at the constant `speed` from `initial`.
struct Workload {
    speed: f64,
    dt: f64,
    steps: usize,
    initial: InitialState,
}

impl Workload {
    /// `steps` steps of 256 a revolution at `speed` from the static equilibrium of `asm` there.
    fn from_equilibrium(asm: &Assembled, speed: f64, steps: usize) -> Self {
        Workload {
            speed,
            dt: 2.0 * std::f64::consts::PI / speed / 256.0,
            steps,
            initial: equilibrium_start(asm, speed),
        }
    }
}

/// Benchmark the workload `w` on `sim`. The simulator is built once (factorization excluded);
/// every iteration restarts from the workload's initial state.
fn bench_simulator(
    c: &mut Criterion,
    label: &str,
    asm: &Assembled,
    mut sim: Simulator<'_>,
    w: &Workload,
) {
    let Workload {
        speed,
        dt,
        steps,
        ref initial,
    } = *w;
    let profile = SpeedProfile::Constant(speed);
    let t_end = steps as f64 * dt;
    // warm-up run: factorization and a report of the Newton effort
    let out = sim.run(&profile, t_end, dt, initial);
    assert!(out.error.is_none(), "{:?}", out.error);
    report(label, asm, &out);
    let mut group = steps_group(c, steps);
    group.bench_with_input(BenchmarkId::new(label, steps), &steps, |b, _| {
        b.iter(|| {
            let out = sim.run(&profile, t_end, dt, initial);
            std::hint::black_box(out.response.q.len())
        })
    });
    group.finish();
}

/// Benchmark `steps` Newmark steps of `asm` at a constant speed from rest.
pub fn bench_rotor(
    c: &mut Criterion,
    label: &str,
    asm: &Assembled,
    speed: f64,
    dt: f64,
    steps: usize,
) {
    let sim = Simulator::new(asm, sparse_recording()).expect("simulator");
    let w = Workload {
        speed,
        dt,
        steps,
        initial: InitialState::Rest,
    };
    bench_simulator(c, label, asm, sim, &w);
}

fn table1(c: &mut Criterion) {
    let asm = table1_rotor(2e-6);
    let w = Workload::from_equilibrium(&asm, 500.0, 20_000);
    let sim = run::simulator(&asm, sparse_recording()).expect("simulator");
    bench_simulator(c, "table1_500rad_s", &asm, sim, &w);
    // the same with the bearings evaluated one by one through the trait
    let sim = run::simulator(
        &asm,
        NewmarkOptions {
            batch_bearings: false,
            ..sparse_recording()
        },
    )
    .expect("simulator");
    bench_simulator(c, "table1_500rad_s_scalar_bearings", &asm, sim, &w);

    // The full one-call path: simulator built per call, node 0 (x, y) recorded every step, the
    // default progress callback interval.
    let Workload {
        speed,
        dt,
        steps,
        ref initial,
    } = w;
    let profile = SpeedProfile::Constant(speed);
    let t_end = steps as f64 * dt;
    let opts = NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![asm.dof(0, 0), asm.dof(0, 1)]),
            decimation: 1,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut group = steps_group(c, steps);
    group.bench_with_input(
        BenchmarkId::new("table1_simulate_record_node0", steps),
        &steps,
        |b, _| {
            b.iter(|| {
                let out = run::simulate(
                    &asm,
                    &profile,
                    t_end,
                    dt,
                    initial,
                    opts.clone(),
                    &mut |_| true,
                );
                assert!(out.error.is_none());
                std::hint::black_box(out.response.q.len())
            })
        },
    );
    group.finish();
}

fn table2(c: &mut Criterion) {
    let asm = table2_rotor(1.0);
    let w = Workload::from_equilibrium(&asm, 800.0 * std::f64::consts::PI / 30.0, 20_000);
    let sim = run::simulator(&asm, sparse_recording()).expect("simulator");
    bench_simulator(c, "table2_mr_1A_800rpm", &asm, sim, &w);
}

fn hand_built(c: &mut Criterion) {
    let steps = 20_000;
    let dt = 1e-5;
    let rotor = hand_built_rotor(4);
    bench_rotor(c, "28dof_4_bearings", &rotor, 500.0, dt, steps);
    let linear = hand_built_rotor(0);
    // without nonlinear bearings the shaft is free: add linear supports to the ends
    let mut linear = linear;
    for dof in [0, 1, 24, 25] {
        linear.k[(dof, dof)] += 5e6;
    }
    bench_rotor(c, "28dof_linear", &linear, 500.0, dt, steps);
}

criterion_group!(benches, table1, table2, hand_built);

/// `MRROTOR_PROFILE_RUN=table1|table2 [MRROTOR_PROFILE_STEPS=n] [MRROTOR_PROFILE_SCALAR=1]`: run
/// the rotor's loop once from its equilibrium (`steps` steps, after a warm-up run of 256 steps
/// that builds the factorization; `SCALAR`: bearings one by one, `batch_bearings: false`) and
/// exit, for `valgrind --tool=callgrind --toggle-collect=*profiled_run*` instruction counts;
/// otherwise the criterion benches.
fn main() {
    if let Ok(which) = std::env::var("MRROTOR_PROFILE_RUN") {
        let steps: usize = std::env::var("MRROTOR_PROFILE_STEPS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20_000);
        let (asm, speed) = match which.as_str() {
            "table1" => (table1_rotor(2e-6), 500.0),
            "table2" => (table2_rotor(1.0), 800.0 * std::f64::consts::PI / 30.0),
            other => panic!("MRROTOR_PROFILE_RUN={other}: use table1 or table2"),
        };
        let Workload { dt, initial, .. } = Workload::from_equilibrium(&asm, speed, steps);
        let scalar = std::env::var("MRROTOR_PROFILE_SCALAR").is_ok_and(|v| v == "1");
        let mut sim = run::simulator(
            &asm,
            NewmarkOptions {
                batch_bearings: !scalar,
                ..sparse_recording()
            },
        )
        .expect("simulator");
        let profile = SpeedProfile::Constant(speed);
        let warm = sim.run(&profile, 256.0 * dt, dt, &initial);
        assert!(warm.error.is_none(), "{:?}", warm.error);
        let t0 = std::time::Instant::now();
        let out = profiled_run(&mut sim, &profile, steps as f64 * dt, dt, &initial);
        let secs = t0.elapsed().as_secs_f64();
        assert!(out.error.is_none(), "{:?}", out.error);
        report(&which, &asm, &out);
        eprintln!(
            "{which}: {steps} steps in {secs:.3} s, {:.0} steps/s",
            steps as f64 / secs
        );
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

/// The measured run, a separate symbol for callgrind's `--toggle-collect=*profiled_run*`.
#[inline(never)]
fn profiled_run(
    sim: &mut Simulator<'_>,
    profile: &SpeedProfile,
    t_end: f64,
    dt: f64,
    initial: &InitialState,
) -> mrrotor_core::integrate::newmark::Outcome {
    sim.run(profile, t_end, dt, initial)
}
