//! The chord steps of the Newton iteration (factors kept from an earlier iteration) against the
//! full Newton iteration (the reference, `newton_chord: false`): the same converged states to the
//! tolerance, on the Table 1 rotor (four short bearings, misaligned coupling) from rest through
//! its transient and on the MR test rotor under a current step.

use super::banded::table1;
use crate::fe::assemble::Assembled;
use crate::integrate::current::CurrentSchedule;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{NewmarkOptions, Stepper};

fn compare(
    name: &str,
    asm: &Assembled,
    base: NewmarkOptions,
    profile: &SpeedProfile,
    h: f64,
    steps: usize,
) {
    // the largest journal displacement over the run, the scale of the comparison
    let journals = |st: &Stepper| {
        let q = st.q();
        asm.bearings
            .iter()
            .fold(0.0f64, |m, b| m.max(q[b.dof_x].abs()).max(q[b.dof_y].abs()))
    };
    let full = NewmarkOptions {
        newton_chord: false,
        ..base.clone()
    };
    let (full, scale) = scaled_steps_from_rest(asm, full, profile, h, steps, journals);
    let chord = NewmarkOptions {
        newton_chord: true,
        ..base
    };
    let (chord, _) = scaled_steps_from_rest(asm, chord, profile, h, steps, journals);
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
            max_abs_diff(
                &[chord.q()[b.dof_x], chord.q()[b.dof_y]],
                &[full.q()[b.dof_x], full.q()[b.dof_y]],
            )
        })
        .fold(0.0, f64::max);
    let df = max_abs_diff(chord.bearing_forces(), full.bearing_forces());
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
    let h = TABLE1_STEP;
    compare(
        "Table 1 rotor at 500 rad/s",
        &asm,
        NewmarkOptions::default(),
        &SpeedProfile::Constant(500.0),
        h,
        3000,
    );
    let ramp = ramp_300_600();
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
