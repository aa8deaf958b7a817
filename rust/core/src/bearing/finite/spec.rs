//! The validation and derived constants of a finite-length film bearing (its serialisable
//! description is the model's, [`crate::model::finite`]).

use std::f64::consts::TAU;

use crate::error::{Error, Result};
use crate::model::finite::{default_n_theta, default_n_z};
pub use crate::model::finite::{
    AxialGroove, Cavitation, FiniteBearingSpec, FiniteMrSpec, TableChoice, TableSpec,
};
use crate::model::MrBearingSpec;

/// Fewest cells around the bearing: coarser grids cannot resolve the pressure peak.
pub const MIN_THETA_CELLS: usize = 16;
/// Most cells around the bearing.
pub const MAX_THETA_CELLS: usize = 2048;
/// Fewest axial intervals over the full length (an even number; the mid-plane is a grid line).
pub const MIN_AXIAL_INTERVALS: usize = 4;
/// Most axial intervals over the full length.
pub const MAX_AXIAL_INTERVALS: usize = 512;
/// Bound on the banded factor (number of stored entries), about 128 MB of f64.
pub const MAX_BAND_ENTRIES: usize = 16_000_000;

/// Fewest / most table nodes per axis.
pub const TABLE_POINTS: (usize, usize) = (8, 1024);

impl FiniteBearingSpec {
    /// A plain Newtonian bearing on the default 72 x 24 grid with Reynolds cavitation and direct
    /// solves (no table).
    pub fn plain(node: usize, radius: f64, length: f64, clearance: f64, viscosity: f64) -> Self {
        Self {
            node,
            radius,
            length,
            clearance,
            viscosity,
            n_theta: default_n_theta(),
            n_z: default_n_z(),
            cavitation: Cavitation::default(),
            grooves: Vec::new(),
            supply_pressure: 0.0,
            mr: None,
            table: TableChoice::Off,
            support: None,
        }
    }

    /// Human-readable name used in error messages.
    pub fn name(&self) -> String {
        format!("finite bearing at node {}", self.node)
    }

