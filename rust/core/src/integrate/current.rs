//! Coil-current schedules: the current of an MR device as a function of time (constant, step,
//! ramp, table) or of the shaft speed (a speed-keyed table, e.g. a callable of speed tabulated
//! over a run-up's speed range). Currents in A, times in s, speeds in rad/s. Tables are
//! piecewise linear and constant outside their range.
//!
//! The integrator evaluates the schedule of every current-driven bearing once per step (and per
//! halved substep) at the new time and the speed there, and hands the current to the force law
//! with the speed ([`crate::bearing::Operating`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Most points of a current table (the table is searched per step).
pub const MAX_TABLE_POINTS: usize = 1 << 20;

/// Coil current as a function of time or speed, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CurrentSchedule {
    /// A constant current, A.
    Constant { current: f64 },
    /// `before` until `time`, `after` from `time` on (A, A, s): switching a coil on or off.
    Step { before: f64, after: f64, time: f64 },
    /// Linear from `start_current` at `start_time` to `end_current` at `end_time`, constant
    /// before and after (A, s).
    Ramp {
        start_current: f64,
        end_current: f64,
        start_time: f64,
        end_time: f64,
    },
    /// Piecewise linear in time through (times, currents), constant outside (s, A).
    Table { times: Vec<f64>, currents: Vec<f64> },
    /// Piecewise linear in the shaft speed through (speeds, currents), constant outside
    /// (rad/s, A): a current controlled by the speed.
    SpeedTable {
        speeds: Vec<f64>,
        currents: Vec<f64>,
    },
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite"))
    }
}

/// The first of `fields` (name, value) that is not finite, as an error.
fn all_finite(fields: &[(&str, f64)]) -> Result<()> {
    fields.iter().try_for_each(|&(field, v)| finite(field, v))
}

