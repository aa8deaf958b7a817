//! Current schedules in the time loop: the force law sees the scheduled current at every step,
//! and an MR film at zero current is the Newtonian film through the whole integrator.

use crate::bearing::mr::MrBearing;
use crate::bearing::{JournalState, Operating};
use crate::fe::assemble::Assembled;
use crate::integrate::current::CurrentSchedule;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, RecordOptions, Simulator, Stepper};
use crate::model::{MrBearingSpec, YieldLawKind};

/// The short-bearing test rotor on MR bearings of the same geometry (saturating fluid, paper
/// field with 300 turns, pull off).
pub(super) fn mr_rotor() -> Assembled {
    let mut asm = short_bearing_rotor();
    for (k, node) in [0usize, 4].into_iter().enumerate() {
        let short = short_test_bearing(node);
        let spec = MrBearingSpec {
            node,
            support: short.support,
            radius: short.radius,
            length: short.length,
            clearance: short.clearance,
            viscosity: short.viscosity,
            current: 0.0,
            turns: 300.0,
            yield_coefficient: 3.8e-6,
            plastic_viscosity_ratio: 20.0,
            permeability: 0.0,
            yield_law: YieldLawKind::Saturating,
            yield_exponent: 2.0,
            yield_saturation: Some(5e4),
            mmf: Default::default(),
            circuit: None,
        };
        asm.bearings[k] = nonlinear(node, MrBearing::new(&spec).unwrap());
    }
    asm
}

fn journal(asm: &Assembled, q: &[f64], v: &[f64], dofs: &[usize], b: usize) -> JournalState {
    let at = |d: usize| dofs.iter().position(|&x| x == d).unwrap();
    let (ix, iy) = (at(asm.bearings[b].dof_x), at(asm.bearings[b].dof_y));
    JournalState {
        x: q[ix],
        y: q[iy],
        vx: v[ix],
        vy: v[iy],
    }
}

