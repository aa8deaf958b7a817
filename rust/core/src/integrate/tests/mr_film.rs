//! The paper's Table 2 rotor on MR bearings through the whole integrator: the lane kernel of the
//! MR film against the scalar node loop it replaces, over ten revolutions.

use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::bearing::mr::SCALAR_NODES;
use crate::fe::assemble::{assemble, Assembled};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run;
use crate::integrate::{InitialState, NewmarkOptions};
use crate::model::{
    BearingSpec, Disk, Element, Material, MrBearingSpec, RotorSpec, Shaft, YieldLawKind,
};

/// The Table 2 rotor (as `python/mrrotor/model/examples/mr_rotor.toml` and benches/rotors.rs).
fn table2_rotor(current: f64) -> Assembled {
    let steel = Material {
        density: 7800.0,
        youngs_modulus: 206.7e9,
        poisson_ratio: 0.3,
    };
    let element = Element {
        length: 0.04,
        outer_diameter: 0.0635,
        inner_diameter: 0.0,
        material: steel,
    };
    let bearing = |node| {
        BearingSpec::Mr(MrBearingSpec {
            node,
            support: None,
            radius: 0.03335,
            length: 0.1,
            clearance: 1e-5,
            viscosity: 0.09,
            current,
            turns: 570.0,
            plastic_viscosity_ratio: 20.0,
            yield_law: YieldLawKind::Quadratic,
            yield_coefficient: 1e-10,
            yield_exponent: 2.0,
            yield_saturation: None,
            permeability: 0.0,
            mmf: Default::default(),
            circuit: None,
        })
    };
    let spec = RotorSpec {
        shafts: vec![Shaft::from_elements(&[element; 5])],
        couplings: vec![],
        disks: vec![Disk {
            node: 5,
            mass: 98.0,
            polar_inertia: 1.96,
            diametral_inertia: 1.0617,
            unbalance: 0.005,
            unbalance_phase: 0.0,
        }],
        bearings: [0, 4].into_iter().map(bearing).collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        misalignment_model: Default::default(),
        ..Default::default()
    };
    assemble(&spec).unwrap()
}

#[test]
fn table2_run_with_the_lane_kernel_is_the_scalar_run() {
    let speed = 800.0 * std::f64::consts::PI / 30.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 256.0;
    for current in [1.0, 0.3] {
        let asm = table2_rotor(current);
        let eq =
            static_equilibrium(&asm, speed, 0.0, None, &EquilibriumOptions::default()).unwrap();
        let initial = InitialState::Given {
            time: 0.0,
            phi: 0.0,
            v: vec![0.0; asm.n_dof],
            q: eq.q,
        };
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
