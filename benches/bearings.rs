//! Force + Jacobian of one bearing: the Newtonian short bearing (paper Table 1, closed form), the
//! MR bearing (paper Table 2, Gauss quadrature), the squeeze-film damper (Newtonian closed forms,
//! MR quadrature with the squeeze shear rate and a saturating magnetic circuit), and the circuit's
//! field and pull, at eps ~ 0.5 with nonzero velocities.

use criterion::{criterion_group, criterion_main, Criterion};
use mrrotor_core::bearing::field::{BhCurve, MagneticCircuit, DEFAULT_PULL_POINTS};
use mrrotor_core::bearing::mr::MrBearing;
use mrrotor_core::bearing::sfd::{
    Cavitation, CentringSpring, EndSeal, MrDamperFluid, SqueezeFilmDamper, SqueezeFilmDamperSpec,
};
use mrrotor_core::bearing::short::ShortBearing;
use mrrotor_core::bearing::{Bearing, JournalState};
use mrrotor_core::model::{MmfConvention, MrBearingSpec, YieldLawKind};
use std::hint::black_box;

use mrrotor_core::reference::{
    journal_state, saturating_circuit as circuit, table1_bearing, table2_bearing,
};

mod common;
use common::bench_law;

fn damper(cavitation: Cavitation, mr: bool) -> SqueezeFilmDamper {
    SqueezeFilmDamper::new(&SqueezeFilmDamperSpec {
        node: 0,
        radius: 0.04,
        length: 0.02,
        clearance: 3e-4,
        viscosity: 0.1,
        cavitation,
        end_seal: EndSeal::Open,
        centring_spring: CentringSpring {
            stiffness: 2.5e5,
            ..Default::default()
        },
        mr: mr.then(|| MrDamperFluid {
            plastic_viscosity_ratio: 20.0,
            yield_law: YieldLawKind::Saturating,
            yield_coefficient: 3.8e-6,
            yield_exponent: 2.0,
            yield_saturation: Some(5e4),
            turns: 200.0,
            current: 1.0,
            circuit: circuit(),
            magnetic_pull: true,
        }),
        support: None,
    })
    .unwrap()
}

fn bearings(cr: &mut Criterion) {
    let speed = 500.0;
    let short = ShortBearing::new(&table1_bearing(0)).unwrap();
    // the Table 2 bearing with the magnetic pull of a fluid of relative permeability 5
    let mr_spec = MrBearingSpec {
        permeability: 5.0 * 4e-7 * std::f64::consts::PI,
        mmf: MmfConvention::HalfTurns,
        ..table2_bearing(0, 1.0)
    };
    let mr = MrBearing::new(&mr_spec).unwrap();
    // The same bearing with its field from a saturating circuit (numerical switch points).
    let mut no_pull = mr_spec.clone();
    no_pull.permeability = 0.0;
    no_pull.clearance = 1e-4;
    let mut ci = circuit();
    ci.pole_length = 0.03;
    let mrc = MrBearing::new(&no_pull).unwrap().with_circuit(&ci).unwrap();
    let (c_short, c_mr) = (0.42e-3, mr_spec.clearance);
    bench_law(
        cr,
        "short_force_jacobian",
        &short,
        &journal_state(c_short, speed),
        speed,
    );
    bench_law(
        cr,
        "mr_force_jacobian",
        &mr,
        &journal_state(c_mr, speed),
        speed,
    );
    // A low speed puts a yield switch point inside the arc (two sub-arcs).
    bench_law(
        cr,
        "mr_force_jacobian_split_arc",
        &mr,
        &journal_state(c_mr, 20.0),
        20.0,
    );
    let s_c = journal_state(no_pull.clearance, 20.0);
    bench_law(cr, "mr_circuit_force_jacobian", &mrc, &s_c, 20.0);

    // Squeeze-film dampers on a whirl orbit at 0.4 c, 300 rad/s.
    let c = 3e-4;
    let w = 300.0;
    let s = JournalState {
        x: 0.4 * c,
        y: -0.3 * c,
        vx: 0.3 * c * w,
        vy: 0.4 * c * w,
    };
    for (name, d) in [
        (
            "sfd_newtonian_pi_force_jacobian",
            damper(Cavitation::PiFilm, false),
        ),
        (
            "sfd_newtonian_full_force_jacobian",
            damper(Cavitation::FullFilm, false),
        ),
        ("sfd_mr_pi_force_jacobian", damper(Cavitation::PiFilm, true)),
        (
            "sfd_mr_full_force_jacobian",
            damper(Cavitation::FullFilm, true),
        ),
    ] {
        cr.bench_function(name, |b| {
            b.iter(|| black_box(&d).force_jacobian(black_box(&s), 0.0).unwrap())
        });
    }

    // The circuit alone: field at one gap (Newton on the saturating curves), and the pull.
    let ci = MagneticCircuit::new(&circuit()).unwrap();
    cr.bench_function("circuit_field", |b| {
        b.iter(|| black_box(&ci).field(black_box(2.1e-4), black_box(200.0)))
    });
    let mut lin = circuit();
    lin.iron = BhCurve::Linear {
        relative_permeability: 1500.0,
    };
    lin.fluid = BhCurve::Linear {
        relative_permeability: 5.5,
    };
    let cl = MagneticCircuit::new(&lin).unwrap();
    cr.bench_function("circuit_field_linear", |b| {
        b.iter(|| black_box(&cl).field(black_box(2.1e-4), black_box(200.0)))
    });
    cr.bench_function("circuit_pull", |b| {
        b.iter(|| {
            black_box(&ci).pull(
                0.04,
                3e-4,
                black_box(1.2e-4),
                black_box(-0.9e-4),
                black_box(200.0),
                DEFAULT_PULL_POINTS,
            )
        })
    });
}

criterion_group!(benches, bearings);
criterion_main!(benches);
