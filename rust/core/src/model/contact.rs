//! The spec of a contact ring: an annular stator around the journal at a node (a rub ring, a
//! seal, a catcher bearing, the wall of a journal bearing).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{non_negative, positive};
use crate::error::{Error, Result};

fn one() -> f64 {
    1.0
}
fn stick_velocity() -> f64 {
    DEFAULT_STICK_VELOCITY
}
fn onset_fraction() -> f64 {
    DEFAULT_ONSET_FRACTION
}
fn film_limit() -> f64 {
    DEFAULT_FILM_ECCENTRICITY_LIMIT
}

/// Default width of the friction's stick zone, m/s.
pub const DEFAULT_STICK_VELOCITY: f64 = 1e-2;
/// Default largest penetration at the end of the step in which a contact begins, relative to
/// the ring's clearance.
pub const DEFAULT_ONSET_FRACTION: f64 = 1e-3;
/// Default eccentricity ratio at which a film at the ring's node stops following the journal.
pub const DEFAULT_FILM_ECCENTRICITY_LIMIT: f64 = 0.98;

/// A contact ring of radial clearance `clearance` around the journal at `node` (on ground, or on
/// a support mass), its centre at `offset` from the bearing centre line. Normal force
/// `k p^m` on the penetration `p` (plus linear or Hunt-Crossley damping, never pulling),
/// Coulomb friction regularised over `stick_velocity`.
///
/// A ring at the node of a film bearing (the same node and support) acts together with the
/// film: the film's eccentricity is held at `film_eccentricity_limit` beyond it (its force
/// stays finite) and the ring takes the journal's excursion to the wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ContactRingSpec {
    pub node: usize,
    /// support mass the ring sits on (None: ground)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<usize>,
    /// m (radial clearance between journal and ring, > 0)
    pub clearance: f64,
    /// m (the ring's centre relative to the bearing centre line, x and y)
    #[serde(default)]
    pub offset: [f64; 2],
    /// N/m^exponent (contact stiffness k, > 0)
    pub stiffness: f64,
    /// exponent m of the penetration (1 linear, 1.5 Hertz-type; in [1, 3])
    #[serde(default = "one")]
    pub exponent: f64,
    /// N s/m (linear contact damping c p'; 0: none)
    #[serde(default)]
    pub damping: f64,
    /// s/m (Hunt-Crossley damping k p^m alpha p'; 0: none; not with `damping`)
    #[serde(default)]
    pub hunt_crossley: f64,
    /// Coulomb friction coefficient mu (>= 0)
    #[serde(default)]
    pub friction: f64,
    /// m/s (width of the regularised stick zone: the friction is mu F_n tanh(v_s / v_stick))
    #[serde(default = "stick_velocity")]
    pub stick_velocity: f64,
    /// m (radius of the journal's surface at the ring: its surface speed Omega R slips on it)
    pub radius: f64,
    /// largest penetration at the end of the step in which the contact begins, relative to
    /// the clearance (the step is halved until it holds, up to the run's `max_halvings`)
    #[serde(default = "onset_fraction")]
    pub onset_fraction: f64,
    /// eccentricity ratio beyond which a film bearing at the same node is held (in (0, 1))
    #[serde(default = "film_limit")]
    pub film_eccentricity_limit: f64,
}

impl ContactRingSpec {
    /// The ranges this layer checks; the law checks the rest when it is built.
    pub fn check(&self, path: &str) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        positive(&f("clearance"), self.clearance)?;
        positive(&f("stiffness"), self.stiffness)?;
        positive(&f("radius"), self.radius)?;
        positive(&f("stick_velocity"), self.stick_velocity)?;
        positive(&f("onset_fraction"), self.onset_fraction)?;
        for (n, v) in [
            ("damping", self.damping),
            ("hunt_crossley", self.hunt_crossley),
            ("friction", self.friction),
        ] {
            non_negative(&f(n), v)?;
        }
        if !(1.0..=3.0).contains(&self.exponent) {
            return Err(Error::invalid_number(
                f("exponent"),
                self.exponent,
                "must be in [1, 3] (1 linear, 1.5 Hertz-type)",
            ));
        }
        if self.damping > 0.0 && self.hunt_crossley > 0.0 {
            return Err(Error::invalid_number(
                f("hunt_crossley"),
                self.hunt_crossley,
                "must be 0 when `damping` is set (one damping law per ring)",
            ));
        }
        let e = self.film_eccentricity_limit;
        if !(e > 0.0 && e < 1.0) {
            return Err(Error::invalid_number(
                f("film_eccentricity_limit"),
                e,
                "must be in (0, 1)",
            ));
        }
        for (i, o) in self.offset.iter().enumerate() {
            if !o.is_finite() {
                return Err(Error::invalid_number(
                    f(&format!("offset[{i}]")),
                    *o,
                    "must be finite",
                ));
            }
        }
        Ok(())
    }
}
