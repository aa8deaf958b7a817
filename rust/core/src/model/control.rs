//! Active magnetic bearings and their feedback loops: the actuator (one opposed pair of
//! electromagnets per axis), the sensor and the controller between them.
//!
//! Per axis (x; y the same with y and i_y) the pair pulls with
//! `F_x = k ((i0 + i_x)^2 / (g0 - x)^2 - (i0 - i_x)^2 / (g0 + x)^2)` (the coil currents
//! `i0 +- i_x` held in `[0, current_limit]`). The sensor gives the signal `s = gain x` (or
//! `gain vx`), optionally through the first-order filter `1 / (tau s + 1)`; the controller is the
//! transfer function `K(s)` from the signal to the control current, applied in negative
//! feedback, `i = -K(s) s`: the PID `K = kp + ki / s + kd s / (tau_d s + 1)` or the state space
//! `K = C (s I - A)^-1 B + D`. The same controller acts on both axes, each with its own states.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{finite, non_negative, positive};
use crate::error::{show, Error, Result};

/// Most states of a state-space controller.
pub const MAX_CONTROLLER_STATES: usize = 64;

/// What the sensor measures at its node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// The displacement x, y of the node (relative to the bearing's support, if any). Default.
    #[default]
    Displacement,
    /// The velocity vx, vy of the node.
    Velocity,
}

fn unit_gain() -> f64 {
    1.0
}

/// The sensor of a magnetic bearing (one per axis, the same on both).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    #[serde(default)]
    pub measures: SensorKind,
    /// signal per m (displacement) or per m/s (velocity); 1: the signal is the displacement
    /// itself, and the controller's gains are in A/m
    #[serde(default = "unit_gain")]
    pub gain: f64,
    /// time constant of the first-order low-pass 1 / (tau s + 1), s (None: no filter)
    #[serde(default)]
    pub filter_time_constant: Option<f64>,
    /// the node the sensor sits on (None: the bearing's node; a non-collocated sensor elsewhere)
    #[serde(default)]
    pub node: Option<usize>,
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            measures: SensorKind::Displacement,
            gain: 1.0,
            filter_time_constant: None,
            node: None,
        }
    }
}

impl SensorSpec {
    /// Ranges (`path`: the sensor's path with its dot, `bearings[0].sensor.`).
    pub fn validate(&self, path: &str) -> Result<()> {
        let gain = self.gain;
        if !(gain.is_finite() && gain != 0.0) {
            return Err(Error::invalid_number(
                format!("{path}gain"),
                gain,
                "must be finite and not 0",
            ));
        }
        if let Some(t) = self.filter_time_constant {
            positive(&format!("{path}filter_time_constant"), t)?;
        }
        Ok(())
    }
}

/// PID controller with a filtered derivative: K(s) = kp + ki / s + kd s / (tau_d s + 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// proportional gain, A per unit of signal (A/m with a unit sensor gain)
    pub kp: f64,
    /// integral gain, A/(m s)
    #[serde(default)]
    pub ki: f64,
    /// derivative gain, A s/m
    #[serde(default)]
    pub kd: f64,
    /// time constant tau_d of the derivative's first-order filter, s (> 0)
    pub derivative_time_constant: f64,
}

/// A continuous state-space controller x' = A x + B s, u = C x + D s (one input, the sensor
/// signal s; one output u, the control current command, applied as i = -u).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StateSpaceSpec {
    /// n x n (n = 0..=64 states; [] for a static gain)
    pub a: Vec<Vec<f64>>,
    /// n x 1
    pub b: Vec<Vec<f64>>,
    /// 1 x n
    pub c: Vec<Vec<f64>>,
    /// 1 x 1
    pub d: Vec<Vec<f64>>,
}