fn check_table(kname: &str, keys: &[f64], currents: &[f64]) -> Result<()> {
    if keys.is_empty() {
        return Err(Error::invalid(kname, "[]", "at least one point is needed"));
    }
    if keys.len() > MAX_TABLE_POINTS {
        return Err(Error::invalid(
            kname,
            format!("{} values", keys.len()),
            format!("at most {MAX_TABLE_POINTS} points"),
        ));
    }
    if keys.len() != currents.len() {
        return Err(Error::invalid(
            "currents",
            format!("{} values", currents.len()),
            format!("must have the length of {kname} ({})", keys.len()),
        ));
    }
    for (i, (&k, &c)) in keys.iter().zip(currents).enumerate() {
        finite(&format!("{kname}[{i}]"), k)?;
        finite(&format!("currents[{i}]"), c)?;
        if i > 0 && k <= keys[i - 1] {
            return Err(Error::invalid_number(
                format!("{kname}[{i}]"),
                k,
                format!(
                    "must be strictly increasing ({kname}[{}] = {})",
                    i - 1,
                    keys[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// Piecewise-linear interpolation, constant outside the table.
fn interpolate(keys: &[f64], values: &[f64], k: f64) -> f64 {
    let n = keys.len();
    if k <= keys[0] {
        return values[0];
    }
    if k >= keys[n - 1] {
        return values[n - 1];
    }
    // first index with keys[i] > k (1..n-1 here)
    let i = keys.partition_point(|&x| x <= k);
    let (k0, k1) = (keys[i - 1], keys[i]);
    let s = (k - k0) / (k1 - k0);
    values[i - 1] + s * (values[i] - values[i - 1])
}

impl CurrentSchedule {
    /// Check the parameters (finite values, a ramp with end_time > start_time, tables with
    /// matching lengths and strictly increasing keys); the error names the field.
    pub fn validate(&self) -> Result<()> {
        match self {
            CurrentSchedule::Constant { current } => finite("current", *current),
            CurrentSchedule::Step {
                before,
                after,
                time,
            } => all_finite(&[("before", *before), ("after", *after), ("time", *time)]),
            CurrentSchedule::Ramp {
                start_current,
                end_current,
                start_time,
                end_time,
            } => {
                all_finite(&[
                    ("start_current", *start_current),
                    ("end_current", *end_current),
                    ("start_time", *start_time),
                    ("end_time", *end_time),
                ])?;
                if end_time <= start_time {
                    return Err(Error::invalid_number(
                        "end_time",
                        *end_time,
                        format!("must be > start_time = {start_time}"),
                    ));
                }
                Ok(())
            }
            CurrentSchedule::Table { times, currents } => check_table("times", times, currents),
            CurrentSchedule::SpeedTable { speeds, currents } => {
                check_table("speeds", speeds, currents)
            }
        }
    }

    /// The current (A) at time `t` (s) and shaft speed `speed` (rad/s). A step takes its
    /// `after` value from `time` on.
    #[inline]
    pub fn current(&self, t: f64, speed: f64) -> f64 {
        match self {
            CurrentSchedule::Constant { current } => *current,
            CurrentSchedule::Step {
                before,
                after,
                time,
            } => {
                if t < *time {
                    *before
                } else {
                    *after
                }
            }
            CurrentSchedule::Ramp {
                start_current,
                end_current,
                start_time,
                end_time,
            } => {
                let s = ((t - start_time) / (end_time - start_time)).clamp(0.0, 1.0);
                start_current + s * (end_current - start_current)
            }
            CurrentSchedule::Table { times, currents } => interpolate(times, currents, t),
            CurrentSchedule::SpeedTable { speeds, currents } => {
                interpolate(speeds, currents, speed)
            }
        }
    }

    /// Whether the current can change during a run (everything but a constant).
    pub fn varies(&self) -> bool {
        !matches!(self, CurrentSchedule::Constant { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms() {
        let ramp = CurrentSchedule::Ramp {
            start_current: 0.2,
            end_current: 1.0,
            start_time: 0.5,
            end_time: 2.5,
        };
        for k in 0..=40 {
            let t = 0.1 * k as f64;
            let want = if t <= 0.5 {
                0.2
            } else if t >= 2.5 {
                1.0
            } else {
                0.2 + 0.8 * (t - 0.5) / 2.0
            };
            assert!((ramp.current(t, 0.0) - want).abs() < 1e-15, "{t}");
        }
        let step = CurrentSchedule::Step {
            before: 0.0,
            after: 1.5,
            time: 0.3,
        };
        assert_eq!(step.current(0.3 - 1e-12, 0.0), 0.0);
        assert_eq!(step.current(0.3, 0.0), 1.5);
        let table = CurrentSchedule::Table {
            times: vec![0.0, 1.0, 3.0],
            currents: vec![1.0, 0.0, 2.0],
        };
        assert_eq!(table.current(-1.0, 0.0), 1.0);
        assert!((table.current(0.25, 0.0) - 0.75).abs() < 1e-15);
        assert!((table.current(2.0, 0.0) - 1.0).abs() < 1e-15);
        assert_eq!(table.current(1.0, 0.0), 0.0);
        assert_eq!(table.current(9.0, 0.0), 2.0);
        let by_speed = CurrentSchedule::SpeedTable {
            speeds: vec![100.0, 200.0],
            currents: vec![0.0, 1.0],
        };
        assert_eq!(by_speed.current(5.0, 50.0), 0.0);
        assert!((by_speed.current(5.0, 150.0) - 0.5).abs() < 1e-15);
        assert_eq!(by_speed.current(0.0, 300.0), 1.0);
        assert!(!CurrentSchedule::Constant { current: 1.0 }.varies() && step.varies());
    }

    #[test]
    fn bad_schedules_name_the_field() {
        let field = |s: CurrentSchedule| match s.validate() {
            Err(Error::InvalidModel { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            field(CurrentSchedule::Constant { current: f64::NAN }),
            "current"
        );
        assert_eq!(
            field(CurrentSchedule::Step {
                before: 0.0,
                after: f64::INFINITY,
                time: 0.0
            }),
            "after"
        );
        assert_eq!(
            field(CurrentSchedule::Ramp {
                start_current: 0.0,
                end_current: 1.0,
                start_time: 1.0,
                end_time: 1.0
            }),
            "end_time"
        );
        assert_eq!(
            field(CurrentSchedule::Table {
                times: vec![],
                currents: vec![]
            }),
            "times"
        );
        assert_eq!(
            field(CurrentSchedule::Table {
                times: vec![0.0, 0.0],
                currents: vec![0.0, 1.0]
            }),
            "times[1]"
        );
        assert_eq!(
            field(CurrentSchedule::SpeedTable {
                speeds: vec![0.0, 1.0],
                currents: vec![0.0]
            }),
            "currents"
        );
        assert_eq!(
            field(CurrentSchedule::SpeedTable {
                speeds: vec![0.0, 1.0],
                currents: vec![0.0, f64::NAN]
            }),
            "currents[1]"
        );
        let s: CurrentSchedule =
            serde_json::from_str(r#"{"kind": "step", "before": 0, "after": 1, "time": 0.5}"#)
                .unwrap();
        assert_eq!(
            s,
            CurrentSchedule::Step {
                before: 0.0,
                after: 1.0,
                time: 0.5
            }
        );
        assert!(serde_json::from_str::<CurrentSchedule>(
            r#"{"kind": "step", "before": 0, "after": 1, "tme": 0.5}"#
        )
        .is_err());
    }
}