#[test]
fn a_current_step_shows_in_the_bearing_force_at_its_time() {
    let asm = mr_rotor();
    let (w, dt, t_switch) = (300.0, 1e-4, 0.0305);
    let schedule = CurrentSchedule::Step {
        before: 0.0,
        after: 1.0,
        time: t_switch,
    };
    let opts = NewmarkOptions {
        record: RecordOptions {
            dofs: None,
            decimation: 1,
            velocities: true,
            bearing_forces: true,
        },
        currents: vec![Some(schedule.clone()), None],
        ..Default::default()
    };
    let out = Simulator::new(&asm, opts).unwrap().run(
        &SpeedProfile::Constant(w),
        0.05,
        dt,
        &InitialState::Rest,
    );
    assert!(out.error.is_none(), "{:?}", out.error);
    let r = &out.response;
    let n = r.dofs.len();
    let (mut worst, mut jump_after, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..r.n_samples() {
        let t = r.time[k];
        let (q, v) = (&r.q[k * n..(k + 1) * n], &r.v[k * n..(k + 1) * n]);
        let s = journal(&asm, q, v, &r.dofs, 0);
        let rec = [r.bearing_forces[4 * k], r.bearing_forces[4 * k + 1]];
        let want = asm.bearings[0]
            .law
            .force_at(
                &s,
                Operating {
                    speed: w,
                    current: schedule.current(t, w),
                },
            )
            .unwrap();
        let other = asm.bearings[0]
            .law
            .force_at(
                &s,
                Operating {
                    speed: w,
                    current: 1.0 - schedule.current(t, w),
                },
            )
            .unwrap();
        scale = scale.max(want[0].hypot(want[1]));
        worst = worst.max((rec[0] - want[0]).hypot(rec[1] - want[1]));
        if t >= t_switch {
            jump_after = jump_after.max((other[0] - want[0]).hypot(other[1] - want[1]));
        }
        // the bearing without a schedule keeps its nominal current (0 A)
        let s1 = journal(&asm, q, v, &r.dofs, 1);
        let f1 = asm.bearings[1].law.force(&s1, w).unwrap();
        worst = worst
            .max((r.bearing_forces[4 * k + 2] - f1[0]).hypot(r.bearing_forces[4 * k + 3] - f1[1]));
    }
    eprintln!("current step: recorded vs law at the scheduled current {worst:.1e} N (force scale {scale:.1e} N, effect of the current {jump_after:.1e} N)");
    assert!(worst < 1e-6 * scale, "{worst:e}");
    // the switch matters: the other current would give a clearly different force
    assert!(jump_after > 1e-2 * scale, "{jump_after:e}");
    // the first sample at or after the switch is the first at the new current
    let k0 = r.time.iter().position(|&t| t >= t_switch).unwrap();
    assert!((r.time[k0] - 0.0305).abs() < 1e-9 && r.time[k0 - 1] < t_switch);
}

#[test]
fn a_ramp_gives_the_closed_form_current_at_every_step() {
    let asm = mr_rotor();
    let ramp = CurrentSchedule::Ramp {
        start_current: 0.1,
        end_current: 0.9,
        start_time: 0.002,
        end_time: 0.012,
    };
    let opts = NewmarkOptions {
        currents: vec![Some(ramp), Some(CurrentSchedule::Constant { current: 0.3 })],
        ..Default::default()
    };
    let mut st = Stepper::new(&asm, opts).unwrap();
    st.start(&SpeedProfile::Constant(300.0), &InitialState::Rest, 1e-4)
        .unwrap();
    for _ in 0..150 {
        st.step().unwrap();
        let t = st.time();
        let want = 0.1 + 0.8 * ((t - 0.002) / 0.01).clamp(0.0, 1.0);
        assert!(
            (st.currents()[0] - want).abs() < 1e-12,
            "t {t}: {} vs {want}",
            st.currents()[0]
        );
        assert_eq!(st.currents()[1], 0.3);
    }
}

#[test]
fn zero_current_mr_film_is_the_newtonian_film_through_the_integrator() {
    let (mr, newtonian) = (mr_rotor(), short_bearing_rotor());
    let opts = NewmarkOptions {
        currents: vec![Some(CurrentSchedule::Constant { current: 0.0 }), None],
        ..Default::default()
    };
    let profile = SpeedProfile::Ramp {
        start_speed: 100.0,
        end_speed: 400.0,
        start_time: 0.0,
        end_time: 0.04,
    };
    let a = Simulator::new(&mr, opts)
        .unwrap()
        .run(&profile, 0.04, 1e-4, &InitialState::Rest);
    let b = Simulator::new(&newtonian, NewmarkOptions::default())
        .unwrap()
        .run(&profile, 0.04, 1e-4, &InitialState::Rest);
    assert!(a.error.is_none() && b.error.is_none());
    let scale = b.response.q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let err = a
        .response
        .q
        .iter()
        .zip(&b.response.q)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("MR at 0 A vs Newtonian through the integrator: {err:.1e} m of {scale:.1e} m");
    assert!(err <= 1e-12 * scale, "{err:e}");
}

#[test]
fn schedules_on_bearings_without_a_coil_or_too_many_are_refused() {
    let asm = short_bearing_rotor();
    let c = || Some(CurrentSchedule::Constant { current: 1.0 });
    let err = |opts: NewmarkOptions| match Stepper::new(&asm, opts) {
        Err(crate::Error::InvalidModel { field, .. }) => field,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted"),
    };
    assert_eq!(
        err(NewmarkOptions {
            currents: vec![None, c()],
            ..Default::default()
        }),
        "currents[1]"
    );
    assert_eq!(
        err(NewmarkOptions {
            currents: vec![None, None, c()],
            ..Default::default()
        }),
        "currents"
    );
    let bad = Some(CurrentSchedule::Ramp {
        start_current: 0.0,
        end_current: 1.0,
        start_time: 1.0,
        end_time: 0.5,
    });
    assert_eq!(
        err(NewmarkOptions {
            currents: vec![bad],
            ..Default::default()
        }),
        "currents[0].end_time"
    );
}
