//! Run options as a user gives them (serde types, unknown fields refused): speed profiles, the
//! options of one simulation and the settings of steady-state points, validated with bounds on
//! everything that sizes memory or loops.

use serde::Deserialize;

use crate::analysis::steady::SteadySettings;
use crate::error::{show, Error, Result};
use crate::integrate::newmark::{NewmarkOptions, RecordOptions};
use crate::integrate::profile::SpeedProfile;
use crate::model::Topology;

/// Most step halvings a failed step may take (dt / 2^20).
pub const MAX_HALVINGS: u32 = 20;
/// Most time steps of one run; a longer run is split into continued runs.
pub const MAX_STEPS: f64 = 1e9;
/// Largest record of one run, bytes.
pub const MAX_RECORD_BYTES: f64 = 4e9;
/// Fewest time steps per revolution at the highest speed.
pub const MIN_STEPS_PER_REV: f64 = 8.0;

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum ProfileKind {
    Constant,
    Ramp,
    Tabulated,
}

/// The fields of every kind of [`SpeedProfile`] (tagged by `kind`), read flat so that a bad
/// value keeps its path (serde's tagged enums buffer their content and lose it).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileFields {
    kind: ProfileKind,
    speed: Option<f64>,
    start_speed: Option<f64>,
    end_speed: Option<f64>,
    start_time: Option<f64>,
    end_time: Option<f64>,
    times: Option<Vec<f64>>,
    speeds: Option<Vec<f64>>,
}

/// A speed profile as a user writes it: `{"kind": "constant", "speed": ..}`, `{"kind": "ramp",
/// "start_speed": .., "end_speed": .., "start_time": .. (default 0), "end_time": .. (default
/// 1)}` or `{"kind": "tabulated", "times": [..], "speeds": [..]}` (rad/s, s); checked by
/// [`SpeedProfile::validate`].
impl<'de> Deserialize<'de> for SpeedProfile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let f = ProfileFields::deserialize(d)?;
        let (kind, allowed): (&str, &[&str]) = match f.kind {
            ProfileKind::Constant => ("constant", &["speed"]),
            ProfileKind::Ramp => (
                "ramp",
                &["start_speed", "end_speed", "start_time", "end_time"],
            ),
            ProfileKind::Tabulated => ("tabulated", &["times", "speeds"]),
        };
        let given = [
            ("speed", f.speed.is_some()),
            ("start_speed", f.start_speed.is_some()),
            ("end_speed", f.end_speed.is_some()),
            ("start_time", f.start_time.is_some()),
            ("end_time", f.end_time.is_some()),
            ("times", f.times.is_some()),
            ("speeds", f.speeds.is_some()),
        ];
        if let Some((name, _)) = given.iter().find(|(n, g)| *g && !allowed.contains(n)) {
            return Err(D::Error::custom(format!(
                "`{name}` is not a field of a {kind} profile (fields: {})",
                allowed.join(", ")
            )));
        }
        let need =
            |v: Option<f64>, name: &'static str| v.ok_or_else(|| D::Error::missing_field(name));
        Ok(match f.kind {
            ProfileKind::Constant => SpeedProfile::Constant(need(f.speed, "speed")?),
            ProfileKind::Ramp => SpeedProfile::Ramp {
                start_speed: need(f.start_speed, "start_speed")?,
                end_speed: need(f.end_speed, "end_speed")?,
                start_time: f.start_time.unwrap_or(0.0),
                end_time: f.end_time.unwrap_or(1.0),
            },
            ProfileKind::Tabulated => SpeedProfile::Tabulated {
                times: f.times.ok_or_else(|| D::Error::missing_field("times"))?,
                speeds: f.speeds.ok_or_else(|| D::Error::missing_field("speeds"))?,
            },
        })
    }
}

fn default_tolerance() -> f64 {
    1e-10
}
fn default_halvings() -> u32 {
    6
}
fn default_decimation() -> usize {
    1
}
fn default_rho_inf() -> f64 {
    1.0
}

