//! Newmark steps of the paper's Table 1 rotor (as benches/finite.rs) on four short bearings or
//! on four finite bearings through the force table, for instruction counts:
//!
//! ```text
//! cargo build --release -p mrrotor-core --example table1_steps
//! valgrind --tool=callgrind target/release/examples/table1_steps gumbel 20000
//! ```
//!
//! The instructions of one step are the difference of two runs of different lengths over the
//! difference of their step counts (the set-up, table load included, cancels).
//! Arguments: `short`, `gumbel` or `reynolds`; the number of steps; `scalar` to evaluate the
//! bearings one by one through the bearing trait.

use mrrotor_core::bearing::finite::Cavitation;
use mrrotor_core::integrate::newmark::NewmarkOptions;
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::run;
use mrrotor_core::reference::{equilibrium_start, sparse_recording, table1_rotor_on};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map_or("gumbel", String::as_str);
    let steps: usize = args
        .get(2)
        .map_or(20_000, |s| s.parse().expect("number of steps"));
    let batch = args.get(3).map(String::as_str) != Some("scalar");
    let finite = match kind {
        "short" => None,
        "gumbel" => Some(Cavitation::Gumbel),
        "reynolds" => Some(Cavitation::Reynolds),
        _ => panic!("short, gumbel or reynolds"),
    };
    let asm = table1_rotor_on(finite);
    let speed = 500.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 256.0;
    let initial = equilibrium_start(&asm, speed);
    let opts = NewmarkOptions {
        batch_bearings: batch,
        ..sparse_recording()
    };
    let mut sim = run::simulator(&asm, opts).expect("simulator");
    let out = sim.run(
        &SpeedProfile::Constant(speed),
        steps as f64 * dt,
        dt,
        &initial,
    );
    assert!(out.error.is_none(), "{kind}: {:?}", out.error);
    let st = &out.stats;
    let q = &out.response.q;
    println!(
        "{kind}: {} steps, {:.3} bearing-set evaluations per step, last recorded q0 = {:.17e}",
        st.steps,
        st.newton_evaluations as f64 / st.steps as f64,
        q.last().copied().unwrap_or(f64::NAN)
    );
}