impl StateSpaceSpec {
    /// The number of states.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// Shapes and entries (`path` with its dot).
    pub fn validate(&self, path: &str) -> Result<()> {
        let n = self.a.len();
        if n > MAX_CONTROLLER_STATES {
            return Err(Error::invalid(
                format!("{path}a"),
                format!("<{n} rows>"),
                format!("at most {MAX_CONTROLLER_STATES} states"),
            ));
        }
        for (name, m, rows, cols) in [
            ("a", &self.a, n, n),
            ("b", &self.b, n, 1),
            ("c", &self.c, 1, n),
            ("d", &self.d, 1, 1),
        ] {
            let shape = |m: &Vec<Vec<f64>>| {
                let widths: Vec<usize> = m.iter().map(Vec::len).collect();
                match widths.first() {
                    Some(&w) if widths.iter().all(|&v| v == w) => format!("{} x {w}", m.len()),
                    Some(_) => format!("{} rows of lengths {widths:?}", m.len()),
                    None => "0 x 0".to_string(),
                }
            };
            let ok = m.len() == rows && m.iter().all(|r| r.len() == cols);
            // a 0-state controller writes c as [] or [[]]
            let empty_c = name == "c" && n == 0 && m.is_empty();
            if !(ok || empty_c) {
                return Err(Error::invalid(
                    format!("{path}{name}"),
                    format!("<{}>", shape(m)),
                    format!(
                        "must be {rows} x {cols} for a controller of {n} states (a is {n} x {n})"
                    ),
                ));
            }
            for (i, r) in m.iter().enumerate() {
                for (j, &v) in r.iter().enumerate() {
                    finite(&format!("{path}{name}[{i}][{j}]"), v)?;
                }
            }
        }
        Ok(())
    }
}

/// The controller of a magnetic bearing, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerSpec {
    Pid(PidSpec),
    StateSpace(StateSpaceSpec),
}

impl ControllerSpec {
    /// Ranges and shapes (`path` with its dot, `bearings[0].controller.`).
    pub fn validate(&self, path: &str) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        match self {
            ControllerSpec::Pid(p) => {
                finite(&f("kp"), p.kp)?;
                finite(&f("ki"), p.ki)?;
                finite(&f("kd"), p.kd)?;
                positive(&f("derivative_time_constant"), p.derivative_time_constant)?;
            }
            ControllerSpec::StateSpace(s) => s.validate(path)?,
        }
        Ok(())
    }
}

/// Active magnetic bearing: one opposed pair of electromagnets per axis (x and y) with bias
/// current i0, driven by its controller from its sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MagneticBearingSpec {
    pub node: usize,
    /// support mass the stator sits on (None: ground)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<usize>,
    /// nominal air gap g0, m
    pub air_gap: f64,
    /// bias current i0, A (0 < i0 < current_limit)
    pub bias_current: f64,
    /// force constant k of F = k i^2 / g^2, N m^2/A^2 (mu0 N^2 A cos(alpha) / 4 for a pole pair)
    pub force_constant: f64,
    /// largest coil current, A: the currents i0 +- i are held in [0, current_limit]
    pub current_limit: f64,
    #[serde(default)]
    pub sensor: SensorSpec,
    pub controller: ControllerSpec,
    /// sampling period of a digital controller with zero-order hold, s (None: continuous)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling_period: Option<f64>,
    /// delay between the sensor signal and the control current (computation, amplifier), s
    #[serde(default)]
    pub delay: f64,
}

impl MagneticBearingSpec {
    /// Ranges (`path` with its dot, `bearings[0].`); the sensor's node is the rotor's business.
    pub fn validate(&self, path: &str) -> Result<()> {
        let f = |n: &str| format!("{path}{n}");
        positive(&f("air_gap"), self.air_gap)?;
        positive(&f("force_constant"), self.force_constant)?;
        positive(&f("current_limit"), self.current_limit)?;
        let i0 = self.bias_current;
        if !(i0.is_finite() && i0 > 0.0 && i0 < self.current_limit) {
            return Err(Error::invalid_number(
                f("bias_current"),
                i0,
                format!(
                    "must be finite and in (0, current_limit = {})",
                    show(self.current_limit)
                ),
            ));
        }
        self.sensor.validate(&f("sensor."))?;
        self.controller.validate(&f("controller."))?;
        if let Some(t) = self.sampling_period {
            positive(&f("sampling_period"), t)?;
        }
        non_negative(&f("delay"), self.delay)?;
        Ok(())
    }

