//! The reference models of the paper, built in Rust alone: the Table 1 rotor (two shafts, a
//! misaligned rigid coupling, four short bearings), the Table 2 rotor on two MR bearings, a
//! uniform shaft of any size, and the start states, bearing specs and options the benches, the
//! examples and the tests share.
//!
//! The rotors are those of the example files `python/mrrotor/model/examples/misaligned_rotor.toml`
//! (Table 1) and `mr_rotor.toml` (Table 2). Units are SI.

use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::bearing::finite::{
    Cache, Cavitation, FiniteBearing, FiniteBearingSpec, TableChoice, TableSpec,
};
use crate::bearing::JournalState;
use crate::fe::assemble::{assemble, Assembled};
use crate::integrate::newmark::{InitialState, NewmarkOptions, RecordOptions};
use crate::model::{
    BearingSpec, BhCurve, Disk, Element, MagneticCircuitSpec, Material, MrBearingSpec,
    RigidCoupling, RotorSpec, Shaft, ShortBearingSpec, YieldLawKind,
};

/// The steel of the paper's rotors.
pub const STEEL: Material = Material {
    density: 7800.0,
    youngs_modulus: 206.7e9,
    poisson_ratio: 0.3,
};

/// A solid element of [`STEEL`].
pub fn steel_element(length: f64, outer_diameter: f64) -> Element {
    Element {
        length,
        outer_diameter,
        inner_diameter: 0.0,
        material: STEEL,
    }
}

/// The short journal bearing of the paper's Table 1 at `node`: R = 11.5 mm, L = 14 mm,
/// c = 0.42 mm, mu = 0.2 Pa s.
pub fn table1_bearing(node: usize) -> ShortBearingSpec {
    ShortBearingSpec {
        node,
        support: None,
        radius: 0.0115,
        length: 0.014,
        clearance: 0.00042,
        viscosity: 0.2,
    }
}

/// The spec of the paper's Table 1 rotor: two steel shafts of 3 elements joined by a rigid
/// coupling with a radial offset (m), on four short bearings ([`table1_bearing`]).
pub fn table1_spec(radial_offset: f64) -> RotorSpec {
    let shaft = |lengths: [f64; 3]| Shaft::from_elements(&lengths.map(|l| steel_element(l, 0.02)));
    RotorSpec {
        shafts: vec![shaft([0.25, 0.25, 0.08]), shaft([0.08, 0.25, 0.25])],
        couplings: vec![RigidCoupling {
            mass: 0.3,
            polar_inertia: 9.4e-5,
            diametral_inertia: 5.7e-5,
            radial_offset,
            ..Default::default()
        }],
        disks: vec![],
        bearings: [0, 2, 5, 7]
            .into_iter()
            .map(|node| BearingSpec::Short(table1_bearing(node)))
            .collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        ..Default::default()
    }
}

/// The paper's Table 1 rotor ([`table1_spec`]) assembled (28 DOFs).
pub fn table1_rotor(radial_offset: f64) -> Assembled {
    assemble(&table1_spec(radial_offset)).expect("Table 1 rotor")
}

/// The Table 1 rotor with 2 um offset, on its short bearings (`None`) or on finite bearings of
/// the same size through the force table with the given cavitation.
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

/// The MR bearing of the paper's Table 2 at `node` and `current` (A), without magnetic pull:
/// R = 33.35 mm, L = 0.1 m, c = 10 um, quadratic yield law with A = 1e-10.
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

/// The disk of the paper's Table 2 rotor at node 5 with the given unbalance (kg m).
pub fn table2_disk(unbalance: f64) -> Disk {
    Disk {
        node: 5,
        mass: 98.0,
        polar_inertia: 1.96,
        diametral_inertia: 1.0617,
        unbalance,
        unbalance_phase: 0.0,
    }
}

/// The spec of the paper's Table 2 rotor: a steel shaft of 5 elements (40 mm, 63.5 mm) with the
/// disk at its end ([`table2_disk`], 5e-3 kg m) on the given bearings.
pub fn table2_spec_on(bearings: Vec<BearingSpec>) -> RotorSpec {
    RotorSpec {
        shafts: vec![Shaft::from_elements(&[steel_element(0.04, 0.0635); 5])],
        disks: vec![table2_disk(0.005)],
        bearings,
        damping_beta: 2.5e-4,
        gravity: 9.81,
        ..Default::default()
    }
}

/// The paper's Table 2 rotor on two MR bearings ([`table2_bearing`], nodes 0 and 4) at
/// `current` (A), assembled.
pub fn table2_rotor(current: f64) -> Assembled {
    let bearings = [0, 4]
        .into_iter()
        .map(|node| BearingSpec::Mr(table2_bearing(node, current)))
        .collect();
    assemble(&table2_spec_on(bearings)).expect("Table 2 rotor")
}

/// The spec of a uniform steel shaft (1.2 m, 40 mm) of `n_el` elements on four short bearings
/// (R 20 mm, L 20 mm, c 0.1 mm, 0.02 Pa s; at the ends and at the thirds), gravity and
/// stiffness-proportional damping: the size sweep's model (4 (n_el + 1) DOFs).
pub fn uniform_shaft_spec(n_el: usize) -> RotorSpec {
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
    RotorSpec {
        shafts: vec![Shaft::from_elements(&vec![
            steel_element(
                1.2 / n_el as f64,
                0.04
            );
            n_el
        ])],
        bearings: [0, n_el / 3, 2 * n_el / 3, n_el]
            .into_iter()
            .map(bearing)
            .collect(),
        damping_beta: 2.5e-4,
        gravity: 9.81,
        ..Default::default()
    }
}

/// The uniform shaft of [`uniform_shaft_spec`], assembled.
pub fn uniform_shaft(n_el: usize) -> Assembled {
    assemble(&uniform_shaft_spec(n_el)).expect("uniform shaft")
}

/// Static equilibrium of `asm` at `speed` as an initial state (at rest there).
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

/// A journal at eccentricity 0.5 of the clearance `c` (x = 0.4 c, y = -0.3 c), moving with
/// (0.2, -0.1) c `w` (m/s).
pub fn journal_state(c: f64, w: f64) -> JournalState {
    JournalState {
        x: 0.4 * c,
        y: -0.3 * c,
        vx: 0.2 * c * w,
        vy: -0.1 * c * w,
    }
}

/// Newmark options recording 2 DOFs every 10 steps, without progress calls.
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

/// Low-carbon steel: Froehlich-Kennelly, initial mu_r 1500, saturating at 1.7 T.
pub const IRON: BhCurve = BhCurve::FroehlichKennelly {
    relative_permeability: 1500.0,
    saturation_polarization: 1.7,
};

/// An MR fluid: Froehlich-Kennelly, initial mu_r 5.5, saturating at 0.9 T.
pub const MR_FLUID: BhCurve = BhCurve::FroehlichKennelly {
    relative_permeability: 5.5,
    saturation_polarization: 0.9,
};

/// A saturating circuit of two gaps: an [`IRON`] path (0.12 m, area ratio 0.6, poles 8 mm) and
/// the [`MR_FLUID`] in the gaps.
pub fn saturating_circuit() -> MagneticCircuitSpec {
    MagneticCircuitSpec {
        gaps: 2,
        pole_length: 8e-3,
        iron_length: 0.12,
        iron_area_ratio: 0.6,
        iron: IRON,
        fluid: MR_FLUID,
    }
}
