//! The paper's Table 2 rotor on MR bearings through the whole integrator: the lane kernel of the
//! MR film against the scalar node loop it replaces, over ten revolutions.

use crate::bearing::mr::SCALAR_NODES;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run;
use crate::integrate::NewmarkOptions;
use crate::reference::{equilibrium_start, table2_rotor};

#[test]
fn table2_run_with_the_lane_kernel_is_the_scalar_run() {
    let speed = 800.0 * std::f64::consts::PI / 30.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 256.0;
    for current in [1.0, 0.3] {
        let asm = table2_rotor(current);
        let initial = equilibrium_start(&asm, speed);
        let run_with = |scalar: bool| {
            SCALAR_NODES.with(|c| c.set(scalar));
            let mut sim = run::simulator(&asm, NewmarkOptions::default()).unwrap();
            let out = sim.run(&SpeedProfile::Constant(speed), 2560.0 * dt, dt, &initial);
            SCALAR_NODES.with(|c| c.set(false));
            out.into_result().unwrap()
        };
        let (new, old) = (run_with(false), run_with(true));
        assert_eq!(new.q.len(), old.q.len());
        let scale = old.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = new
            .q
            .iter()
            .zip(&old.q)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!("Table 2 rotor at {current} A, 2560 steps: lane kernel vs scalar nodes, max |dq| / max |q| = {:.1e}", diff / scale);
        assert!(diff < 1e-12 * scale, "{:e}", diff / scale);
        // the two runs are different computations (the switch reaches the bearings)
        assert!(diff > 0.0);
    }
}
