//! Integrator options and their validation. Every option that sizes memory or a loop is bounded
//! here, so that a bad value is an [`Error::InvalidModel`] naming it, never a hang or an
//! allocation failure.

use super::current::CurrentSchedule;
use crate::error::{Error, Result};

/// When to refactorize K_hat during a speed change. Accuracy does not depend on it (the speed
/// difference is iterated exactly, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Refactorization {
    /// Whenever the speed differs from the factorized one.
    EveryChange,
    /// When `|w - speed_f| > tol * max(|w|, |speed_f|, 1 rad/s)`.
    RelativeSpeedChange(f64),
}

/// How the linear part of a step is stored and solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearAlgebra {
    /// Dense solution operators below [`BAND_CROSSOVER_DOF`] DOFs, band factors from there on
    /// (the crossover measured on the size sweep of `benches/newmark.rs`, see
    /// docs/performance.md).
    #[default]
    Auto,
    /// Dense solution operators K_hat^-1 [M, D] (n x 2n): a step costs O(n^2); at most
    /// [`DENSE_MAX_DOF`] DOFs.
    Dense,
    /// The band LU of K_hat in a bandwidth-reducing order, products and solves in the band: a
    /// step costs O(n b).
    Band,
}

/// Below this many DOFs [`LinearAlgebra::Auto`] uses dense operators.
pub const BAND_CROSSOVER_DOF: usize = 100;
/// Largest model for [`LinearAlgebra::Dense`] (its operators take 16 n^2 bytes: 400 MB here).
pub const DENSE_MAX_DOF: usize = 5000;

impl LinearAlgebra {
    /// True when a model of `n` DOFs uses the band path.
    pub fn banded(self, n: usize) -> bool {
        match self {
            LinearAlgebra::Auto => n >= BAND_CROSSOVER_DOF,
            LinearAlgebra::Dense => false,
            LinearAlgebra::Band => true,
        }
    }
}

/// What to record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Recorded DOF indices; `None` = all.
    pub dofs: Option<Vec<usize>>,
    /// Keep every k-th step (k >= 1); step 0 (the initial state) is always kept.
    pub decimation: usize,
    /// Also record the velocities of the recorded DOFs.
    pub velocities: bool,
    /// Also record the nonlinear bearing forces on the journal (Fx, Fy per bearing, N).
    pub bearing_forces: bool,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            dofs: None,
            decimation: 1,
            velocities: false,
            bearing_forces: false,
        }
    }
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct NewmarkOptions {
    /// Newton increment tolerance relative to the bearing clearance (default 1e-10).
    pub newton_rel_tol: f64,
    /// Newton residual tolerance relative to the clearance (default 1e-8: the residual is
    /// J dq and J = I - S dF can be large for stiff films).
    pub residual_rel_tol: f64,
    /// Newton iterations (force evaluations) per attempt (default 20, at most [`MAX_ITER`]).
    pub max_iter: usize,
    /// Maximum number of local step halvings on failure (default 6, i.e. down to dt/64; at most
    /// [`MAX_HALVINGS`]).
    pub max_halvings: u32,
    pub refactorization: Refactorization,
    /// Passes of the speed-difference fixed point per step (default 20, at most [`MAX_ITER`]).
    pub max_speed_passes: usize,
    /// Length scale (m) replacing the clearance for bearings without one (linear laws) and for
    /// the speed-pass tolerance of models without nonlinear bearings (default 1e-3 m).
    pub reference_length: f64,
    /// |q| beyond this (m or rad) stops the run as diverged (default 1 m).
    pub divergence_limit: f64,
    /// Newton iterates are kept below this eccentricity ratio (default 0.999).
    pub max_eccentricity_ratio: f64,
    /// Spectral radius at infinite step of the generalized-alpha method (Chung & Hulbert 1993),
    /// in [0, 1]. 1 (the default) is exactly Newmark's average acceleration (no numerical
    /// dissipation); smaller values damp the modes with w dt >> 1 (stiff films next to light
    /// nodes) and keep second-order accuracy. See the module docs.
    pub rho_inf: f64,
    pub record: RecordOptions,
    /// Largest number of recorded values (all series together, times included) a run may
    /// allocate (default 2^28, i.e. 2 GiB of f64): a longer record is refused up front.
    pub max_record_values: usize,
    /// Call the progress callback when this much wall time (s) has passed since the last call
    /// (default 0.1 s; infinite: never by time).
    pub callback_interval: f64,
    /// Also call the progress callback every this many steps (0, the default: no step bound).
    pub callback_every: usize,
    /// Largest number of steps of one run (default 2^32): a longer run is refused up front.
    pub max_steps: usize,
    /// Dense or band linear algebra (default: by model size).
    pub linear_algebra: LinearAlgebra,
    /// Coil-current schedule per nonlinear bearing, in the order of the model's nonlinear
    /// bearings (`None` or missing entries: the bearing's nominal current). Only current-driven
    /// laws (MR films) may have one.
    pub currents: Vec<Option<CurrentSchedule>>,
    /// Keep the factors of the condensed Newton matrix I - S dF from an earlier iteration of
    /// the same attempt when the last increment of every bearing was below
    /// [`CHORD_INCREMENT`] times its clearance and not limited (a chord step: its contraction
    /// factor is of the order of that ratio, and the converged result agrees with the full
    /// Newton iteration to the tolerance). Default true; false refactors every iteration.
    pub newton_chord: bool,
    /// Evaluate the short bearings of the model in groups of up to four
    /// ([`crate::bearing::short::ShortBatch`], one straight-line body over SIMD lanes), and
    /// likewise the finite bearings on force tables
    /// ([`crate::bearing::finite::batch::TableBatch`]), instead of one by one through the
    /// bearing trait. A batch differs from the scalar law only by its atan2 (within 4 ulp of
    /// libm's), so results agree to rounding. Default true.
    pub batch_bearings: bool,
}

