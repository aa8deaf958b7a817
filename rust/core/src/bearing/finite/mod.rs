//! Finite-length journal bearing: the 2-D Reynolds equation on (theta, z) with the wedge and
//! squeeze terms of the moving journal, Newtonian or magnetorheological film, Gumbel or Reynolds
//! (Swift-Stieber) cavitation, optional axial supply grooves; the exact Jacobian of the discrete
//! force; and a precomputed force table for the time loop.
//!
//! * [`spec`]: the serialisable description [`FiniteBearingSpec`] and its validation.
//! * [`grid`]: the finite-volume grid on the half bearing (mid-plane symmetry) and its banded
//!   (folded periodic) ordering; [`band`]: the banded Cholesky factorization.
//! * [`reynolds`]: the discrete problem, the cavitation solvers and the adjoint sensitivities.
//! * [`table`]: the force table over the reduced state (eccentricity ratio, angle between the
//!   eccentricity and the squeeze-wedge vector), bicubic Hermite; [`cache`]: the tables kept
//!   in memory by key and cached on disk, read only when safe; [`batch`]:
//!   up to four bearings evaluated together through their tables (for the time loop).
//!
//! The equations are in `docs/physics.md` (section "Finite-length bearings").

pub mod band;
pub mod batch;
pub mod cache;
pub mod grid;
pub mod reynolds;
pub mod separable;
pub mod spec;
pub mod table;

#[cfg(test)]
mod tests;

use std::path::PathBuf;
use std::sync::Arc;

use super::mr::{check_current, MrBearing, Operating};
use super::{at_nominal_current, check_finite, check_state, Bearing, ForceJacobian, JournalState};
use crate::error::Result;
pub use cache::{cache_stats, take_cache_warnings, CacheStats};
use grid::Grid;
use reynolds::{Film, Problem, Raw};
pub use spec::{AxialGroove, Cavitation, FiniteBearingSpec, FiniteMrSpec, TableChoice, TableSpec};
use table::ForceTable;

/// Where the force table is cached.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cache {
    /// `$MRROTOR_CACHE_DIR`, else `$XDG_CACHE_HOME/mrrotor`, else `$HOME/.cache/mrrotor`.
    Default,
    /// This directory.
    Dir(PathBuf),
    /// Build a fresh table, kept by this bearing only (no memory or disk cache).
    Off,
}

impl Cache {
    fn dir(&self) -> Option<PathBuf> {
        match self {
            Cache::Off => None,
            Cache::Dir(d) => Some(d.clone()),
            Cache::Default => {
                let env = |k: &str| {
                    std::env::var_os(k)
                        .filter(|v| !v.is_empty())
                        .map(PathBuf::from)
                };
                env("MRROTOR_CACHE_DIR")
                    .or_else(|| env("XDG_CACHE_HOME").map(|d| d.join("mrrotor")))
                    .or_else(|| env("HOME").map(|d| d.join(".cache").join("mrrotor")))
            }
        }
    }
}

/// Finite-length film bearing (see the module docs).
#[derive(Debug, Clone)]
pub struct FiniteBearing {
    pub spec: FiniteBearingSpec,
    grid: Arc<Grid>,
    modes: Arc<separable::AxialModes>,
    /// theta lines inside the grooves
    fixed_lines: Vec<usize>,
    /// dimensionless supply pressure
    supply: f64,
    /// force scale 12 mu R^4 / c^3 (N per m/s of A, B)
    kf: f64,
    mr: Option<MrBearing>,
    table: Option<Arc<ForceTable>>,
}

impl FiniteBearing {
    /// Validate the spec and set the bearing up; a force table (when asked for) is loaded from
    /// or written to the default cache.
    pub fn new(spec: &FiniteBearingSpec) -> Result<Self> {
        Self::with_cache(spec, &Cache::Default)
    }

    /// As [`FiniteBearing::new`] with an explicit table cache (tables of the same key are shared
    /// in memory whatever the folder, except with [`Cache::Off`]).
    pub fn with_cache(spec: &FiniteBearingSpec, cache: &Cache) -> Result<Self> {
        let mut b = Self::direct(spec)?;
        if let Some(t) = spec.table_spec() {
            b.table = Some(match cache {
                Cache::Off => Arc::new(ForceTable::build(&b, &t)?),
                _ => cache::table(&b, &t, cache.dir().as_deref())?,
            });
        }
        Ok(b)
    }

