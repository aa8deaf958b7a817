//! The rotors of the benches and of the core's examples (`rust/core/examples` include this file
//! with `#[path]`): the paper's Table 1 and Table 2 rotors as in the example files, a uniform
//! shaft of any size, and the states and options the benches share.

use std::hint::black_box;

use criterion::Criterion;
use mrrotor_core::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use mrrotor_core::bearing::finite::{
    Cache, Cavitation, FiniteBearing, FiniteBearingSpec, TableChoice, TableSpec,
};
use mrrotor_core::bearing::{Bearing, JournalState};
use mrrotor_core::fe::assemble::{assemble, Assembled};
use mrrotor_core::integrate::newmark::{InitialState, NewmarkOptions, RecordOptions};
use mrrotor_core::model::{
    BearingSpec, Disk, Element, Material, MrBearingSpec, RigidCoupling, RotorSpec, Shaft,
    ShortBearingSpec, YieldLawKind,
};

/// The steel of the paper's rotors.
const STEEL: Material = Material {
    density: 7800.0,
    youngs_modulus: 206.7e9,
    poisson_ratio: 0.3,
};

/// A solid steel element.
fn element(length: f64, outer_diameter: f64) -> Element {
    Element {
        length,
        outer_diameter,
        inner_diameter: 0.0,
        material: STEEL,
    }
}

/// The paper's Table 1 rotor: two steel shafts of 3 elements joined by a rigid coupling with a
/// radial offset, on four short bearings (as `python/mrrotor/model/examples/misaligned_rotor.toml`).
#[allow(dead_code)]
pub fn table1_rotor(radial_offset: f64) -> Assembled {
    let shaft = |lengths: [f64; 3]| Shaft::from_elements(&lengths.map(|l| element(l, 0.02)));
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
            radial_offset,
            ..Default::default()
        }],
        disks: vec![],
        bearings: [0, 2, 5, 7].into_iter().map(bearing).collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        misalignment_model: Default::default(),
        ..Default::default()
    };
    assemble(&spec).expect("Table 1 rotor")
}

/// The Table 1 rotor with 2 um offset, on its short bearings (`None`) or on finite bearings of
/// the same size through the force table with the given cavitation.
#[allow(dead_code)]
pub fn table1_rotor_on(finite: Option<Cavitation>) -> Assembled {
    let mut asm = table1_rotor(2e-6);
    if let Some(cav) = finite {
        for b in asm.bearings.iter_mut() {
            let mut f = FiniteBearingSpec::plain(b.node, 0.0115, 0.014, 0.00042, 0.2);
            f.cavitation = cav;
            f.table = TableChoice::Table(TableSpec::default());
            b.law = Box::new(FiniteBearing::with_cache(&f, &Cache::Default).unwrap());
        }
    }
    asm
}

/// The MR bearing of the paper's Table 2 at `node` and `current`, without magnetic pull.
#[allow(dead_code)]
pub fn table2_bearing(node: usize, current: f64) -> MrBearingSpec {
    MrBearingSpec {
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
    }
}

/// The paper's Table 2 rotor on two MR bearings at `current` (as
/// `python/mrrotor/model/examples/mr_rotor.toml`).
#[allow(dead_code)]
pub fn table2_rotor(current: f64) -> Assembled {
    let spec = RotorSpec {
        shafts: vec![Shaft::from_elements(&[element(0.04, 0.0635); 5])],
        couplings: vec![],
        disks: vec![Disk {
            node: 5,
            mass: 98.0,
            polar_inertia: 1.96,
            diametral_inertia: 1.0617,
            unbalance: 0.005,
            unbalance_phase: 0.0,
        }],
        bearings: [0, 4]
            .into_iter()
            .map(|node| BearingSpec::Mr(table2_bearing(node, current)))
            .collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        misalignment_model: Default::default(),
        ..Default::default()
    };
    assemble(&spec).expect("Table 2 rotor")
}

/// Static equilibrium of `asm` at `speed` as an initial state (at rest there).
#[allow(dead_code)]
pub fn equilibrium_start(asm: &Assembled, speed: f64) -> InitialState {
    let eq = static_equilibrium(asm, speed, 0.0, None, &EquilibriumOptions::default())
        .expect("static equilibrium");
    InitialState::Given {
        time: 0.0,
        phi: 0.0,
        v: vec![0.0; asm.n_dof],
        q: eq.q,
    }
}

/// A uniform steel shaft (1.2 m, 40 mm) of `n_el` elements on four short bearings (at the ends
/// and at the thirds), gravity and stiffness-proportional damping: the size sweep's model
/// (4 (n_el + 1) DOFs).
#[allow(dead_code)]
pub fn uniform_shaft(n_el: usize) -> Assembled {
    let bearing = |node| {
        BearingSpec::Short(ShortBearingSpec {
            node,
            radius: 0.02,
            length: 0.02,
            clearance: 1e-4,
            viscosity: 0.02,
            support: None,
        })
    };
    let spec = RotorSpec {
        shafts: vec![Shaft::from_elements(&vec![
            element(1.2 / n_el as f64, 0.04);
            n_el
        ])],
        couplings: vec![],
        disks: vec![],
        bearings: [0, n_el / 3, 2 * n_el / 3, n_el]
            .into_iter()
            .map(bearing)
            .collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        misalignment_model: Default::default(),
        point_masses: vec![],
        supports: vec![],
    };
    assemble(&spec).expect("uniform shaft")
}

/// A journal at eccentricity 0.5 of the clearance `c` (x = 0.4 c, y = -0.3 c), moving with
/// (0.2, -0.1) c `w` (m/s).
#[allow(dead_code)]
pub fn journal_state(c: f64, w: f64) -> JournalState {
    JournalState {
        x: 0.4 * c,
        y: -0.3 * c,
        vx: 0.2 * c * w,
        vy: -0.1 * c * w,
    }
}

/// Newmark options recording 2 DOFs every 10 steps, without progress calls.
#[allow(dead_code)]
pub fn sparse_recording() -> NewmarkOptions {
    NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![0, 1]),
            decimation: 10,
            ..Default::default()
        },
        callback_every: 0,
        ..Default::default()
    }
}

/// Benchmark the force and Jacobian of `law` at `s` and `speed` (statically dispatched).
#[allow(dead_code)]
pub fn bench_law<B: Bearing>(
    cr: &mut Criterion,
    name: &str,
    law: &B,
    s: &JournalState,
    speed: f64,
) {
    cr.bench_function(name, |b| {
        b.iter(|| {
            black_box(law)
                .force_jacobian(black_box(s), black_box(speed))
                .unwrap()
        })
    });
}