    /// Check every field; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        let who = self.name();
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    field,
                    v,
                    format!("{who}: must be finite and > 0"),
                ))
            }
        };
        positive("radius", self.radius)?;
        positive("length", self.length)?;
        positive("clearance", self.clearance)?;
        positive("viscosity", self.viscosity)?;
        if self.clearance >= self.radius {
            return Err(Error::invalid(
                "clearance",
                self.clearance,
                format!("{who}: must be smaller than the radius {}", self.radius),
            ));
        }
        if !(MIN_THETA_CELLS..=MAX_THETA_CELLS).contains(&self.n_theta) {
            return Err(Error::invalid(
                "n_theta",
                self.n_theta,
                format!("{who}: must lie in {MIN_THETA_CELLS}..={MAX_THETA_CELLS} (a coarser grid cannot resolve the film)"),
            ));
        }
        if !(MIN_AXIAL_INTERVALS..=MAX_AXIAL_INTERVALS).contains(&self.n_z)
            || !self.n_z.is_multiple_of(2)
        {
            return Err(Error::invalid(
                "n_z",
                self.n_z,
                format!(
                    "{who}: must be even and lie in {MIN_AXIAL_INTERVALS}..={MAX_AXIAL_INTERVALS}"
                ),
            ));
        }
        let nzh = self.n_z / 2;
        let band = self.n_theta * nzh * (2 * nzh + 1);
        if band > MAX_BAND_ENTRIES {
            return Err(Error::invalid(
                "n_z",
                self.n_z,
                format!(
                    "{who}: the grid {} x {} needs {band} factor entries (> {MAX_BAND_ENTRIES})",
                    self.n_theta, self.n_z
                ),
            ));
        }
        if !(self.supply_pressure.is_finite() && self.supply_pressure >= 0.0) {
            return Err(Error::invalid(
                "supply_pressure",
                self.supply_pressure,
                format!("{who}: must be finite and >= 0"),
            ));
        }
        let dtheta = TAU / self.n_theta as f64;
        let mut covered = 0;
        for (k, g) in self.grooves.iter().enumerate() {
            if !g.angle.is_finite() {
                return Err(Error::invalid(
                    format!("grooves[{k}].angle"),
                    g.angle,
                    format!("{who}: must be finite"),
                ));
            }
            if !(g.width.is_finite() && g.width > 0.0 && g.width < TAU) {
                return Err(Error::invalid(
                    format!("grooves[{k}].width"),
                    g.width,
                    format!("{who}: must lie in (0, 2 pi)"),
                ));
            }
            let n = groove_nodes(g, self.n_theta).count();
            if n == 0 {
                return Err(Error::invalid(
                    format!("grooves[{k}].width"),
                    g.width,
                    format!("{who}: covers no grid line (grid spacing {dtheta:.4} rad): refine n_theta or widen the groove"),
                ));
            }
            covered += n;
        }
        if covered + 2 > self.n_theta {
            return Err(Error::invalid(
                "grooves",
                self.grooves.len(),
                format!("{who}: the grooves cover (nearly) the whole film"),
            ));
        }
        if let Some(m) = &self.mr {
            // The MR constitutive checks are those of the short MR bearing.
            crate::bearing::mr::MrBearing::new(&self.mr_spec(m)).map_err(|e| e.within("mr."))?;
        }
        if let TableChoice::Table(t) = &self.table {
            if !self.tabulable() {
                return Err(Error::invalid(
                    "table",
                    "a table",
                    format!("{who}: the force table needs a Newtonian film without grooves (an MR film with current or magnetic pull is not): its reduced variables use rotational invariance and the linear viscosity; use \"auto\" or \"off\""),
                ));
            }
            let (lo, hi) = TABLE_POINTS;
            if !(lo..=hi).contains(&t.eccentricity_points) {
                return Err(Error::invalid(
                    "table.eccentricity_points",
                    t.eccentricity_points,
                    format!("{who}: must lie in {lo}..={hi}"),
                ));
            }
            if !(lo..=hi).contains(&t.angle_points) {
                return Err(Error::invalid(
                    "table.angle_points",
                    t.angle_points,
                    format!("{who}: must lie in {lo}..={hi}"),
                ));
            }
            if !(t.max_eccentricity.is_finite()
                && t.max_eccentricity > 0.0
                && t.max_eccentricity <= 0.995)
            {
                return Err(Error::invalid(
                    "table.max_eccentricity",
                    t.max_eccentricity,
                    format!("{who}: must lie in (0, 0.995]"),
                ));
            }
        }
        Ok(())
    }

    /// Whether the film is Newtonian without grooves, so that one reduced table describes it: no
    /// MR film, or one with neither yield stress (no current or a zero yield coefficient) nor
    /// magnetic pull.
    pub fn tabulable(&self) -> bool {
        let inert = |m: &FiniteMrSpec| {
            let no_field = m.current == 0.0 || m.turns == 0.0;
            no_field || (m.yield_coefficient == 0.0 && m.permeability == 0.0)
        };
        self.grooves.is_empty() && self.mr.as_ref().is_none_or(inert)
    }

    /// The table the bearing uses, if any (`"auto"` resolved).
    pub fn table_spec(&self) -> Option<TableSpec> {
        match self.table {
            TableChoice::Auto => self.tabulable().then(TableSpec::default),
            TableChoice::Off => None,
            TableChoice::Table(t) => Some(t),
        }
    }

    /// The short MR bearing with the same geometry and film (its constitutive laws and pull).
    pub(crate) fn mr_spec(&self, m: &FiniteMrSpec) -> MrBearingSpec {
        MrBearingSpec {
            node: self.node,
            support: None,
            radius: self.radius,
            length: self.length,
            clearance: self.clearance,
            viscosity: self.viscosity,
            current: m.current,
            turns: m.turns,
            plastic_viscosity_ratio: m.plastic_viscosity_ratio,
            yield_law: m.yield_law,
            yield_coefficient: m.yield_coefficient,
            yield_exponent: m.yield_exponent,
            yield_saturation: m.yield_saturation,
            permeability: m.permeability,
            mmf: m.mmf,
            circuit: None,
        }
    }
}