    /// The bearing without its table (every force solves the film).
    pub fn direct(spec: &FiniteBearingSpec) -> Result<Self> {
        spec.validate()?;
        let grid = Arc::new(Grid::new(
            spec.n_theta,
            spec.n_z,
            0.5 * spec.length / spec.radius,
        ));
        let modes = Arc::new(separable::AxialModes::new(&grid));
        let mut fixed_lines: Vec<usize> = spec
            .grooves
            .iter()
            .flat_map(|g| spec::groove_nodes(g, spec.n_theta))
            .collect();
        fixed_lines.sort_unstable();
        fixed_lines.dedup();
        let (r, c, mu) = (spec.radius, spec.clearance, spec.viscosity);
        let scale = 6.0 * mu * r * r / (c * c * c);
        let kf = 2.0 * scale * r * r;
        if !(kf.is_finite() && kf > 0.0) {
            return Err(crate::Error::invalid(
                "viscosity",
                mu,
                format!("{}: mu R^4 / c^3 is not representable", spec.name()),
            ));
        }
        let mr = match &spec.mr {
            Some(m) => Some(MrBearing::new(&spec.mr_spec(m))?),
            None => None,
        };
        Ok(Self {
            spec: spec.clone(),
            grid,
            modes,
            fixed_lines,
            supply: spec.supply_pressure / scale,
            kf,
            mr,
            table: None,
        })
    }

    /// The force table, when the spec asks for one.
    pub fn table(&self) -> Option<&ForceTable> {
        self.table.as_deref()
    }

    /// True when every force inside the table comes from the table: a table and no MR film
    /// (whose current may change), the bearings [`batch::TableBatch`] evaluates together.
    pub fn batchable(&self) -> bool {
        self.table.is_some() && self.mr.is_none()
    }

    /// Messages about the validity of the model (none so far: the finite film has no L/D limit).
    pub fn warnings(&self) -> Vec<String> {
        Vec::new()
    }

    /// The discrete problem at this speed and the nominal current for a journal at eccentricity
    /// `e` (m).
    fn problem(&self, speed: f64, e: f64) -> Problem<'_> {
        self.problem_at(
            Operating {
                speed,
                current: self.nominal_current(),
            },
            e,
        )
    }

    /// The discrete problem at an operating point (speed rad/s, coil current A) for a journal at
    /// eccentricity `e` (m; the MR yield zone is found over the film thicknesses c - e..c + e).
    fn problem_at(&self, op: Operating, e: f64) -> Problem<'_> {
        let film = match &self.mr {
            Some(law) => match law.zone(op, e.min(self.spec.clearance)) {
                Some(zone) => Film::Mr {
                    law,
                    zone,
                    op,
                    clearance: self.spec.clearance,
                },
                None => Film::Newtonian,
            },
            None => Film::Newtonian,
        };
        Problem {
            grid: &self.grid,
            modes: &self.modes,
            cavitation: self.spec.cavitation,
            fixed_lines: &self.fixed_lines,
            supply: self.supply,
            film,
        }
    }

    /// Solve the film in the reduced variables (X = x / c, Y = y / c, A, B in m/s).
    pub(crate) fn solve_reduced(
        &self,
        xx: f64,
        yy: f64,
        a: f64,
        b: f64,
        speed: f64,
    ) -> Result<Raw> {
        let pb = self.problem(speed, self.spec.clearance * xx.hypot(yy));
        reynolds::with_workspace(|ws| reynolds::solve(&pb, xx, yy, a, b, ws, None))
    }

    /// Film force and Jacobian by a direct solve at the nominal current (no table, no magnetic
    /// pull).
    pub fn film_direct(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        self.film_direct_at(
            s,
            Operating {
                speed,
                current: self.nominal_current(),
            },
        )
    }

    /// Film force and Jacobian by a direct solve at the operating point (no table, no magnetic
    /// pull).
    pub fn film_direct_at(&self, s: &JournalState, op: Operating) -> Result<ForceJacobian> {
        let c = self.spec.clearance;
        check_state(|| self.name(), s, op.speed, c)?;
        let (a, b) = squeeze_wedge(s, op.speed);
        let (xx, yy) = (s.x / c, s.y / c);
        let pb = self.problem_at(op, c * xx.hypot(yy));
        let raw = reynolds::with_workspace(|ws| reynolds::solve(&pb, xx, yy, a, b, ws, None))?;
        Ok(self.to_physical(&raw, op.speed))
    }

    /// Reduced result to the force on the journal and its Jacobian in (x, y, vx, vy).
    pub(crate) fn to_physical(&self, r: &Raw, om: f64) -> ForceJacobian {
        let k = -self.kf;
        let ic = 1.0 / self.spec.clearance;
        let mut fj = ForceJacobian::default();
        for i in 0..2 {
            fj.force[i] = k * r.phi[i];
            fj.jac[i] = [
                k * (r.d_x[i] * ic - om * r.d_b[i]),
                k * (r.d_y[i] * ic + om * r.d_a[i]),
                2.0 * k * r.d_a[i],
                2.0 * k * r.d_b[i],
            ];
        }
        fj
    }

    /// Gauge pressure field (Pa) on the grid of the half bearing: `p[i][j]` at
    /// theta_i = 2 pi i / n_theta and z_j = j L / n_z (z = 0 at the mid-plane; z = L/2, where
    /// p = 0, is included). For the Gumbel film negative values are set to zero.
    pub fn pressure_field(&self, s: &JournalState, speed: f64) -> Result<Vec<Vec<f64>>> {
        let c = self.spec.clearance;
        check_state(|| self.name(), s, speed, c)?;
        let (a, b) = squeeze_wedge(s, speed);
        let pb = self.problem(speed, s.x.hypot(s.y));
        let mut p = Vec::new();
        reynolds::with_workspace(|ws| {
            reynolds::solve(&pb, s.x / c, s.y / c, a, b, ws, Some(&mut p))
        })?;
        let (r, mu) = (self.spec.radius, self.spec.viscosity);
        let scale = 6.0 * mu * r * r / (c * c * c);
        let g = &self.grid;
        Ok((0..g.n_theta)
            .map(|i| {
                (0..=g.nzh)
                    .map(|j| {
                        if j == g.nzh {
                            0.0
                        } else {
                            scale * p[g.idx(i, j)].max(0.0)
                        }
                    })
                    .collect()
            })
            .collect())
    }

    /// Add the magnetic pull at the coil current `current` (A).
    fn pull(&self, fj: &mut ForceJacobian, s: &JournalState, current: f64) {
        if let Some(law) = &self.mr {
            let p = law.magnetic_pull_at(s.x, s.y, current);
            for i in 0..2 {
                fj.force[i] += p.force[i];
                for j in 0..2 {
                    fj.jac[i][j] += p.jac[i][j];
                }
            }
        }
    }
}

