//! Rotor-stator contact: an annular stator (a seal ring, a catcher bearing, a bearing's wall) of
//! radial clearance `delta` around the journal, its centre offset by `offset` from the bearing
//! centre line.
//!
//! With `d = (x, y) - offset`, `r = |d|`, the outward normal `n = d / r`, the tangent
//! `t = (-n_y, n_x)` (the direction of positive shaft rotation) and the penetration
//! `p = r - delta`, the force on the journal is
//!
//! ```text
//! F = -F_n n + F_t t,    F_n = max(0, N(p, p')) for p > 0 (else 0),
//! N = k p^m + c p'             (linear damping), or
//! N = k p^m (1 + alpha p')     (Hunt-Crossley: zero at the first touch and at separation),
//! F_t = -mu F_n tanh(v_s / v_stick),   v_s = v . t + Omega R,
//! ```
//!
//! `m = 1` is a linear penalty, `m = 3/2` Hertz-type. `v_s` is the slip velocity of the journal's
//! surface (radius `R`, speed `Omega`) at the contact point; the friction is Coulomb's law
//! regularised over the stick zone |v_s| < v_stick (at v_s = v_stick it is tanh 1 = 76 % of
//! mu F_n). Hunt and Crossley (1975) relate alpha to the coefficient of restitution e of an impact
//! at speed v_i: alpha = 3 (1 - e) / (2 v_i). The clamp at zero keeps the stator from pulling
//! (a linear damper would, while the journal leaves). The Jacobian is exact (the clamp and the
//! onset are where it jumps).

use super::{
    check_finite, non_finite_state, require, state_is_finite, Bearing, ForceJacobian, JournalState,
    Operating,
};
use crate::error::Result;
use crate::model::contact::DEFAULT_ONSET_FRACTION;
use crate::model::ContactRingSpec;

/// The normal damping of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactDamping {
    /// No damping: an elastic contact.
    None,
    /// `c p'`, N s/m.
    Linear { damping: f64 },
    /// `k p^m alpha p'`, alpha in s/m.
    HuntCrossley { alpha: f64 },
}

/// The parameters of a contact ring (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Node of the rotor (for names in messages).
    pub node: usize,
    /// Radial clearance between journal and stator, m (> 0).
    pub clearance: f64,
    /// Stator centre relative to the bearing centre line (x, y), m.
    pub offset: [f64; 2],
    /// Contact stiffness k, N/m^m (> 0).
    pub stiffness: f64,
    /// Exponent m of the penetration (1 linear, 1.5 Hertz-type; in [1, 3]).
    pub exponent: f64,
    pub damping: ContactDamping,
    /// Coulomb friction coefficient mu (>= 0).
    pub friction: f64,
    /// Width of the regularised stick zone v_stick, m/s (> 0).
    pub stick_velocity: f64,
    /// Radius R of the journal's surface at the contact, m (>= 0): its surface speed Omega R.
    pub surface_radius: f64,
}

/// The state of a contact at one journal state: penetration (m, negative when apart), its rate
/// (m/s), the normal and friction forces (N) and the slip velocity (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactState {
    pub penetration: f64,
    pub penetration_rate: f64,
    pub normal_force: f64,
    pub friction_force: f64,
    pub slip_velocity: f64,
}

/// A contact ring's force law.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactLaw {
    p: ContactParams,
    /// The largest penetration at the end of a step in which the contact begins, m.
    onset: f64,
}

impl ContactParams {
    /// The parameters of a model's contact ring.
    pub fn from_spec(s: &ContactRingSpec) -> Self {
        let damping = if s.damping > 0.0 {
            ContactDamping::Linear { damping: s.damping }
        } else if s.hunt_crossley > 0.0 {
            ContactDamping::HuntCrossley {
                alpha: s.hunt_crossley,
            }
        } else {
            ContactDamping::None
        };
        ContactParams {
            node: s.node,
            clearance: s.clearance,
            offset: s.offset,
            stiffness: s.stiffness,
            exponent: s.exponent,
            damping,
            friction: s.friction,
            stick_velocity: s.stick_velocity,
            surface_radius: s.radius,
        }
    }
}

