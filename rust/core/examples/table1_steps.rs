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

use mrrotor_core::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use mrrotor_core::bearing::finite::{
    Cache, Cavitation, FiniteBearing, FiniteBearingSpec, TableChoice, TableSpec,
};
use mrrotor_core::fe::assemble::assemble;
use mrrotor_core::integrate::newmark::{InitialState, NewmarkOptions, RecordOptions};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::run;
use mrrotor_core::model::{
    BearingSpec, Element, Material, RigidCoupling, RotorSpec, Shaft, ShortBearingSpec,
};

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
    let steel = Material {
        density: 7800.0,
        youngs_modulus: 206.7e9,
        poisson_ratio: 0.3,
    };
    let shaft = |lengths: [f64; 3]| {
        let elements: Vec<Element> = lengths
            .iter()
            .map(|&length| Element {
                length,
                outer_diameter: 0.02,
                inner_diameter: 0.0,
                material: steel,
            })
            .collect();
        Shaft::from_elements(&elements)
    };
    let bearing = |node| {
        BearingSpec::Short(ShortBearingSpec {
            node,
            support: None,
            radius: 0.0115,
            length: 0.014,
            clearance: 0.00042,
            viscosity: 0.2,
        })
    };
    let spec = RotorSpec {
        shafts: vec![shaft([0.25, 0.25, 0.08]), shaft([0.08, 0.25, 0.25])],
        couplings: vec![RigidCoupling {
            mass: 0.3,
            polar_inertia: 9.4e-5,
            diametral_inertia: 5.7e-5,
            radial_offset: 2e-6,
            ..Default::default()
        }],
        disks: vec![],
        bearings: [0, 2, 5, 7].into_iter().map(bearing).collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        misalignment_model: Default::default(),
        ..Default::default()
    };
    let mut asm = assemble(&spec).expect("Table 1 rotor");
    if let Some(cav) = finite {
        for b in asm.bearings.iter_mut() {
            let mut f = FiniteBearingSpec::plain(b.node, 0.0115, 0.014, 0.00042, 0.2);
            f.cavitation = cav;
            f.table = TableChoice::Table(TableSpec::default());
            b.law = Box::new(FiniteBearing::with_cache(&f, &Cache::Default).unwrap());
        }
    }
    let speed = 500.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 256.0;
    let eq = static_equilibrium(&asm, speed, 0.0, None, &EquilibriumOptions::default())
        .expect("static equilibrium");
    let initial = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        v: vec![0.0; asm.n_dof],
        q: eq.q,
    };
    let opts = NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![0, 1]),
            decimation: 10,
            ..Default::default()
        },
        callback_every: 0,
        batch_bearings: batch,
        ..Default::default()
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
