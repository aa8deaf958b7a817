//! The interrupt hook of the period map: shooting stops at the hook's first false, with an
//! interruption (not a convergence failure), and the map stays stopped.

use std::cell::Cell;

use faer::Mat;

use crate::analysis::periodic::*;
use crate::error::Error;
use crate::integrate::testutil::*;
use crate::integrate::NewmarkOptions;

/// A forced oscillator (x, y mass-spring-damper with an unbalance).
fn oscillator() -> crate::fe::Assembled {
    let mut asm = assembled(
        diag(&[2.0, 2.0, 1e-3, 1e-3]),
        Mat::zeros(4, 4),
        diag(&[800.0, 800.0, 10.0, 10.0]),
        diag(&[3.0, 3.0, 0.01, 0.01]),
    );
    asm.unbalances.push(unbalance(0, 1e-4, 0.4));
    asm
}

#[test]
fn a_false_hook_stops_shooting_as_an_interruption() {
    let asm = oscillator();
    let polls = Cell::new(0usize);
    // many steps per period, so that the hook (polled every INTERRUPT_INTERVAL of wall time)
    // comes due within the first period; it says stop at its second poll
    let opts = ShootingOptions {
        steps_per_period: 1 << 20,
        max_iter: 3,
        ..Default::default()
    };
    let hook = || {
        polls.set(polls.get() + 1);
        polls.get() < 2
    };
    let out = periodic_orbit_interruptible(
        &asm,
        13.0,
        &Period::Forced { revolutions: 1 },
        &[0.0; 8],
        &opts,
        hook,
    );
    match out {
        Err(ShootingError::Invalid(Error::Interrupted { time })) => {
            assert!(time > 0.0 && time < std::f64::consts::TAU / 13.0)
        }
        other => panic!("expected an interruption, got {other:?}"),
    }
    assert_eq!(polls.get(), 2, "polled after it said stop");
    // the error converts to the core's interruption
    let e: Error = ShootingError::Invalid(Error::Interrupted { time: 1.0 }).into();
    assert!(matches!(e, Error::Interrupted { .. }));
}

#[test]
fn a_stopped_map_fails_every_later_evaluation_at_once() {
    let asm = oscillator();
    let mut map = PeriodMap::new(&asm, 13.0, 1 << 20, NewmarkOptions::default())
        .unwrap()
        .with_interrupt(|| false);
    let period = std::f64::consts::TAU / 13.0;
    assert!(matches!(
        map.eval(&[0.0; 8], period),
        Err(Error::Interrupted { .. })
    ));
    let at = map.interrupted().expect("stopped");
    for _ in 0..3 {
        assert!(
            matches!(map.eval(&[0.0; 8], period), Err(Error::Interrupted { time }) if time == at)
        );
        assert!(matches!(
            map.trajectory(&[0.0; 8], period),
            Err(Error::Interrupted { .. })
        ));
    }
    // a map without a hook runs to the end
    let mut free = PeriodMap::new(&asm, 13.0, 64, NewmarkOptions::default()).unwrap();
    assert!(free.eval(&[0.0; 8], period).is_ok() && free.interrupted().is_none());
}