/// Largest last increment, relative to the clearance, after which a Newton iteration keeps the
/// earlier factors (see [`NewmarkOptions::newton_chord`]).
pub const CHORD_INCREMENT: f64 = 1e-6;

/// Upper bound of `max_iter` and `max_speed_passes`.
pub const MAX_ITER: usize = 1000;
/// Upper bound of `max_halvings` (dt / 2^20).
pub const MAX_HALVINGS: u32 = 20;

impl Default for NewmarkOptions {
    fn default() -> Self {
        NewmarkOptions {
            newton_rel_tol: 1e-10,
            residual_rel_tol: 1e-8,
            max_iter: 20,
            max_halvings: 6,
            refactorization: Refactorization::RelativeSpeedChange(1e-2),
            max_speed_passes: 20,
            reference_length: 1e-3,
            divergence_limit: 1.0,
            max_eccentricity_ratio: 0.999,
            rho_inf: 1.0,
            record: RecordOptions::default(),
            max_record_values: 1 << 28,
            callback_interval: 0.1,
            callback_every: 0,
            max_steps: 1 << 32,
            linear_algebra: LinearAlgebra::Auto,
            currents: Vec::new(),
            newton_chord: true,
            batch_bearings: true,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, v, "must be finite and > 0"))
    }
}

fn count(field: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(Error::invalid(field, v, format!("must be in {lo}..={hi}")))
    }
}

