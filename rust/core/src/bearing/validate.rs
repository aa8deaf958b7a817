//! The checks of a model that need its force laws: every bearing is built once (its derived
//! constants representable), the finite film's grid and constants are derived, and the dampers'
//! and short bearings' plausibility messages come from the laws. The model layer runs its own
//! checks ([`RotorSpec::validate_with`], [`BearingSpec::check`]) with these in their place, so a
//! model names no force law and the errors come in the same order as the fields.

use super::finite::FiniteBearing;
use super::sfd::SqueezeFilmDamper;
use crate::error::Result;
use crate::model::{BearingSpec, RotorSpec, Warning};

impl RotorSpec {
    /// Parse a model from JSON (the fields of the model file, see [`RotorSpec::parse_json`]) and
    /// validate it ([`RotorSpec::validate`]).
    pub fn from_json(s: &str) -> Result<Self> {
        let spec = RotorSpec::parse_json(s)?;
        spec.validate()?;
        Ok(spec)
    }

    /// Every check the core relies on, once ([`RotorSpec::validate_with`] with each bearing's
    /// [`BearingSpec::validate`]).
    pub fn validate(&self) -> Result<()> {
        self.validate_with(&|b, path| b.validate(path))
    }

    /// Every plausibility warning: the components' own ([`RotorSpec::component_warnings`]) and
    /// those that need the whole rotor ([`RotorSpec::rotor_warnings`]).
    pub fn warnings(&self) -> Vec<Warning> {
        let mut w = self.component_warnings();
        w.extend(self.rotor_warnings());
        w
    }

    /// Warnings of single components: shafts (mass, stiffness, dimensions), bearings (L/D).
    /// Bearings with the same message share one warning (`bearings[0-3]`).
    pub fn component_warnings(&self) -> Vec<Warning> {
        self.component_warnings_with(&|b, path| b.warnings(path))
    }
}

impl BearingSpec {
    /// Ranges ([`BearingSpec::check`]) and the parameters of the force law (node and support
    /// indices are the rotor's business).
    pub fn validate(&self, path: &str) -> Result<()> {
        self.check(path)?;
        match self {
            BearingSpec::Mr(m) => {
                if let Some(c) = &m.circuit {
                    c.validate("circuit").map_err(|e| e.within(path))?;
                }
            }
            BearingSpec::SqueezeFilmDamper(d) => d.validate().map_err(|e| e.within(path))?,
            BearingSpec::Finite(b) => {
                // the spec's own checks and derived constants, without building the force
                // table (that is done once, when the rotor is assembled)
                FiniteBearing::direct(b).map_err(|e| e.within(path))?;
                return Ok(());
            }
            // the spec's ranges are all its checks: the time loop has no law for it yet
            // (`build` says so), the linear closed-loop analyses take it
            BearingSpec::Magnetic(_) => return Ok(()),
            BearingSpec::Linear(_)
            | BearingSpec::Short(_)
            | BearingSpec::Tabulated(_)
            | BearingSpec::Contact(_) => {}
        }
        // the force law's own checks (derived constants representable)
        crate::bearing::build(self).map_err(|e| e.within(path))?;
        Ok(())
    }