impl ContactLaw {
    /// The law of `p`; an error naming the field of any value out of range.
    pub fn new(p: &ContactParams) -> Result<Self> {
        let law = ContactLaw {
            p: *p,
            onset: DEFAULT_ONSET_FRACTION * p.clearance,
        };
        let who = law.name();
        let positive = |field: &str, v: f64, unit: &str| {
            require(field, v, &who, v > 0.0, &format!(" and > 0 ({unit})"))
        };
        let non_negative = |field: &str, v: f64, unit: &str| {
            require(field, v, &who, v >= 0.0, &format!(" and >= 0 ({unit})"))
        };
        positive("clearance", p.clearance, "m")?;
        for (i, &o) in p.offset.iter().enumerate() {
            require(&format!("offset[{i}]"), o, &who, true, " (m)")?;
        }
        positive("stiffness", p.stiffness, "N/m^exponent")?;
        let in_range = (1.0..=3.0).contains(&p.exponent);
        let rule = " and in [1, 3] (1 linear, 1.5 Hertz-type)";
        require("exponent", p.exponent, &who, in_range, rule)?;
        match p.damping {
            ContactDamping::None => {}
            ContactDamping::Linear { damping } => non_negative("damping", damping, "N s/m")?,
            ContactDamping::HuntCrossley { alpha } => non_negative("alpha", alpha, "s/m")?,
        }
        non_negative("friction", p.friction, "Coulomb coefficient")?;
        positive("stick_velocity", p.stick_velocity, "m/s")?;
        non_negative("surface_radius", p.surface_radius, "m")?;
        Ok(law)
    }

    /// The law of a model's contact ring.
    pub fn from_spec(s: &ContactRingSpec) -> Result<Self> {
        Self::new(&ContactParams::from_spec(s))?.with_onset_fraction(s.onset_fraction)
    }

    /// The law with the event tolerance `fraction` of the clearance (> 0).
    pub fn with_onset_fraction(self, fraction: f64) -> Result<Self> {
        require(
            "onset_fraction",
            fraction,
            &self.name(),
            fraction > 0.0,
            " and > 0",
        )?;
        Ok(ContactLaw {
            onset: fraction * self.p.clearance,
            ..self
        })
    }

    pub fn params(&self) -> &ContactParams {
        &self.p
    }

    /// Penetration (m; negative when apart) at journal position (x, y).
    pub fn penetration(&self, s: &JournalState) -> f64 {
        (s.x - self.p.offset[0]).hypot(s.y - self.p.offset[1]) - self.p.clearance
    }