    /// The node the sensor reads.
    pub fn sensor_node(&self) -> usize {
        self.sensor.node.unwrap_or(self.node)
    }
}

#[cfg(test)]
mod tests {
    use crate::model::tests::{err, json, shaft};
    use crate::model::{BearingSpec, ControllerSpec, RotorSpec};

    const AMB: &str = r#"{"kind": "magnetic", "node": 0, "air_gap": 5e-4, "bias_current": 2.0, "force_constant": 2.5e-6,
        "current_limit": 4.0, "controller": {"kind": "pid", "kp": 16000, "kd": 18, "derivative_time_constant": 1e-4}}"#;

    fn with(b: &str) -> String {
        json(&shaft(2), &format!(r#", "bearings": [{b}]"#))
    }

    #[test]
    fn spec_defaults_round_trip_and_accessors() {
        let spec = RotorSpec::from_json(&with(AMB)).unwrap();
        let BearingSpec::Magnetic(m) = &spec.bearings[0] else {
            panic!()
        };
        assert_eq!(
            (m.sensor.gain, m.delay, m.sampling_period),
            (1.0, 0.0, None)
        );
        assert_eq!(m.sensor_node(), 0);
        assert!(matches!(m.controller, ControllerSpec::Pid(p) if p.ki == 0.0));
        assert_eq!(spec.bearings[0].kind(), "magnetic");
        assert_eq!(spec.bearings[0].clearance(), Some(5e-4));
        assert_eq!(spec.bearings[0].journal(), None);
        let back: RotorSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn checks_name_the_field() {
        for (from, to, field) in [
            (
                r#""air_gap": 5e-4"#,
                r#""air_gap": -5e-4"#,
                "bearings[0].air_gap",
            ),
            (
                r#""bias_current": 2.0"#,
                r#""bias_current": 4.0"#,
                "bearings[0].bias_current",
            ),
            (
                r#""bias_current": 2.0"#,
                r#""bias_current": 0.0"#,
                "bearings[0].bias_current",
            ),
            (
                r#""derivative_time_constant": 1e-4"#,
                r#""derivative_time_constant": 0"#,
                "bearings[0].controller.derivative_time_constant",
            ),
            (
                r#""node": 0, "air_gap""#,
                r#""node": 0, "sensor": {"node": 9}, "air_gap""#,
                "bearings[0].sensor.node",
            ),
            (
                r#""node": 0, "air_gap""#,
                r#""node": 0, "sensor": {"gain": 0}, "air_gap""#,
                "bearings[0].sensor.gain",
            ),
            (
                r#""node": 0, "air_gap""#,
                r#""node": 0, "delay": -1e-6, "air_gap""#,
                "bearings[0].delay",
            ),
        ] {
            assert!(AMB.contains(from));
            let (f, reason) = err(&with(&AMB.replace(from, to)));
            assert_eq!(f, field, "{reason}");
        }
        let ss = r#"{"kind": "state_space", "a": [[0, 1], [-1, -1]], "b": [[0], [1]], "c": [[1, 0, 0]], "d": [[1]]}"#;
        let bad = AMB.replace(
            r#"{"kind": "pid", "kp": 16000, "kd": 18, "derivative_time_constant": 1e-4}"#,
            ss,
        );
        let (f, reason) = err(&with(&bad));
        assert_eq!(f, "bearings[0].controller.c", "{reason}");
        assert!(reason.contains("1 x 2"), "{reason}");
    }
}
