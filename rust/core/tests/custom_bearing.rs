//! A bearing kind defined outside the core: a linear spring-damper with its own law (the
//! `Bearing` trait) and its own batch (the `BearingBatch` trait), registered with the stepper
//! through its public API. The transient it gives equals, to the rounding of the Newton
//! iteration, that of the same stiffness and damping as a built-in linear bearing (assembled into
//! the linear part); the batch gives the same bits as the law evaluated one by one.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use mrrotor_core::bearing::batch::BearingBatch;
use mrrotor_core::bearing::{Bearing, ForceJacobian, JournalState};
use mrrotor_core::error::Result;
use mrrotor_core::fe::assemble::{assemble, Assembled, NonlinearBearing};
use mrrotor_core::integrate::newmark::{InitialState, NewmarkOptions};
use mrrotor_core::integrate::profile::SpeedProfile;
use mrrotor_core::integrate::Stepper;
use mrrotor_core::model::{BearingSpec, Disk, LinearBearing, RotorSpec, Shaft};
use mrrotor_core::reference::steel_element;

const K: f64 = 2.0e6;
const C: f64 = 400.0;

/// F = -k q - c q' in x and y, no clearance.
#[derive(Debug)]
struct SpringDamper {
    k: f64,
    c: f64,
}

fn spring_damper(k: f64, c: f64, s: &JournalState) -> ForceJacobian {
    ForceJacobian {
        force: [-k * s.x - c * s.vx, -k * s.y - c * s.vy],
        jac: [[-k, 0.0, -c, 0.0], [0.0, -k, 0.0, -c]],
    }
}

impl Bearing for SpringDamper {
    fn clearance(&self) -> f64 {
        f64::INFINITY
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        Ok(spring_damper(self.k, self.c, s))
    }
    fn name(&self) -> String {
        "test spring-damper".into()
    }
}

/// All spring-dampers of a model at once; counts its evaluations.
#[derive(Debug)]
struct SpringDamperBatch {
    members: Vec<usize>,
    coefficients: Vec<(f64, f64)>,
    calls: Arc<AtomicUsize>,
}

impl BearingBatch for SpringDamperBatch {
    fn members(&self) -> &[usize] {
        &self.members
    }
    fn eval(
        &self,
        states: &[JournalState],
        _speed: f64,
        _currents: &[f64],
        out: &mut [ForceJacobian],
    ) -> u64 {
        self.calls.fetch_add(1, Ordering::Relaxed);
        for ((o, s), &(k, c)) in out.iter_mut().zip(states).zip(&self.coefficients) {
            *o = spring_damper(k, c, s);
        }
        0
    }
}

/// A steel shaft of 4 elements with a disk (unbalanced) at node 2 and a bearing at each end:
/// built-in linear bearings, or none (the test adds its own).
fn rotor(builtin: bool) -> Assembled {
    let element = steel_element(0.2, 0.03);
    let bearings = if builtin {
        [0, 4]
            .into_iter()
            .map(|node| {
                BearingSpec::Linear(LinearBearing {
                    node,
                    kxx: K,
                    kyy: K,
                    cxx: C,
                    cyy: C,
                    ..Default::default()
                })
            })
            .collect()
    } else {
        vec![]
    };
    let spec = RotorSpec {
        shafts: vec![Shaft::from_elements(&[element; 4])],
        disks: vec![Disk {
            node: 2,
            mass: 5.0,
            polar_inertia: 0.02,
            diametral_inertia: 0.01,
            unbalance: 2e-5,
            unbalance_phase: 0.0,
        }],
        bearings,
        damping_beta: 1e-5,
        gravity: 9.81,
        ..Default::default()
    };
    let mut asm = assemble(&spec).expect("rotor");
    if !builtin {
        for node in [0, 4] {
            asm.bearings.push(NonlinearBearing {
                node,
                dof_x: asm.dof(node, 0),
                dof_y: asm.dof(node, 1),
                support: None,
                law: Box::new(SpringDamper { k: K, c: C }),
            });
        }
    }
    asm
}

/// q at every step of 400 steps at 300 rad/s from rest.
fn transient(st: &mut Stepper<'_>) -> Vec<Vec<f64>> {
    let speed = 300.0;
    let dt = 2.0 * std::f64::consts::PI / speed / 128.0;
    st.start(&SpeedProfile::Constant(speed), &InitialState::Rest, dt)
        .expect("start");
    (0..400)
        .map(|_| {
            st.step().expect("step");
            st.q().to_vec()
        })
        .collect()
}

#[test]
fn a_bearing_kind_defined_outside_the_core_runs_through_its_own_batch() {
    let reference = rotor(true);
    assert!(reference.bearings.is_empty());
    let mut st = Stepper::new(&reference, NewmarkOptions::default()).unwrap();
    let linear = transient(&mut st);

    let custom = rotor(false);
    let calls = Arc::new(AtomicUsize::new(0));
    let batch = SpringDamperBatch {
        members: vec![0, 1],
        coefficients: vec![(K, C); 2],
        calls: calls.clone(),
    };
    let mut st = Stepper::new(&custom, NewmarkOptions::default())
        .unwrap()
        .with_bearing_batch(Box::new(batch))
        .unwrap();
    let batched = transient(&mut st);
    let mut scalar_st = Stepper::new(&custom, NewmarkOptions::default()).unwrap();
    let scalar = transient(&mut scalar_st);
    // every evaluation of the bearings went through the batch
    let evaluations = st.stats().newton_evaluations;
    assert!(evaluations >= 400);
    assert_eq!(calls.load(Ordering::Relaxed), evaluations);

    // the batch is the law evaluated together: the same bits
    assert_eq!(batched, scalar);
    // the built-in linear bearing: the same to the rounding of the Newton iteration
    let peak = linear.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 1e-7, "the unbalance moves the rotor ({peak:e} m)");
    for (a, b) in linear.iter().zip(&batched) {
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - y).abs() <= 1e-9 * peak,
                "{x:e} vs {y:e} (peak {peak:e})"
            );
        }
    }
}

#[test]
fn a_batch_is_checked_against_the_model() {
    let custom = rotor(false);
    let batch = |members: Vec<usize>| {
        Box::new(SpringDamperBatch {
            coefficients: vec![(K, C); members.len()],
            members,
            calls: Arc::default(),
        })
    };
    let st = || Stepper::new(&custom, NewmarkOptions::default()).unwrap();
    assert!(st().with_bearing_batch(batch(vec![])).is_err());
    assert!(st().with_bearing_batch(batch(vec![2])).is_err());
    assert!(st().with_bearing_batch(batch(vec![0, 0])).is_err());
    let twice = st().with_bearing_batch(batch(vec![0])).unwrap();
    assert!(twice.with_bearing_batch(batch(vec![0, 1])).is_err());
}