/// The options of one time integration.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateSpec {
    /// s
    pub duration: f64,
    /// s
    pub dt: f64,
    /// Nodes whose x, y are recorded (None: all).
    #[serde(default)]
    pub nodes: Option<Vec<usize>>,
    /// Keep every k-th step.
    #[serde(default = "default_decimation")]
    pub decimation: usize,
    #[serde(default)]
    pub velocities: bool,
    #[serde(default)]
    pub bearing_forces: bool,
    /// Newton increment tolerance relative to the clearance, in (0, 1).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "default_halvings")]
    pub max_halvings: u32,
    /// Spectral radius at infinite step of the generalized-alpha method, in [0, 1]; 1 (the
    /// default) is Newmark's average acceleration.
    #[serde(default = "default_rho_inf")]
    pub rho_inf: f64,
}

/// A checked [`SimulateSpec`]: what the integrator needs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatePlan {
    /// Recorded nodes and their DOFs [x0, y0, x1, y1, ...] in that order.
    pub nodes: Vec<usize>,
    pub dofs: Vec<usize>,
    pub n_steps: usize,
    pub options: NewmarkOptions,
}

fn tolerance_in_unit_interval(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must lie in (0, 1)"))
    }
}

fn spectral_radius(v: f64) -> Result<()> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(Error::invalid_number(
            "rho_inf",
            v,
            "must lie in [0, 1] (1: average acceleration, no numerical dissipation)",
        ))
    }
}

fn halvings(v: u32) -> Result<()> {
    if v > MAX_HALVINGS {
        return Err(Error::invalid(
            "max_halvings",
            v,
            format!("must be <= {MAX_HALVINGS} (dt / 2^{MAX_HALVINGS})"),
        ));
    }
    Ok(())
}

/// Record size in bytes of `samples` samples of `columns` numbers each.
fn record_check(samples: f64, columns: f64) -> Result<()> {
    let bytes = samples * columns * 8.0;
    if bytes > MAX_RECORD_BYTES {
        return Err(Error::invalid(
            "record",
            format!("{samples:.3e} samples x {columns} values"),
            format!(
                "{:.1} GB exceeds the limit of {:.0} GB: record fewer nodes, decimate, or split the run",
                bytes / 1e9,
                MAX_RECORD_BYTES / 1e9
            ),
        ));
    }
    Ok(())
}

impl SimulateSpec {
    /// Check every option against the rotor (`n_bearings` nonlinear bearings) and the profile.
    pub fn plan(
        &self,
        topology: &Topology,
        n_bearings: usize,
        profile: &SpeedProfile,
    ) -> Result<SimulatePlan> {
        for (name, v) in [("duration", self.duration), ("dt", self.dt)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid_number(name, v, "must be finite and > 0 (s)"));
            }
        }
        if self.dt > self.duration {
            return Err(Error::invalid_number(
                "dt",
                self.dt,
                format!("is longer than duration = {}", show(self.duration)),
            ));
        }
        tolerance_in_unit_interval("tolerance", self.tolerance)?;
        spectral_radius(self.rho_inf)?;
        halvings(self.max_halvings)?;
        let w = profile.max_speed();
        if w > 0.0 && self.dt * w > std::f64::consts::TAU / MIN_STEPS_PER_REV {
            return Err(Error::invalid_number(
                "dt",
                self.dt,
                format!(
                    "gives {:.2} steps per revolution at {} rad/s: at least {MIN_STEPS_PER_REV} are needed (dt <= {:.3e} s)",
                    std::f64::consts::TAU / (self.dt * w),
                    show(w),
                    std::f64::consts::TAU / (MIN_STEPS_PER_REV * w)
                ),
            ));
        }
        let steps = (self.duration / self.dt).ceil();
        if steps > MAX_STEPS {
            return Err(Error::invalid(
                "dt",
                show(self.dt),
                format!("duration / dt = {steps:.3e} steps exceeds {MAX_STEPS:e}: split the run into continued runs"),
            ));
        }
        let n_steps = (steps as usize).max(1);
        if self.decimation == 0 || self.decimation > n_steps {
            return Err(Error::invalid(
                "decimation",
                self.decimation,
                format!("must lie in 1..={n_steps} (the number of steps)"),
            ));
        }
        let nn = topology.n_nodes();
        let nodes: Vec<usize> = self.nodes.clone().unwrap_or_else(|| (0..nn).collect());
        let mut dofs = Vec::with_capacity(2 * nodes.len());
        for (i, &n) in nodes.iter().enumerate() {
            match (topology.dof(n, 0), topology.dof(n, 1)) {
                (Some(x), Some(y)) => {
                    dofs.push(x);
                    dofs.push(y);
                }
                _ => {
                    return Err(Error::invalid(
                        format!("nodes[{i}]"),
                        n,
                        format!("the rotor has nodes 0..{}", nn.saturating_sub(1)),
                    ));
                }
            }
        }
        let samples = (n_steps / self.decimation + 1) as f64;
        let columns = dofs.len() as f64 * if self.velocities { 2.0 } else { 1.0 }
            + if self.bearing_forces {
                2.0 * n_bearings as f64
            } else {
                0.0
            }
            + 3.0;
        record_check(samples, columns)?;
        // the integrator records each DOF once
        let mut unique = dofs.clone();
        unique.sort_unstable();
        unique.dedup();
        let options = NewmarkOptions {
            newton_rel_tol: self.tolerance,
            max_halvings: self.max_halvings,
            rho_inf: self.rho_inf,
            record: RecordOptions {
                dofs: Some(unique),
                decimation: self.decimation,
                velocities: self.velocities,
                bearing_forces: self.bearing_forces,
            },
            callback_every: 2000,
            ..Default::default()
        };
        Ok(SimulatePlan {
            nodes,
            dofs,
            n_steps,
            options,
        })
    }
}