/// A = 2 vx + Omega y, B = 2 vy - Omega x: the right-hand side of the Reynolds equation
/// (squeeze and wedge) is -(A cos theta + B sin theta) / 2.
#[inline(always)]
pub(crate) fn squeeze_wedge(s: &JournalState, om: f64) -> (f64, f64) {
    (2.0 * s.vx + om * s.y, 2.0 * s.vy - om * s.x)
}

impl Bearing for FiniteBearing {
    fn clearance(&self) -> f64 {
        self.spec.clearance
    }
    fn force_jacobian(&self, s: &JournalState, speed: f64) -> Result<ForceJacobian> {
        at_nominal_current(self, s, speed)
    }
    fn name(&self) -> String {
        self.spec.name()
    }
    fn is_current_driven(&self) -> bool {
        self.mr.is_some()
    }
    fn as_table_batchable(&self) -> Option<&FiniteBearing> {
        self.batchable().then_some(self)
    }
    fn nominal_current(&self) -> f64 {
        self.mr.as_ref().map_or(0.0, |law| law.nominal_current())
    }
    /// The table holds the film at the nominal current only (an MR film is tabulable when its
    /// nominal current gives no yield stress and no pull): at any other current the film is
    /// solved directly, with the yield zone, viscosity and pull of that current.
    fn force_jacobian_at(&self, s: &JournalState, op: Operating) -> Result<ForceJacobian> {
        let c = self.spec.clearance;
        if self.mr.is_some() {
            check_current(|| self.name(), op.current)?;
        }
        let e = check_state(|| self.name(), s, op.speed, c)?;
        let table = self
            .table
            .as_deref()
            .filter(|_| op.current == self.nominal_current());
        let mut fj =
            match table.and_then(|t| t.eval(s.x / c, s.y / c, e / c, squeeze_wedge(s, op.speed))) {
                Some(r) => self.to_physical(&r, op.speed),
                None => self.film_direct_at(s, op)?,
            };
        self.pull(&mut fj, s, op.current);
        check_finite(|| self.name(), s, fj)
    }
}
