//! Short bearings evaluated together ([`crate::bearing::short::ShortBatch`]) and finite bearings
//! on force tables evaluated together ([`crate::bearing::finite::batch::TableBatch`]) against
//! the scalar law through the bearing trait (`batch_bearings: false`, the reference): whole runs
//! of the Table 1 rotor (four bearings, misaligned coupling) from rest through the transient, at
//! constant speed, on a ramp and with the outer bearings on support masses, agree to rounding.

use super::banded::{table1, table1_on_supports};
use crate::bearing::batch::BearingBatch;
use crate::bearing::finite::{
    Cache, Cavitation, FiniteBearing, FiniteBearingSpec, TableChoice, TableSpec,
};
use crate::fe::assemble::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{NewmarkOptions, Stepper};

/// A run from rest with the bearings in batches or one by one, and the largest displacement over
/// it (the scale of the comparison).
fn run<'a>(
    asm: &'a Assembled,
    batch: bool,
    profile: &SpeedProfile,
    h: f64,
    steps: usize,
) -> (Stepper<'a>, f64) {
    let o = NewmarkOptions {
        batch_bearings: batch,
        ..Default::default()
    };
    scaled_steps_from_rest(asm, o, profile, h, steps, |st| max_abs(st.q()))
}

fn compare(name: &str, asm: &Assembled, profile: &SpeedProfile, h: f64, steps: usize) {
    let (scalar, scale) = run(asm, false, profile, h, steps);
    let (batch, _) = run(asm, true, profile, h, steps);
    let (b, s) = (&batch.batches, &scalar.batches);
    assert_eq!(b.batches().len(), 1, "{name}: one group of four");
    assert_eq!(
        b.batches()[0].members().len(),
        4,
        "{name}: one group of four"
    );
    assert!(b.single().is_empty() && s.batches().is_empty() && s.single().len() == 4);
    let dq = max_abs_diff(batch.q(), scalar.q());
    let dv = max_abs_diff(batch.v(), scalar.v());
    let vscale = max_abs(scalar.v());
    let df = max_abs_diff(batch.bearing_forces(), scalar.bearing_forces());
    let fscale = max_abs(scalar.bearing_forces());
    let (eb, es) = (
        batch.stats().newton_evaluations,
        scalar.stats().newton_evaluations,
    );
    eprintln!(
        "{name}: {steps} steps, batch vs scalar bearings: q {:.2e}, v {:.2e}, forces {:.2e} (relative to the run's maxima); evaluations {eb} vs {es}",
        dq / scale,
        dv / vscale,
        df / fscale
    );
    // the lanes differ from the scalar law by psi's last bits, amplified on the thick side of
    // the film to ~1e-12 of the force (the law's own rounding level there): the runs stay that
    // close, the positions a tenth of the Newton tolerance (1e-10 of the clearance) apart
    let clearance = asm
        .bearings
        .iter()
        .map(|b| b.law.clearance())
        .fold(f64::INFINITY, f64::min);
    assert!(
        dq <= 1e-11 * clearance && dq <= 1e-10 * scale,
        "{name}: q {dq:e}"
    );
    assert!(
        dv <= 1e-10 * vscale && df <= 1e-10 * fscale,
        "{name}: v {dv:e}, forces {df:e}"
    );
    assert!(
        eb.abs_diff(es) <= es / 1000,
        "{name}: {eb} evaluations vs {es}"
    );
}

#[test]
fn batched_short_bearings_give_the_scalar_run_to_rounding() {
    let asm = table1();
    let h = TABLE1_STEP;
    compare(
        "Table 1 rotor at 500 rad/s",
        &asm,
        &SpeedProfile::Constant(500.0),
        h,
        4000,
    );
    let ramp = ramp_300_600();
    compare("Table 1 rotor, ramp 300-600 rad/s", &asm, &ramp, h, 3000);
    compare(
        "Table 1 rotor on support masses at 500 rad/s",
        &table1_on_supports(),
        &SpeedProfile::Constant(500.0),
        h,
        3000,
    );
}

/// The Table 1 rotor on four finite bearings through one force table (72 x 24 grid, the default
/// table): the grouped table bearings against the scalar law through the trait.
fn table1_on_tables(cav: Cavitation) -> Assembled {
    let mut asm = table1();
    let mut spec = FiniteBearingSpec::plain(0, 0.0115, 0.014, 0.00042, 0.2);
    spec.cavitation = cav;
    spec.table = TableChoice::Table(TableSpec::default());
    let law = FiniteBearing::with_cache(&spec, &Cache::Off).unwrap();
    for b in asm.bearings.iter_mut() {
        let mut l = law.clone();
        l.spec.node = b.node;
        b.law = Box::new(l);
    }
    asm
}

#[test]
fn batched_table_bearings_give_the_scalar_run_to_rounding() {
    let h = TABLE1_STEP;
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let asm = table1_on_tables(cav);
        compare(
            &format!("Table 1 rotor on {cav:?} tables at 500 rad/s"),
            &asm,
            &SpeedProfile::Constant(500.0),
            h,
            3000,
        );
    }
    let ramp = ramp_300_600();
    compare(
        "Table 1 rotor on Gumbel tables, ramp 300-600 rad/s",
        &table1_on_tables(Cavitation::Gumbel),
        &ramp,
        h,
        3000,
    );
}