    /// Force, Jacobian and contact state at journal state `s` and shaft speed `speed` (rad/s).
    pub fn evaluate(&self, s: &JournalState, speed: f64) -> Result<(ForceJacobian, ContactState)> {
        if !state_is_finite(s, speed) {
            return Err(non_finite_state(self.name(), s, speed));
        }
        let p = &self.p;
        let d = [s.x - p.offset[0], s.y - p.offset[1]];
        let r = d[0].hypot(d[1]);
        let pen = r - p.clearance;
        // apart (r < delta also covers r = 0, where n is undefined)
        if pen <= 0.0 {
            let state = ContactState {
                penetration: pen,
                ..Default::default()
            };
            return Ok((ForceJacobian::default(), state));
        }
        let n = [d[0] / r, d[1] / r];
        let t = [-n[1], n[0]];
        let v = [s.vx, s.vy];
        let rate = v[0] * n[0] + v[1] * n[1];
        let vt0 = v[0] * t[0] + v[1] * t[1];
        let slip = vt0 + speed * p.surface_radius;

        // normal force N(pen, rate) and its partial derivatives
        let spring = p.stiffness * pen.powf(p.exponent);
        let spring_d = p.exponent * p.stiffness * pen.powf(p.exponent - 1.0);
        let (mut fnorm, mut dn_dpen, mut dn_drate) = match p.damping {
            ContactDamping::None => (spring, spring_d, 0.0),
            ContactDamping::Linear { damping } => (spring + damping * rate, spring_d, damping),
            ContactDamping::HuntCrossley { alpha } => (
                spring * (1.0 + alpha * rate),
                spring_d * (1.0 + alpha * rate),
                spring * alpha,
            ),
        };
        if fnorm <= 0.0 {
            // the stator does not pull
            (fnorm, dn_dpen, dn_drate) = (0.0, 0.0, 0.0);
        }
        let g = (slip / p.stick_velocity).tanh();
        let dg = (1.0 - g * g) / p.stick_velocity;
        let ft = -p.friction * fnorm * g;

        // gradients over s = (x, y, vx, vy): dpen = n, drate = (vt0/r t, n), dslip = (-rate/r t, t)
        let dpen = [n[0], n[1], 0.0, 0.0];
        let drate = [vt0 / r * t[0], vt0 / r * t[1], n[0], n[1]];
        let dslip = [-rate / r * t[0], -rate / r * t[1], t[0], t[1]];
        let mut dfn = [0.0; 4];
        let mut dft = [0.0; 4];
        for j in 0..4 {
            dfn[j] = dn_dpen * dpen[j] + dn_drate * drate[j];
            dft[j] = -p.friction * (g * dfn[j] + fnorm * dg * dslip[j]);
        }
        // F = -fn n + ft t, dn/dp = t t^T / r, dt/dp = -n t^T / r
        let mut jac = [[0.0; 4]; 2];
        for i in 0..2 {
            for j in 0..4 {
                jac[i][j] = -n[i] * dfn[j] + t[i] * dft[j];
            }
            for j in 0..2 {
                jac[i][j] += (-fnorm * t[i] - ft * n[i]) * t[j] / r;
            }
        }
        let force = [-fnorm * n[0] + ft * t[0], -fnorm * n[1] + ft * t[1]];
        let fj = check_finite(|| self.name(), s, ForceJacobian { force, jac })?;
        let state = ContactState {
            penetration: pen,
            penetration_rate: rate,
            normal_force: fnorm,
            friction_force: ft,
            slip_velocity: slip,
        };
        Ok((fj, state))
    }
}

impl Bearing for ContactLaw {
    /// The contact's clearance: the scale of the Newton tolerance. The law has a value at every
    /// state (the journal may pass the ring's radius: that is the penetration).
    fn clearance(&self) -> f64 {
        self.p.clearance
    }
    fn wall(&self) -> f64 {
        f64::INFINITY
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        Ok(self.evaluate(s, speed)?.0)
    }
    fn name(&self) -> String {
        format!("contact ring at node {}", self.p.node)
    }
    /// True unless the step from `before` to `after` begins a contact and ends deeper than
    /// the tolerance, or ends one that was deeper than it at the step's start (the integrator
    /// then halves the step: no force jumps from zero to a large value, or back, unresolved;
    /// resolving both events keeps the time symmetry of the trapezoidal rule, whose errors at
    /// the onset and at the separation of an elastic impact cancel).
    fn onset_resolved(&self, before: &JournalState, after: &JournalState) -> bool {
        let (p0, p1) = (self.penetration(before), self.penetration(after));
        let crossed = (p0 > 0.0) != (p1 > 0.0);
        !crossed || p0.max(p1) <= self.onset
    }
    fn has_contact(&self) -> bool {
        true
    }
}

/// A film bearing and a contact ring at the same node (a journal bearing with its wall, a
/// damper with its stop): the film acts on the journal's state with its eccentricity held at
/// `limit` times its clearance beyond that radius (its force stays finite: the film's own
/// singularity at the wall would stop the journal before the ring), the ring on the journal's
/// state as it is. Both forces add; the Jacobian is exact (the hold projects the position
/// radially: its derivative is (limit c / r) (I - n n^T)).
#[derive(Debug)]
pub struct FilmWithRing {
    film: Box<dyn Bearing>,
    ring: ContactLaw,
    /// The radius at which the film's eccentricity is held, m.
    hold: f64,
}

impl FilmWithRing {
    /// The film `film` with the ring of `spec` (its `film_eccentricity_limit`).
    pub fn new(film: Box<dyn Bearing>, spec: &ContactRingSpec) -> Result<Self> {
        let ring = ContactLaw::from_spec(spec)?;
        let e = spec.film_eccentricity_limit;
        let rule = " and in (0, 1)";
        require(
            "film_eccentricity_limit",
            e,
            &ring.name(),
            e > 0.0 && e < 1.0,
            rule,
        )?;
        let hold = e * film.clearance();
        Ok(FilmWithRing { film, ring, hold })
    }

