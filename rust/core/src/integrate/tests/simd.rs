//! The Newmark step and the tangent propagation, compiled twice (baseline and AVX2 + FMA, see
//! `crate::simd`), give the same bits: a run and a monodromy matrix on both builds, for
//! Newmark's average acceleration and the generalized-alpha scheme, on a rotor with a short
//! and an MR bearing.

use crate::analysis::periodic::{MapParameter, PeriodMap};
use crate::fe::assemble::{assemble, Assembled};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run;
use crate::integrate::{InitialState, NewmarkOptions};
use crate::model::{
    BearingSpec, Disk, Element, Material, MrBearingSpec, RotorSpec, Shaft, ShortBearingSpec,
    YieldLawKind,
};

fn rotor() -> Assembled {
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
    let mr = BearingSpec::Mr(MrBearingSpec {
        node: 0,
        support: None,
        radius: 0.03335,
        length: 0.1,
        clearance: 1e-5,
        viscosity: 0.09,
        current: 0.5,
        turns: 570.0,
        plastic_viscosity_ratio: 20.0,
        yield_law: YieldLawKind::Quadratic,
        yield_coefficient: 1e-10,
        yield_exponent: 2.0,
        yield_saturation: None,
        permeability: 5.0 * 4e-7 * std::f64::consts::PI,
        mmf: Default::default(),
        circuit: None,
    });
    let short = BearingSpec::Short(ShortBearingSpec {
        node: 4,
        support: None,
        radius: 0.03335,
        length: 0.03,
        clearance: 5e-5,
        viscosity: 0.05,
    });
    let spec = RotorSpec {
        shafts: vec![Shaft::from_elements(&[element; 5])],
        disks: vec![Disk {
            node: 5,
            mass: 98.0,
            polar_inertia: 1.96,
            diametral_inertia: 1.0617,
            unbalance: 0.002,
            unbalance_phase: 0.0,
        }],
        bearings: vec![mr, short],
        damping_beta: 2.5e-4,
        gravity: 9.81,
        ..Default::default()
    };
    assemble(&spec).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn avx2_builds_of_the_step_and_the_tangent_are_the_portable_builds() {
    if !crate::simd::has_avx2_fma() {
        eprintln!("no AVX2 + FMA on this CPU: both runs take the portable build");
    }
    let asm = rotor();
    let speed = 80.0;
    let rev = std::f64::consts::TAU / speed;
    for rho_inf in [1.0, 0.8] {
        let opts = NewmarkOptions {
            rho_inf,
            ..Default::default()
        };
        let simulate = || {
            let mut sim = run::simulator(&asm, opts.clone()).unwrap();
            let out = sim.run(
                &SpeedProfile::Ramp {
                    start_speed: speed,
                    end_speed: 1.5 * speed,
                    start_time: 0.0,
                    end_time: 3.0 * rev,
                },
                3.0 * rev,
                rev / 200.0,
                &InitialState::Rest,
            );
            let stats = out.stats;
            let r = out.into_result().unwrap();
            (
                bits(&r.q),
                bits(&r.final_state.v),
                stats.steps,
                stats.newton_evaluations,
            )
        };
        let fast = simulate();
        let base = crate::simd::portable(simulate);
        assert!(
            fast.2 >= 600 && fast.3 > fast.2,
            "{} steps, {} evaluations",
            fast.2,
            fast.3
        );
        assert_eq!(fast, base, "rho_inf {rho_inf}: the run");
        // the monodromy matrix and the speed derivative: the tangent propagation
        let tangent = || {
            let mut map = PeriodMap::new(&asm, speed, 128, opts.clone()).unwrap();
            let x0 = vec![0.0; map.dim()];
            let t = map
                .eval_tangent(&x0, rev, &[MapParameter::ForcedSpeed])
                .unwrap();
            let m: Vec<f64> = (0..t.monodromy.nrows())
                .flat_map(|i| (0..t.monodromy.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| t.monodromy[(i, j)])
                .collect();
            (bits(&t.x_end), bits(&m), bits(&t.derivatives[0]))
        };
        let fast = tangent();
        let base = crate::simd::portable(tangent);
        assert_eq!(fast, base, "rho_inf {rho_inf}: the tangent");
    }
}
