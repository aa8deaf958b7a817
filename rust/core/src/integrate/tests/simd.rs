//! The Newmark step and the tangent propagation, compiled twice (baseline and AVX2 + FMA, see
//! `crate::simd`), give the same bits: a run and a monodromy matrix on both builds, for
//! Newmark's average acceleration and the generalized-alpha scheme, on a rotor with a short
//! and an MR bearing.

use crate::analysis::periodic::{MapParameter, PeriodMap};
use crate::fe::assemble::{assemble, Assembled};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run;
use crate::integrate::{InitialState, NewmarkOptions};
use crate::model::{BearingSpec, MrBearingSpec, ShortBearingSpec};
use crate::reference::{table2_bearing, table2_disk, table2_spec_on};

/// The Table 2 rotor (an unbalance of 2e-3 kg m) on a Table 2 MR bearing at 0.5 A with the pull
/// of a fluid of mu_r 5 (node 0) and a short bearing (node 4).
fn rotor() -> Assembled {
    let mr = BearingSpec::Mr(MrBearingSpec {
        permeability: 5.0 * 4e-7 * std::f64::consts::PI,
        ..table2_bearing(0, 0.5)
    });
    let short = BearingSpec::Short(ShortBearingSpec {
        node: 4,
        support: None,
        radius: 0.03335,
        length: 0.03,
        clearance: 5e-5,
        viscosity: 0.05,
    });
    let mut spec = table2_spec_on(vec![mr, short]);
    spec.disks = vec![table2_disk(0.002)];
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
