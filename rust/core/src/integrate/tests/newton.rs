//! The chord steps of the Newton iteration (factors kept from an earlier iteration) against the
//! full Newton iteration (the reference, `newton_chord: false`): the same converged states to the
//! tolerance, on the Table 1 rotor (four short bearings, misaligned coupling) from rest through
//! its transient and on the MR test rotor under a current step.

use super::banded::table1;
use crate::fe::assemble::Assembled;
use crate::integrate::current::CurrentSchedule;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run::stepper_for;
use crate::integrate::{InitialState, NewmarkOptions, Stepper};

fn run<'a>(
    asm: &'a Assembled,
    o: NewmarkOptions,
    profile: &SpeedProfile,
    h: f64,
    steps: usize,
) -> (Stepper<'a>, f64) {
    let mut st = stepper_for(asm, o).unwrap();
    st.start(profile, &InitialState::Rest, h).unwrap();
    // the largest journal displacement over the run, the scale of the comparison
    let mut scale = 0.0f64;
    for _ in 0..steps {
        st.step().unwrap();
        for b in &asm.bearings {
            scale = scale.max(st.q()[b.dof_x].abs()).max(st.q()[b.dof_y].abs());
        }
    }
    (st, scale)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn compare(
    name: &str,
    asm: &Assembled,
    base: NewmarkOptions,
    profile: &SpeedProfile,
    h: f64,
    steps: usize,
) {
    let (full, scale) = run(
        asm,
        NewmarkOptions {
            newton_chord: false,
            ..base.clone()
        },
        profile,
        h,
        steps,
    );
    let (chord, _) = run(
        asm,
        NewmarkOptions {
            newton_chord: true,
            ..base
        },
        profile,
        h,
        steps,
    );
    let (ef, ec) = (
        full.stats().newton_evaluations,
        chord.stats().newton_evaluations,
    );
    let clearance = asm
        .bearings
        .iter()
        .map(|b| b.law.clearance())
        .fold(f64::INFINITY, f64::min);
    let dq = asm
        .bearings
        .iter()
        .map(|b| {
            max_diff(
                &[chord.q()[b.dof_x], chord.q()[b.dof_y]],
                &[full.q()[b.dof_x], full.q()[b.dof_y]],
            )
        })
        .fold(0.0, f64::max);
    let df = max_diff(chord.bearing_forces(), full.bearing_forces());
    let fscale = full
        .bearing_forces()
        .iter()
        .fold(0.0f64, |m, f| m.max(f.abs()));
    eprintln!(
        "{name}: {steps} steps, chord vs full Newton: journals {:.2e} of the clearance ({:.2e} of the motion), forces {:.2e}; evaluations {ec} vs {ef}",
        dq / clearance,
        dq / scale,
        df / fscale
    );
    // the increment tolerance is 1e-10 of the clearance per step; a stable response keeps the
    // difference of two runs within a few hundred of those
    assert!(
        dq <= 1e-8 * clearance && dq <= 1e-8 * scale,
        "{name}: {dq:e} m"
    );
    assert!(df <= 1e-8 * fscale, "{name}: forces {df:e}");
    // a chord step costs no more evaluations than a few in the whole run
    assert!(ec <= ef + ef / 100, "{name}: {ec} evaluations vs {ef}");
    // the chord steps did happen: the results are not those of the full iteration bit for bit
    assert!(chord.q() != full.q(), "{name}: no chord step taken");
}

#[test]
fn chord_steps_converge_to_the_newton_result_on_table1() {
    let asm = table1();
    let h = 2.0 * std::f64::consts::PI / 500.0 / 256.0;
    compare(
        "Table 1 rotor at 500 rad/s",
        &asm,
        NewmarkOptions::default(),
        &SpeedProfile::Constant(500.0),
        h,
        3000,
    );
    let ramp = SpeedProfile::Ramp {
        start_speed: 300.0,
        end_speed: 600.0,
        start_time: 0.0,
        end_time: 0.05,
    };
    compare(
        "Table 1 rotor, ramp 300-600 rad/s",
        &asm,
        NewmarkOptions::default(),
        &ramp,
        h,
        3000,
    );
}

#[test]
fn chord_steps_converge_to_the_newton_result_on_mr_bearings() {
    let asm = super::current::mr_rotor();
    let schedule = CurrentSchedule::Step {
        before: 0.0,
        after: 1.0,
        time: 0.01,
    };
    let opts = NewmarkOptions {
        currents: vec![Some(schedule.clone()), Some(schedule)],
        ..Default::default()
    };
    compare(
        "MR test rotor, current step 0 -> 1 A",
        &asm,
        opts,
        &SpeedProfile::Constant(300.0),
        1e-4,
        400,
    );
}