/// Grid lines theta_i = 2 pi i / n inside a groove (|theta_i - angle| <= width / 2, wrapped).
pub(crate) fn groove_nodes(g: &AxialGroove, n: usize) -> impl Iterator<Item = usize> + '_ {
    let dt = TAU / n as f64;
    (0..n).filter(move |&i| {
        let d = (i as f64 * dt - g.angle).rem_euclid(TAU);
        d.min(TAU - d) <= 0.5 * g.width * (1.0 + 1e-12)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> FiniteBearingSpec {
        FiniteBearingSpec::plain(3, 11.5e-3, 14e-3, 0.42e-3, 0.2)
    }

    #[test]
    fn validate_names_the_field() {
        assert!(base().validate().is_ok());
        type Edit = Box<dyn Fn(&mut FiniteBearingSpec)>;
        let cases: Vec<(&str, Edit)> = vec![
            ("radius", Box::new(|s| s.radius = 0.0)),
            ("length", Box::new(|s| s.length = -1.0)),
            ("clearance", Box::new(|s| s.clearance = f64::NAN)),
            ("clearance", Box::new(|s| s.clearance = 1.0)),
            ("viscosity", Box::new(|s| s.viscosity = f64::INFINITY)),
            ("n_theta", Box::new(|s| s.n_theta = 8)),
            ("n_theta", Box::new(|s| s.n_theta = 100_000)),
            ("n_z", Box::new(|s| s.n_z = 2)),
            ("n_z", Box::new(|s| s.n_z = 25)),
            (
                "n_z",
                Box::new(|s| {
                    s.n_theta = 2048;
                    s.n_z = 512
                }),
            ),
            ("supply_pressure", Box::new(|s| s.supply_pressure = -1.0)),
            (
                "grooves[0].width",
                Box::new(|s| {
                    s.grooves = vec![AxialGroove {
                        angle: 0.0,
                        width: 0.0,
                    }]
                }),
            ),
            (
                "grooves[0].width",
                Box::new(|s| {
                    s.grooves = vec![AxialGroove {
                        angle: 0.05,
                        width: 0.01,
                    }]
                }),
            ),
            (
                "grooves[1].angle",
                Box::new(|s| {
                    s.grooves = vec![
                        AxialGroove {
                            angle: 0.0,
                            width: 0.3,
                        },
                        AxialGroove {
                            angle: f64::NAN,
                            width: 0.3,
                        },
                    ]
                }),
            ),
            (
                "grooves",
                Box::new(|s| {
                    s.grooves = vec![AxialGroove {
                        angle: 0.0,
                        width: 6.2,
                    }]
                }),
            ),
            (
                "table",
                Box::new(|s| {
                    s.table = TableChoice::Table(TableSpec::default());
                    s.grooves = vec![AxialGroove {
                        angle: 1.0,
                        width: 0.3,
                    }]
                }),
            ),
            (
                "table.eccentricity_points",
                Box::new(|s| {
                    s.table = TableChoice::Table(TableSpec {
                        eccentricity_points: 2,
                        ..TableSpec::default()
                    })
                }),
            ),
            (
                "table.angle_points",
                Box::new(|s| {
                    s.table = TableChoice::Table(TableSpec {
                        angle_points: 5000,
                        ..TableSpec::default()
                    })
                }),
            ),
            (
                "table.max_eccentricity",
                Box::new(|s| {
                    s.table = TableChoice::Table(TableSpec {
                        max_eccentricity: 1.0,
                        ..TableSpec::default()
                    })
                }),
            ),
            (
                "mr.current",
                Box::new(|s| {
                    s.mr = Some(FiniteMrSpec::quadratic(f64::NAN, 570.0, 20.0, 1e-10, 0.0))
                }),
            ),
        ];
        for (field, edit) in cases {
            let mut s = base();
            edit(&mut s);
            match s.validate() {
                Err(Error::InvalidModel { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }

    #[test]
    fn serde_defaults() {
        let s: FiniteBearingSpec = serde_json::from_str(
            r#"{"node": 1, "radius": 0.01, "length": 0.01, "clearance": 1e-4, "viscosity": 0.01}"#,
        )
        .unwrap();
        assert_eq!(
            (s.n_theta, s.n_z, s.cavitation),
            (72, 24, Cavitation::Reynolds)
        );
        assert!(s.grooves.is_empty() && s.mr.is_none() && s.table == TableChoice::Auto);
        let t: TableSpec = serde_json::from_str("{}").unwrap();
        assert_eq!(t, TableSpec::default());
        let back: FiniteBearingSpec =
            serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn groove_nodes_wrap() {
        let g = AxialGroove {
            angle: -0.1,
            width: 0.5,
        };
        let n: Vec<usize> = groove_nodes(&g, 72).collect();
        // spacing 5 deg: -0.1 rad +- 0.25 rad covers -20..+5 deg -> nodes 68..71 and 0, 1
        assert_eq!(n, vec![0, 1, 68, 69, 70, 71]);
    }
}