impl NewmarkOptions {
    /// Check every option (the DOF indices of `record.dofs` are checked against the model by the
    /// integrator).
    pub fn validate(&self) -> Result<()> {
        positive("newton_rel_tol", self.newton_rel_tol)?;
        positive("residual_rel_tol", self.residual_rel_tol)?;
        count("max_iter", self.max_iter, 1, MAX_ITER)?;
        if self.max_halvings > MAX_HALVINGS {
            return Err(Error::invalid(
                "max_halvings",
                self.max_halvings,
                format!("must be <= {MAX_HALVINGS}"),
            ));
        }
        if let Refactorization::RelativeSpeedChange(tol) = self.refactorization {
            if !(tol.is_finite() && tol >= 0.0) {
                return Err(Error::invalid(
                    "refactorization",
                    tol,
                    "the relative speed change must be finite and >= 0",
                ));
            }
        }
        count("max_speed_passes", self.max_speed_passes, 1, MAX_ITER)?;
        positive("reference_length", self.reference_length)?;
        positive("divergence_limit", self.divergence_limit)?;
        if !(self.max_eccentricity_ratio > 0.0 && self.max_eccentricity_ratio < 1.0) {
            return Err(Error::invalid(
                "max_eccentricity_ratio",
                self.max_eccentricity_ratio,
                "must be in (0, 1)",
            ));
        }
        if !(0.0..=1.0).contains(&self.rho_inf) {
            return Err(Error::invalid("rho_inf", self.rho_inf, "must be in [0, 1]"));
        }
        if self.record.decimation == 0 {
            return Err(Error::invalid("record.decimation", 0, "must be >= 1"));
        }
        if self.max_record_values == 0 {
            return Err(Error::invalid("max_record_values", 0, "must be >= 1"));
        }
        if self.callback_interval.is_nan() || self.callback_interval < 0.0 {
            return Err(Error::invalid(
                "callback_interval",
                self.callback_interval,
                "must be >= 0 s (infinite: never)",
            ));
        }
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", 0, "must be >= 1"));
        }
        for (i, c) in self.currents.iter().enumerate() {
            if let Some(c) = c {
                c.validate()
                    .map_err(|e| e.within(&format!("currents[{i}].")))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(o: NewmarkOptions) -> String {
        match o.validate() {
            Err(Error::InvalidModel { field, .. }) => field,
            r => panic!("{r:?}"),
        }
    }

    #[test]
    fn every_bound_names_its_field() {
        NewmarkOptions::default().validate().unwrap();
        let d = NewmarkOptions::default;
        assert_eq!(
            field_of(NewmarkOptions {
                max_halvings: 21,
                ..d()
            }),
            "max_halvings"
        );
        assert_eq!(field_of(NewmarkOptions { max_iter: 0, ..d() }), "max_iter");
        assert_eq!(
            field_of(NewmarkOptions {
                max_iter: 1001,
                ..d()
            }),
            "max_iter"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                max_speed_passes: 0,
                ..d()
            }),
            "max_speed_passes"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                newton_rel_tol: 0.0,
                ..d()
            }),
            "newton_rel_tol"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                residual_rel_tol: f64::NAN,
                ..d()
            }),
            "residual_rel_tol"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                reference_length: -1.0,
                ..d()
            }),
            "reference_length"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                divergence_limit: f64::INFINITY,
                ..d()
            }),
            "divergence_limit"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                max_eccentricity_ratio: 1.0,
                ..d()
            }),
            "max_eccentricity_ratio"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                rho_inf: 1.5,
                ..d()
            }),
            "rho_inf"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                rho_inf: f64::NAN,
                ..d()
            }),
            "rho_inf"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                callback_interval: -1.0,
                ..d()
            }),
            "callback_interval"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                max_steps: 0,
                ..d()
            }),
            "max_steps"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                refactorization: Refactorization::RelativeSpeedChange(f64::NAN),
                ..d()
            }),
            "refactorization"
        );
        let rec = |r: RecordOptions| NewmarkOptions { record: r, ..d() };
        assert_eq!(
            field_of(rec(RecordOptions {
                decimation: 0,
                ..Default::default()
            })),
            "record.decimation"
        );
        assert_eq!(
            field_of(NewmarkOptions {
                max_record_values: 0,
                ..d()
            }),
            "max_record_values"
        );
        // the extremes allowed
        NewmarkOptions {
            max_halvings: 20,
            max_iter: 1000,
            rho_inf: 0.0,
            callback_interval: f64::INFINITY,
            ..d()
        }
        .validate()
        .unwrap();
    }
}