    pub fn ring(&self) -> &ContactLaw {
        &self.ring
    }

    /// The film's state (the position held on the circle of radius `hold`) and the derivative
    /// of the held position over (x, y); None where the film sees the state as it is.
    fn held(&self, s: &JournalState) -> Option<(JournalState, [[f64; 2]; 2])> {
        let r = s.x.hypot(s.y);
        if r.is_nan() || r <= self.hold {
            return None;
        }
        let (nx, ny) = (s.x / r, s.y / r);
        let g = self.hold / r;
        let held = JournalState {
            x: self.hold * nx,
            y: self.hold * ny,
            ..*s
        };
        Some((
            held,
            [
                [g * (1.0 - nx * nx), -g * nx * ny],
                [-g * nx * ny, g * (1.0 - ny * ny)],
            ],
        ))
    }
}

impl Bearing for FilmWithRing {
    /// The film's clearance (the Newton tolerance's scale).
    fn clearance(&self) -> f64 {
        self.film.clearance()
    }
    fn wall(&self) -> f64 {
        f64::INFINITY
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        let op = Operating {
            speed,
            current: self.film.nominal_current(),
        };
        self.force_jacobian_at(s, op)
    }
    fn force_jacobian_at(&self, s: &JournalState, op: Operating) -> Result<ForceJacobian> {
        let ring = self.ring.evaluate(s, op.speed)?.0;
        let mut film = match self.held(s) {
            None => self.film.force_jacobian_at(s, op)?,
            Some((held, dp)) => {
                let mut fj = self.film.force_jacobian_at(&held, op)?;
                for row in fj.jac.iter_mut() {
                    let (a, b) = (row[0], row[1]);
                    row[0] = a * dp[0][0] + b * dp[1][0];
                    row[1] = a * dp[0][1] + b * dp[1][1];
                }
                fj
            }
        };
        for i in 0..2 {
            film.force[i] += ring.force[i];
            for j in 0..4 {
                film.jac[i][j] += ring.jac[i][j];
            }
        }
        Ok(film)
    }
    fn name(&self) -> String {
        format!("{} with its contact ring", self.film.name())
    }
    fn is_current_driven(&self) -> bool {
        self.film.is_current_driven()
    }
    fn nominal_current(&self) -> f64 {
        self.film.nominal_current()
    }
    fn onset_resolved(&self, before: &JournalState, after: &JournalState) -> bool {
        self.ring.onset_resolved(before, after)
    }
    /// Inside the hold radius and apart from the ring the law is the film's: batches evaluate
    /// it there as a film.
    fn as_short(&self) -> Option<&super::short::ShortBearing> {
        self.film.as_short()
    }
    fn as_table_batchable(&self) -> Option<&super::finite::FiniteBearing> {
        self.film.as_table_batchable()
    }
    fn batch_radius(&self) -> f64 {
        let p = self.ring.params();
        let apart = p.clearance - p.offset[0].hypot(p.offset[1]);
        self.hold.min(apart).max(0.0)
    }
    fn has_contact(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    fn params(damping: ContactDamping, exponent: f64) -> ContactParams {
        ContactParams {
            node: 2,
            clearance: 2e-4,
            offset: [1e-5, -2e-5],
            stiffness: 5e7,
            exponent,
            damping,
            friction: 0.2,
            stick_velocity: 1e-3,
            surface_radius: 0.01,
        }
    }

    fn laws() -> Vec<ContactLaw> {
        let kinds = [
            ContactDamping::None,
            ContactDamping::Linear { damping: 300.0 },
            ContactDamping::HuntCrossley { alpha: 0.8 },
        ];
        let mut out = Vec::new();
        for d in kinds {
            for m in [1.0, 1.5] {
                out.push(ContactLaw::new(&params(d, m)).unwrap());
            }
        }
        out
    }

    /// A small deterministic generator (no test dependency on a random crate).
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let mut rng = Lcg(7);
        let mut checked = 0;
        for law in laws() {
            for _ in 0..200 {
                let ang = std::f64::consts::PI * rng.unit();
                // penetrations from -20 to +40 um, velocities to 0.05 m/s
                let rr = 2e-4 + 3e-5 * (rng.unit() + 0.33);
                let s = JournalState {
                    x: 1e-5 + rr * ang.cos(),
                    y: -2e-5 + rr * ang.sin(),
                    vx: 0.05 * rng.unit(),
                    vy: 0.05 * rng.unit(),
                };
                let speed = 300.0 * rng.unit();
                let (fj, st) = law.evaluate(&s, speed).unwrap();
                if st.penetration <= 2e-7 || st.normal_force <= 0.0 {
                    continue; // the onset and the clamp: the Jacobian jumps there
                }
                let x0 = [s.x, s.y, s.vx, s.vy];
                let h = [1e-10, 1e-10, 1e-7, 1e-7];
                let scale = fj.force[0].abs().max(fj.force[1].abs());
                for j in 0..4 {
                    let at = |sign: f64| {
                        let mut x = x0;
                        x[j] += sign * h[j];
                        let s = JournalState {
                            x: x[0],
                            y: x[1],
                            vx: x[2],
                            vy: x[3],
                        };
                        law.force(&s, speed).unwrap()
                    };
                    let (fp, fm) = (at(1.0), at(-1.0));
                    for i in 0..2 {
                        let fd = (fp[i] - fm[i]) / (2.0 * h[j]);
                        // central differences: error ~ h^2 f''' plus rounding scale eps / h
                        let tol = 1e-6 * (fd.abs() + fj.jac[i][j].abs()) + 1e-12 * scale / h[j];
                        assert!(
                            (fd - fj.jac[i][j]).abs() <= tol,
                            "{law:?} d F{i}/d s{j}: {} vs {fd} at {s:?}",
                            fj.jac[i][j]
                        );
                    }
                }
                checked += 1;
            }
        }
        assert!(checked > 300, "{checked} states in contact checked");
    }

