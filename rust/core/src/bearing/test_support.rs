//! Helpers shared by the bearing tests: states, error measures, checks and random numbers.

use serde::{de::DeserializeOwned, Serialize};

use super::{ForceJacobian, JournalState};
use crate::model::YieldLaw;

/// The journal state (x, y, vx, vy).
pub fn st(x: f64, y: f64, vx: f64, vy: f64) -> JournalState {
    JournalState { x, y, vx, vy }
}

/// Yield laws of every kind that the MR tests run through: A H^2, k H^n with n above and below
/// 1, the saturating law.
pub fn yield_laws() -> Vec<YieldLaw> {
    vec![
        YieldLaw::Quadratic { coefficient: 1e-10 },
        YieldLaw::Power {
            coefficient: 5e-9,
            exponent: 1.7,
        },
        YieldLaw::Power {
            coefficient: 2e-6,
            exponent: 1.3,
        },
        YieldLaw::Power {
            coefficient: 40.0,
            exponent: 0.6,
        },
        YieldLaw::Saturating {
            coefficient: 1e-10,
            saturation: 5e4,
        },
    ]
}

/// Error of the force `a` against `b`, relative to |b|.
pub fn vec_err(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1]) / b[0].hypot(b[1])
}

/// Largest entry error of each 2 x 2 block (stiffness, damping) of the Jacobian `a` against
/// `b`, relative to the block's largest entry of `b` (a block of `b` that is all zero is
/// skipped).
pub fn jac_err(a: &[[f64; 4]; 2], b: &[[f64; 4]; 2]) -> f64 {
    let mut worst: f64 = 0.0;
    for blk in [0usize, 2] {
        let scale = (0..2)
            .flat_map(|i| (blk..blk + 2).map(move |j| b[i][j].abs()))
            .fold(0.0, f64::max);
        if scale == 0.0 {
            continue;
        }
        for i in 0..2 {
            for j in blk..blk + 2 {
                worst = worst.max((a[i][j] - b[i][j]).abs() / scale);
            }
        }
    }
    worst
}

/// Asserts that the force and every entry of the Jacobian are finite.
pub fn assert_finite(fj: &ForceJacobian) {
    assert!(
        fj.force
            .iter()
            .chain(fj.jac.iter().flatten())
            .all(|v| v.is_finite()),
        "{fj:?}"
    );
}

/// Uniform numbers in [0, 1) from a 64-bit linear congruential generator (Knuth's MMIX
/// constants) started at `seed`: the same sequence on every platform.
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut z = seed;
    move || {
        z = z
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Asserts that `spec` reads back from its JSON as itself.
pub fn assert_json_round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(
    spec: &T,
) {
    let j = serde_json::to_string(spec).unwrap();
    let back: T = serde_json::from_str(&j).unwrap();
    assert_eq!(&back, spec);
}