fn d_transient() -> usize {
    200
}
fn d_record() -> usize {
    64
}
fn d_steps() -> usize {
    256
}
fn d_trace() -> usize {
    32
}

/// The settings of steady-state points (see [`SteadySettings`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteadySpec {
    #[serde(default = "d_transient")]
    pub transient_revs: usize,
    #[serde(default = "d_record")]
    pub record_revs: usize,
    #[serde(default = "d_steps")]
    pub steps_per_rev: usize,
    #[serde(default = "d_trace")]
    pub trace_per_rev: usize,
    /// rad
    #[serde(default)]
    pub section_angle: f64,
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "default_halvings")]
    pub max_halvings: u32,
    /// See [`SimulateSpec::rho_inf`].
    #[serde(default = "default_rho_inf")]
    pub rho_inf: f64,
    pub nodes: Vec<usize>,
}

impl SteadySpec {
    /// Settings with the bounds that size loops and memory checked (the rest is checked per
    /// rotor by [`SteadySettings::validate`]).
    pub fn to_settings(&self) -> Result<SteadySettings> {
        tolerance_in_unit_interval("tolerance", self.tolerance)?;
        spectral_radius(self.rho_inf)?;
        halvings(self.max_halvings)?;
        let steps =
            (self.transient_revs as f64 + self.record_revs as f64) * self.steps_per_rev as f64;
        if steps > MAX_STEPS {
            return Err(Error::invalid(
                "steps_per_rev",
                self.steps_per_rev,
                format!("(transient_revs + record_revs) * steps_per_rev = {steps:.3e} steps exceeds {MAX_STEPS:e}"),
            ));
        }
        // recorded: x, y, vx, vy of every node at every step of the record
        record_check(
            self.record_revs as f64 * self.steps_per_rev as f64,
            4.0 * self.nodes.len() as f64,
        )?;
        Ok(SteadySettings {
            transient_revs: self.transient_revs,
            record_revs: self.record_revs,
            steps_per_rev: self.steps_per_rev,
            section_angle: self.section_angle,
            nodes: self.nodes.clone(),
            trace_per_rev: self.trace_per_rev,
            newmark: NewmarkOptions {
                newton_rel_tol: self.tolerance,
                max_halvings: self.max_halvings,
                rho_inf: self.rho_inf,
                callback_every: 0,
                ..Default::default()
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RotorSpec;

    fn topo() -> Topology {
        RotorSpec::from_json(
            r#"{"shafts": [{"element_lengths": [0.1, 0.1, 0.1], "outer_diameters": 0.05,
                "material": {"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}}]}"#,
        )
        .unwrap()
        .topology()
    }

    fn spec(s: &str) -> SimulateSpec {
        serde_json::from_str(s).unwrap()
    }

    fn field_of(r: Result<SimulatePlan>) -> String {
        match r {
            Err(Error::InvalidModel { field, .. }) => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn simulate_options_bounded() {
        let w = SpeedProfile::Constant(100.0);
        let plan = spec(r#"{"duration": 0.1, "dt": 1e-4, "nodes": [3, 1]}"#)
            .plan(&topo(), 0, &w)
            .unwrap();
        assert_eq!(plan.dofs, vec![12, 13, 4, 5]);
        assert_eq!(plan.options.record.dofs, Some(vec![4, 5, 12, 13]));
        assert_eq!(plan.n_steps, 1000);
        let cases = [
            (
                r#"{"duration": 0.1, "dt": 1e-4, "max_halvings": 21}"#,
                "max_halvings",
            ),
            (
                r#"{"duration": 0.1, "dt": 1e-4, "decimation": 1001}"#,
                "decimation",
            ),
            (
                r#"{"duration": 0.1, "dt": 1e-4, "decimation": 0}"#,
                "decimation",
            ),
            (
                r#"{"duration": 0.1, "dt": 1e-4, "tolerance": 1.0}"#,
                "tolerance",
            ),
            (r#"{"duration": 0.1, "dt": 1e-4, "nodes": [4]}"#, "nodes[0]"),
            (r#"{"duration": 0.1, "dt": 0.2}"#, "dt"),
            (r#"{"duration": 0.0, "dt": 0.2}"#, "duration"),
            (r#"{"duration": 1e3, "dt": 1e-7}"#, "dt"),
            (r#"{"duration": 0.1, "dt": 0.01}"#, "dt"),
            (
                r#"{"duration": 10.0, "dt": 1e-7, "decimation": 1}"#,
                "record",
            ),
        ];
        for (s, want) in cases {
            assert_eq!(field_of(spec(s).plan(&topo(), 0, &w)), want, "{s}");
        }
        let s: std::result::Result<SimulateSpec, _> =
            serde_json::from_str(r#"{"duration": 1, "dt": 0.1, "dtt": 1}"#);
        assert!(s.unwrap_err().to_string().contains("unknown field `dtt`"));
    }

    #[test]
    fn profiles_tagged_and_validated() {
        let p: SpeedProfile = serde_json::from_str(
            r#"{"kind": "ramp", "start_speed": 0, "end_speed": 100, "end_time": 2}"#,
        )
        .unwrap();
        assert_eq!(p.max_speed(), 100.0);
        p.validate().unwrap();
        assert_eq!(p.speed(1.0), 50.0);
        let p: SpeedProfile = serde_json::from_str(
            r#"{"kind": "ramp", "start_speed": 0, "end_speed": 100, "end_time": 0}"#,
        )
        .unwrap();
        assert!(
            matches!(p.validate(), Err(Error::InvalidModel { field, .. }) if field == "end_time")
        );
        let p: SpeedProfile =
            serde_json::from_str(r#"{"kind": "tabulated", "times": [0, 1], "speeds": [1]}"#)
                .unwrap();
        assert!(p.validate().is_err());
        assert!(serde_json::from_str::<SpeedProfile>(
            r#"{"kind": "constant", "speed": 1, "x": 2}"#
        )
        .is_err());
        let e = serde_json::from_str::<SpeedProfile>(
            r#"{"kind": "constant", "speed": 1, "times": [2]}"#,
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("`times` is not a field of a constant profile"),
            "{e}"
        );
        let e = serde_path_to_error::deserialize::<_, SpeedProfile>(
            &mut serde_json::Deserializer::from_str(
                r#"{"kind": "tabulated", "times": [0, "a"], "speeds": [1, 2]}"#,
            ),
        )
        .unwrap_err();
        assert_eq!(e.path().to_string(), "times[1]");
    }

    #[test]
    fn steady_settings_bounded() {
        let s: SteadySpec = serde_json::from_str(r#"{"nodes": [0]}"#).unwrap();
        let st = s.to_settings().unwrap();
        assert_eq!(
            (
                st.transient_revs,
                st.record_revs,
                st.steps_per_rev,
                st.trace_per_rev
            ),
            (200, 64, 256, 32)
        );
        let s: SteadySpec =
            serde_json::from_str(r#"{"nodes": [0], "transient_revs": 100000000}"#).unwrap();
        assert!(s.to_settings().is_err());
        let s: SteadySpec = serde_json::from_str(r#"{"nodes": [0], "max_halvings": 40}"#).unwrap();
        assert!(s.to_settings().is_err());
    }
}