    #[test]
    fn apart_there_is_no_force() {
        for law in laws() {
            let s = JournalState {
                x: 1e-5 + 1.9e-4,
                y: -2e-5,
                vx: -1.0,
                vy: 2.0,
            };
            let (fj, st) = law.evaluate(&s, 500.0).unwrap();
            assert_eq!(fj, ForceJacobian::default());
            assert!((st.penetration + 1e-5).abs() < 1e-15);
        }
    }

    #[test]
    fn a_static_penetration_gives_the_penalty_force_along_the_normal() {
        // journal pressed against the ring at rest, at 30 degrees from the offset centre
        let ang = 30f64.to_radians();
        for m in [1.0, 1.5] {
            let law = ContactLaw::new(&params(ContactDamping::Linear { damping: 1e3 }, m)).unwrap();
            let pen = 1e-5;
            let s = JournalState {
                x: 1e-5 + (2e-4 + pen) * ang.cos(),
                y: -2e-5 + (2e-4 + pen) * ang.sin(),
                vx: 0.0,
                vy: 0.0,
            };
            let (fj, st) = law.evaluate(&s, 0.0).unwrap();
            let expect = 5e7 * pen.powf(m);
            assert!((st.normal_force - expect).abs() <= 1e-9 * expect);
            assert!((fj.force[0] + expect * ang.cos()).abs() <= 1e-9 * expect);
            assert!((fj.force[1] + expect * ang.sin()).abs() <= 1e-9 * expect);
            assert_eq!(st.slip_velocity, 0.0);
        }
    }

    #[test]
    fn friction_opposes_the_slip_and_saturates_at_mu_times_the_normal_force() {
        let law = ContactLaw::new(&params(ContactDamping::None, 1.0)).unwrap();
        // contact at the ring's top (n = +y, t = -x): positive rotation slips towards -x
        let s = JournalState {
            x: 1e-5,
            y: -2e-5 + 2.1e-4,
            vx: 0.0,
            vy: 0.0,
        };
        let (fj, st) = law.evaluate(&s, 100.0).unwrap(); // v_s = 1 m/s = 1000 v_stick
        assert!((st.slip_velocity - 1.0).abs() < 1e-12);
        let fnorm = 5e7 * 1e-5;
        assert!((st.normal_force - fnorm).abs() < 1e-9 * fnorm);
        // friction on the journal along -t = +x, |F_t| = mu F_n
        assert!((fj.force[0] - 0.2 * fnorm).abs() < 1e-9 * fnorm);
        assert!((fj.force[1] + fnorm).abs() < 1e-9 * fnorm);
        // a journal sliding on the ring against the rotation at its surface speed: no slip
        let rolling = JournalState {
            vx: 100.0 * 0.01,
            ..s
        };
        let (fj, st) = law.evaluate(&rolling, 100.0).unwrap();
        assert!(st.slip_velocity.abs() < 1e-12 && fj.force[0].abs() < 1e-9 * fnorm);
    }

