//! Fixed stepping workloads for instruction counts and bitwise fingerprints of their results:
//!
//! ```text
//! cargo build --release -p mrrotor-core --example step_workloads
//! valgrind --tool=callgrind target/release/examples/step_workloads table1 4000
//! ```
//!
//! Each workload prints an FNV-1a hash of the bits of every step's q and bearing forces and of
//! the final state (q, v, a): equal hashes before and after a change of the stepper's code mean
//! bitwise equal results. Workloads (`all` runs each with its default step count):
//!
//! * `table1`: the paper's Table 1 rotor (28 DOFs, four short bearings in one batch) at 500 rad/s
//!   from the static equilibrium, 256 steps per revolution;
//! * `table1_scalar`: the same with the bearings evaluated one by one through the bearing trait;
//! * `table1_alpha`: the same with the generalized-alpha scheme (rho_inf = 0.8);
//! * `table1_runup`: the same on a speed ramp 400 -> 600 rad/s (speed passes);
//! * `table1_tangent`: the same keeping the tangent of every step;
//! * `mr`: the paper's Table 2 rotor on two MR bearings at 1 A, 800 rpm, from rest;
//! * `scale772`: a uniform shaft of 192 elements (772 DOFs) on four short bearings, band
//!   operators; `scale772_dense`: the same on dense operators.

use mrrotor_core::fe::assemble::Assembled;
use mrrotor_core::integrate::newmark::{InitialState, NewmarkOptions};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::{LinearAlgebra, Stepper};
use mrrotor_core::reference::{equilibrium_start, table1_rotor, table2_rotor, uniform_shaft};

struct Fnv(u64);

impl Fnv {
    fn add(&mut self, v: &[f64]) {
        for x in v {
            for b in x.to_bits().to_le_bytes() {
                self.0 ^= u64::from(b);
                self.0 = self.0.wrapping_mul(0x100_0000_01b3);
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn run(
    label: &str,
    asm: &Assembled,
    opts: NewmarkOptions,
    profile: SpeedProfile,
    dt: f64,
    steps: usize,
    initial: &InitialState,
    tangent: bool,
) {
    let mut st = Stepper::new(asm, opts).expect("stepper");
    st.start(&profile, initial, dt).expect("start");
    st.track_tangents(tangent);
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let mut evals = 0;
    for _ in 0..steps {
        let info = st.step().expect("step");
        evals += info.evaluations;
        h.add(st.q());
        h.add(st.bearing_forces());
    }
    let s = st.state();
    let mut fin = Fnv(0xcbf2_9ce4_8422_2325);
    fin.add(&s.q);
    fin.add(&s.v);
    fin.add(&s.a);
    println!(
        "{label}: {steps} steps, {evals} evaluations, run hash {:016x}, final-state hash {:016x}, q0 = {:.17e}",
        h.0, fin.0, s.q[0]
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("all", String::as_str).to_string();
    let steps: Option<usize> = args.get(2).map(|s| s.parse().expect("number of steps"));
    let speed = 500.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 256.0;
    let all = which == "all";
    let pick = |name: &str| all || which == name;
    let n = |default: usize| steps.unwrap_or(default);
    let table1 = table1_rotor(2e-6);
    let eq1 = equilibrium_start(&table1, speed);
    let c = SpeedProfile::Constant(speed);
    let ramp = SpeedProfile::Ramp {
        start_speed: 400.0,
        end_speed: 600.0,
        start_time: 0.0,
        end_time: 0.2,
    };
    // the Table 1 workloads: name, options, speed profile, default steps, tangents kept
    let table1_cases = [
        ("table1", NewmarkOptions::default(), c.clone(), 4000, false),
        (
            "table1_scalar",
            NewmarkOptions {
                batch_bearings: false,
                ..Default::default()
            },
            c.clone(),
            4000,
            false,
        ),
        (
            "table1_alpha",
            NewmarkOptions {
                rho_inf: 0.8,
                ..Default::default()
            },
            c.clone(),
            4000,
            false,
        ),
        ("table1_runup", NewmarkOptions::default(), ramp, 4000, false),
        (
            "table1_tangent",
            NewmarkOptions::default(),
            c.clone(),
            1000,
            true,
        ),
    ];
    for (name, o, profile, k, tangent) in table1_cases {
        if pick(name) {
            run(name, &table1, o, profile, dt, n(k), &eq1, tangent);
        }
    }
    if pick("mr") {
        let asm = table2_rotor(1.0);
        let w = 800.0 * std::f64::consts::PI / 30.0;
        let dt = 2.0 * std::f64::consts::PI / w / 256.0;
        let o = NewmarkOptions::default();
        let p = SpeedProfile::Constant(w);
        run("mr", &asm, o, p, dt, n(2000), &InitialState::Rest, false);
    }
    if pick("scale772") || pick("scale772_dense") {
        let asm = uniform_shaft(192);
        let eq = equilibrium_start(&asm, speed);
        for (name, la) in [
            ("scale772", LinearAlgebra::Band),
            ("scale772_dense", LinearAlgebra::Dense),
        ] {
            if pick(name) {
                let o = NewmarkOptions {
                    linear_algebra: la,
                    ..Default::default()
                };
                let k = if la == LinearAlgebra::Band { 1000 } else { 100 };
                run(name, &asm, o, c.clone(), dt, n(k), &eq, false);
            }
        }
    }
}