    /// L / D > 0.5: the short-bearing (Ocvirk) solution weakens (the finite film has no such
    /// limit); a damper's own messages.
    pub fn warnings(&self, path: &str) -> Vec<Warning> {
        let name = path.trim_end_matches('.');
        let name = if name.is_empty() { "bearing" } else { name };
        if let BearingSpec::SqueezeFilmDamper(d) = self {
            // the damper's own messages start with its name: keep the reason only
            return SqueezeFilmDamper::new(d)
                .map(|b| b.warnings())
                .unwrap_or_default()
                .into_iter()
                .map(|m| Warning {
                    field: name.to_string(),
                    message: m.split_once(": ").map_or(m.clone(), |(_, r)| r.to_string()),
                })
                .collect();
        }
        if let BearingSpec::Finite(_) = self {
            return vec![];
        }
        match self.journal() {
            Some((radius, length, _)) => super::short::length_ratio_warning(name, length, radius)
                .map(|m| Warning {
                    field: name.to_string(),
                    message: m.trim_start_matches(&format!("{name}: ")).to_string(),
                })
                .into_iter()
                .collect(),
            None => vec![],
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::tests::{err, json, shaft, short};
    use crate::model::{BearingSpec, MrBearingSpec, RotorSpec};

    const DAMPER: &str = r#"{"kind": "squeeze_film_damper", "node": 1, "radius": 0.035, "length": 0.02, "clearance": 5e-4, "viscosity": 0.1,
        "cavitation": "pi_film", "end_seal": {"seal": "open"}, "centring_spring": {"stiffness": 2.5e5, "preload_y": 54.5},
        "mr": {"turns": 15, "current": 1.0, "yield_law": "saturating", "yield_coefficient": 3.8e-6, "yield_saturation": 5e4,
               "circuit": {"gaps": 2, "pole_length": 0.008, "iron_length": 0.12, "iron_area_ratio": 0.6,
                           "iron": {"curve": "froehlich_kennelly", "relative_permeability": 1500, "saturation_polarization": 1.7},
                           "fluid": {"curve": "froehlich_kennelly", "relative_permeability": 5.5, "saturation_polarization": 0.9}}}}"#;

    #[test]
    fn damper_and_circuit_in_the_schema() {
        let s = json(
            &shaft(2),
            &format!(r#", "bearings": [{}, {DAMPER}]"#, short(0)),
        );
        let spec = RotorSpec::from_json(&s).unwrap();
        let BearingSpec::SqueezeFilmDamper(d) = &spec.bearings[1] else {
            panic!()
        };
        assert_eq!((d.node, d.mr.as_ref().unwrap().turns), (1, 15.0));
        assert_eq!(spec.bearings[1].kind(), "squeeze_film_damper");
        assert_eq!(spec.bearings[1].clearance(), Some(5e-4));
        let law = crate::bearing::build(&spec.bearings[1]).unwrap().unwrap();
        assert!(law.is_current_driven() && law.nominal_current() == 1.0);
        // round trip through serde
        let back: RotorSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
        // errors carry the bearing's path
        let bad = DAMPER.replace(r#""pole_length": 0.008"#, r#""pole_length": 0.015"#);
        let (field, reason) = err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#)));
        assert_eq!(field, "bearings[0].mr.circuit.pole_length", "{reason}");
        let bad = DAMPER.replace(r#""stiffness": 2.5e5"#, r#""stiffness": -1"#);
        assert_eq!(
            err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#))).0,
            "bearings[0].centring_spring.stiffness"
        );
        let bad = DAMPER.replace(r#""seal": "open""#, r#""seal": "glued""#);
        let (field, reason) = err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#)));
        assert!(
            field.starts_with("bearings[0]") && reason.contains("glued"),
            "{field}: {reason}"
        );
        // a damper and a journal bearing may not share a node's DOFs
        let s = json(
            &shaft(2),
            &format!(r#", "bearings": [{}, {DAMPER}]"#, short(1)),
        );
        assert_eq!(err(&s).0, "bearings[1].node");
    }

    #[test]
    fn mr_bearing_with_a_circuit() {
        use crate::bearing::Bearing;
        let mr = r#"{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-4, "viscosity": 0.1, "current": 1.0,
            "yield_coefficient": 3.8e-6, "yield_law": "saturating", "yield_saturation": 5e4, "permeability": 0,
            "circuit": {"pole_length": 0.01, "fluid": {"curve": "linear", "relative_permeability": 5}}}"#;
        let spec =
            RotorSpec::from_json(&json(&shaft(2), &format!(r#", "bearings": [{mr}]"#))).unwrap();
        let BearingSpec::Mr(m) = &spec.bearings[0] else {
            panic!()
        };
        let circuit = m.circuit.clone().unwrap();
        let with = crate::bearing::build(&spec.bearings[0]).unwrap().unwrap();
        let direct = crate::bearing::mr::MrBearing::new(m)
            .unwrap()
            .with_circuit(&circuit)
            .unwrap();
        let paper = crate::bearing::mr::MrBearing::new(&MrBearingSpec {
            circuit: None,
            ..m.clone()
        })
        .unwrap();
        let s = crate::bearing::JournalState {
            x: 3e-5,
            y: -2e-5,
            vx: 1e-3,
            vy: 0.0,
        };
        assert_eq!(
            with.force(&s, 200.0).unwrap(),
            direct.force(&s, 200.0).unwrap()
        );
        assert_ne!(
            with.force(&s, 200.0).unwrap(),
            paper.force(&s, 200.0).unwrap()
        );
        let bad = mr.replace(r#""pole_length": 0.01"#, r#""pole_length": -0.01"#);
        assert_eq!(
            err(&json(&shaft(2), &format!(r#", "bearings": [{bad}]"#))).0,
            "bearings[0].circuit.pole_length"
        );
        // without a circuit the model file does not mention one
        let plain: serde_json::Value = serde_json::to_value(&paper.spec).unwrap();
        assert!(plain.get("circuit").is_none());
    }
}