    #[test]
    fn hunt_crossley_is_continuous_at_touch_and_never_pulls() {
        let law =
            ContactLaw::new(&params(ContactDamping::HuntCrossley { alpha: 0.8 }, 1.5)).unwrap();
        let at = |pen: f64, rate: f64| {
            let s = JournalState {
                x: 1e-5 + 2e-4 + pen,
                y: -2e-5,
                vx: rate,
                vy: 0.0,
            };
            law.evaluate(&s, 0.0).unwrap().1.normal_force
        };
        // approaching at 0.1 m/s: the force vanishes with the penetration
        assert!(at(1e-12, 0.1) < 1e-6);
        // leaving faster than 1/alpha: no pull
        assert_eq!(at(1e-5, -2.0), 0.0);
        // a linear damper clamps too
        let lin = ContactLaw::new(&params(ContactDamping::Linear { damping: 1e6 }, 1.0)).unwrap();
        let s = JournalState {
            x: 1e-5 + 2e-4 + 1e-6,
            y: -2e-5,
            vx: -1.0,
            vy: 0.0,
        };
        let (fj, st) = lin.evaluate(&s, 0.0).unwrap();
        assert_eq!(st.normal_force, 0.0);
        assert_eq!(fj.force, [0.0, 0.0]);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let good = params(ContactDamping::None, 1.0);
        let cases: Vec<(ContactParams, &str)> = vec![
            (
                ContactParams {
                    clearance: 0.0,
                    ..good
                },
                "clearance",
            ),
            (
                ContactParams {
                    clearance: f64::NAN,
                    ..good
                },
                "clearance",
            ),
            (
                ContactParams {
                    offset: [f64::INFINITY, 0.0],
                    ..good
                },
                "offset[0]",
            ),
            (
                ContactParams {
                    stiffness: -1.0,
                    ..good
                },
                "stiffness",
            ),
            (
                ContactParams {
                    exponent: 0.5,
                    ..good
                },
                "exponent",
            ),
            (
                ContactParams {
                    exponent: f64::NAN,
                    ..good
                },
                "exponent",
            ),
            (
                ContactParams {
                    damping: ContactDamping::Linear { damping: -1.0 },
                    ..good
                },
                "damping",
            ),
            (
                ContactParams {
                    damping: ContactDamping::HuntCrossley { alpha: f64::NAN },
                    ..good
                },
                "alpha",
            ),
            (
                ContactParams {
                    friction: -0.1,
                    ..good
                },
                "friction",
            ),
            (
                ContactParams {
                    stick_velocity: 0.0,
                    ..good
                },
                "stick_velocity",
            ),
            (
                ContactParams {
                    surface_radius: -1.0,
                    ..good
                },
                "surface_radius",
            ),
        ];
        for (p, field) in cases {
            match ContactLaw::new(&p) {
                Err(Error::InvalidModel { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }

    #[test]
    fn non_finite_states_are_errors_not_nan() {
        let law = ContactLaw::new(&params(ContactDamping::None, 1.0)).unwrap();
        let s = JournalState {
            x: f64::NAN,
            ..Default::default()
        };
        assert!(matches!(
            law.evaluate(&s, 0.0),
            Err(Error::InvalidState { .. })
        ));
        // a penetration so deep that k p^m overflows
        let huge = ContactLaw::new(&ContactParams {
            stiffness: 1e300,
            exponent: 3.0,
            ..params(ContactDamping::None, 1.0)
        })
        .unwrap();
        let deep = JournalState {
            x: 1e3,
            ..Default::default()
        };
        assert!(matches!(
            huge.evaluate(&deep, 0.0),
            Err(Error::InvalidState { .. })
        ));
    }
}
