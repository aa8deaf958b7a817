//! The whole rotor: its spec, numbering, validation and rotor-level warnings.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{
    finite, index_ranges, non_negative, BearingSpec, Disk, MisalignmentModel, PointMass,
    RigidCoupling, Shaft, Support, Warning,
};
use crate::error::{show, Error, Result};

// the rotor

/// The whole rotor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct RotorSpec {
    /// Left to right.
    pub shafts: Vec<Shaft>,
    /// couplings[i] joins shafts[i] and shafts[i + 1]; exactly shafts.len() - 1 of them.
    #[serde(default)]
    pub couplings: Vec<RigidCoupling>,
    #[serde(default)]
    pub disks: Vec<Disk>,
    #[serde(default)]
    pub bearings: Vec<BearingSpec>,
    /// Stiffness-proportional damping C = beta K, s.
    #[serde(default)]
    pub damping_beta: f64,
    /// m/s^2, acting along -y.
    #[serde(default)]
    pub gravity: f64,
    #[serde(default)]
    pub misalignment_model: MisalignmentModel,
    /// Lumped masses at shaft nodes (no gyroscopic effect).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_masses: Vec<PointMass>,
    /// Support masses with their own DOFs (x, y), numbered after the shaft's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub supports: Vec<Support>,
}

/// The numbering of a rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Base DOF of every node (x, y, rx, ry follow); the flange nodes of a coupling share theirs.
    pub node_dof: Vec<usize>,
    /// Axial position of every node, m, from the left end (flange nodes coincide).
    pub positions: Vec<f64>,
    /// First global node of each shaft.
    pub shaft_first_nodes: Vec<usize>,
    /// Number of independent DOFs: the shaft nodes' then two per support.
    pub n_dof: usize,
    /// First DOF (x; y follows) of every support.
    pub support_dof: Vec<usize>,
}

impl Topology {
    pub fn n_nodes(&self) -> usize {
        self.node_dof.len()
    }

    /// Global DOF of `node` in direction `dir` (0 = x, 1 = y, 2 = rx, 3 = ry), if both exist.
    pub fn dof(&self, node: usize, dir: usize) -> Option<usize> {
        (dir < 4).then_some(())?;
        self.node_dof.get(node).map(|b| b + dir)
    }

    /// Global DOF of support `k` in direction `dir` (0 = x, 1 = y), if both exist.
    pub fn support_dof(&self, k: usize, dir: usize) -> Option<usize> {
        (dir < 2).then_some(())?;
        self.support_dof.get(k).map(|b| b + dir)
    }

    /// Every y DOF of a translational mass: the shaft nodes' and the supports'.
    pub fn y_dofs(&self) -> Vec<usize> {
        let mut out: Vec<usize> = self.node_dof.iter().map(|b| b + 1).collect();
        out.dedup(); // flange nodes share their DOFs
        out.extend(self.support_dof.iter().map(|b| b + 1));
        out
    }
}

/// Node names for messages: "nodes 0..n-1".
fn node_range(n: usize) -> String {
    match n {
        0 => "no nodes".into(),
        _ => format!("the rotor has nodes 0..{}", n - 1),
    }
}

impl RotorSpec {
    /// Parse a model from JSON (the fields of the model file) without validating it (the bearing
    /// layer's `RotorSpec::from_json` parses and validates). For older JSON a shaft may also be
    /// given as `{"elements": [{"length", "outer_diameter", "inner_diameter", "material"}, ...]}`.
    pub fn parse_json(s: &str) -> Result<Self> {
        let mut v: serde_json::Value = serde_json::from_str(s)
            .map_err(|e| Error::invalid("model", "", format!("not valid JSON: {e}")))?;
        if let Some(shafts) = v.get_mut("shafts").and_then(|s| s.as_array_mut()) {
            for shaft in shafts.iter_mut() {
                expand_element_list(shaft);
            }
        }
        let spec: RotorSpec = serde_path_to_error::deserialize(v).map_err(|e| {
            let path = e.path().to_string();
            Error::invalid(
                if path == "." {
                    "model".to_string()
                } else {
                    path
                },
                "",
                e.inner().to_string(),
            )
        })?;
        Ok(spec)
    }

    /// Number of nodes, couplings' flange nodes counted separately.
    pub fn n_nodes(&self) -> usize {
        self.shafts.iter().map(|s| s.n_elements() + 1).sum()
    }

    /// First global node of each shaft.
    pub fn shaft_first_nodes(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.shafts.len());
        let mut n = 0;
        for s in &self.shafts {
            out.push(n);
            n += s.n_elements() + 1;
        }
        out
    }

    /// Node numbering, DOF numbering and node positions (computed from the shafts alone).
    pub fn topology(&self) -> Topology {
        let mut node_dof = Vec::with_capacity(self.n_nodes());
        let mut positions = Vec::with_capacity(self.n_nodes());
        let mut next = 0;
        let mut z = 0.0;
        for (si, s) in self.shafts.iter().enumerate() {
            for k in 0..=s.n_elements() {
                match node_dof.last() {
                    // flange node b reuses the DOFs of flange node a
                    Some(&a) if k == 0 && si > 0 => node_dof.push(a),
                    _ => {
                        node_dof.push(next);
                        next += 4;
                    }
                }
                if k > 0 {
                    z += s.element_lengths[k - 1];
                }
                positions.push(z);
            }
        }
        let support_dof = (0..self.supports.len()).map(|k| next + 2 * k).collect();
        let n_dof = next + 2 * self.supports.len();
        Topology {
            node_dof,
            positions,
            shaft_first_nodes: self.shaft_first_nodes(),
            n_dof,
            support_dof,
        }
    }

    /// Every check the core relies on, once: ranges of every field, list lengths, node indices,
    /// the coupling count, and no two nonlinear bearings on the same DOFs (one node, or the two
    /// flange nodes of a rigid coupling). `bearing(b, path)` checks one bearing (its ranges and
    /// force law: the bearing layer's `BearingSpec::validate`, which `RotorSpec::validate` passes;
    /// [`BearingSpec::check`] for the ranges alone), in its place among the other checks.
    pub fn validate_with(&self, bearing: &dyn Fn(&BearingSpec, &str) -> Result<()>) -> Result<()> {
        if self.shafts.is_empty() {
            return Err(Error::invalid(
                "shafts",
                "[]",
                "at least one shaft is needed",
            ));
        }
        for (i, s) in self.shafts.iter().enumerate() {
            s.validate(&format!("shafts[{i}]."))?;
        }
        if self.couplings.len() + 1 != self.shafts.len() {
            let need = self.shafts.len() - 1;
            return Err(Error::invalid(
                "couplings",
                format!("{} given", self.couplings.len()),
                format!(
                    "{} shafts need {need} coupling{}",
                    self.shafts.len(),
                    if need == 1 { "" } else { "s" }
                ),
            ));
        }
        for (i, c) in self.couplings.iter().enumerate() {
            c.validate(&format!("couplings[{i}]."))?;
        }
        let top = self.topology();
        let nn = top.n_nodes();
        for (i, d) in self.disks.iter().enumerate() {
            if d.node >= nn {
                return Err(Error::invalid(
                    format!("disks[{i}].node"),
                    d.node,
                    node_range(nn),
                ));
            }
            d.validate(&format!("disks[{i}]."))?;
        }
        for (i, p) in self.point_masses.iter().enumerate() {
            if p.node >= nn {
                return Err(Error::invalid(
                    format!("point_masses[{i}].node"),
                    p.node,
                    node_range(nn),
                ));
            }
            p.validate(&format!("point_masses[{i}]."))?;
        }
        for (k, s) in self.supports.iter().enumerate() {
            s.validate(&format!("supports[{k}]."))?;
        }
        let mut owners: Vec<(usize, usize)> = Vec::new(); // (base DOF, bearing index)
        for (i, b) in self.bearings.iter().enumerate() {
            let node = b.node();
            if node >= nn {
                return Err(Error::invalid(
                    format!("bearings[{i}].node"),
                    node,
                    node_range(nn),
                ));
            }
            if let Some(k) = b.support() {
                if k >= self.supports.len() {
                    let why = match self.supports.len() {
                        0 => "the rotor has no supports".to_string(),
                        n => format!("the rotor has supports 0..{}", n - 1),
                    };
                    return Err(Error::invalid(format!("bearings[{i}].support"), k, why));
                }
            }
            if let BearingSpec::Magnetic(m) = b {
                if m.sensor_node() >= nn {
                    return Err(Error::invalid(
                        format!("bearings[{i}].sensor.node"),
                        m.sensor_node(),
                        node_range(nn),
                    ));
                }
            }
            bearing(b, &format!("bearings[{i}]."))?;
            if b.is_nonlinear() {
                let base = top.node_dof[node];
                let contact = |k: usize| matches!(self.bearings[k], BearingSpec::Contact(_));
                // a contact ring may share its node with one film (with the same support): the
                // two act together as one law (a film with its wall)
                let mut sharing = owners.iter().filter(|(d, _)| *d == base);
                let (first, second) = (sharing.next(), sharing.next());
                if let (Some(&(_, j)), None) = (first, second) {
                    if contact(i) != contact(j) && b.support() != self.bearings[j].support() {
                        return Err(Error::invalid(
                            format!("bearings[{i}].support"),
                            b.support().map_or("none (ground)".to_string(), |k| k.to_string()),
                            format!("a contact ring and the film bearing at its node (bearings[{j}]) must sit on the same support"),
                        ));
                    }
                }
                let allowed = match (first, second) {
                    (Some(&(_, j)), None) => {
                        contact(i) != contact(j) && self.bearings[j].node() == node
                    }
                    _ => false,
                };
                if let Some(&(_, j)) = first.filter(|_| !allowed) {
                    let other = self.bearings[j].node();
                    let why = if other == node {
                        format!("bearings[{j}] already acts on node {node}")
                    } else {
                        format!("bearings[{j}] acts on node {other}, the other flange node of the same rigid coupling (they share their DOFs)")
                    };
                    let hint = if matches!(b, BearingSpec::Tabulated(_))
                        || matches!(self.bearings[j], BearingSpec::Tabulated(_))
                    {
                        " (a tabulated bearing has a force law that follows the speed: give the coefficients of one node in one table)"
                    } else {
                        ""
                    };
                    return Err(Error::invalid(
                        format!("bearings[{i}].node"),
                        node,
                        format!("{why}: two nonlinear bearings cannot act on the same DOFs (but a contact ring and one film bearing can){hint}"),
                    ));
                }
                owners.push((base, i));
            }
        }
        non_negative("damping_beta", self.damping_beta)?;
        finite("gravity", self.gravity)?;
        Ok(())
    }

    /// Warnings of single components: shafts (mass, stiffness, dimensions), bearings (the
    /// messages of `bearing(b, path)`, the bearing layer's `BearingSpec::warnings`). Bearings with
    /// the same message share one warning (`bearings[0-3]`): the four equal bearings of a rotor
    /// give one line, not four.
    pub fn component_warnings_with(
        &self,
        bearing: &dyn Fn(&BearingSpec, &str) -> Vec<Warning>,
    ) -> Vec<Warning> {
        let mut out = Vec::new();
        for (i, s) in self.shafts.iter().enumerate() {
            out.extend(s.warnings(&format!("shafts[{i}].")));
        }
        let mut bearings: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, b) in self.bearings.iter().enumerate() {
            for w in bearing(b, &format!("bearings[{i}].")) {
                match bearings.iter_mut().find(|(m, _)| *m == w.message) {
                    Some((_, at)) => at.push(i),
                    None => bearings.push((w.message, vec![i])),
                }
            }
        }
        for (message, at) in bearings {
            out.push(Warning {
                field: format!("bearings[{}]", index_ranges(&at)),
                message,
            });
        }
        out
    }

    /// Warnings that need the whole rotor: a coupling offset larger than the smallest film
    /// clearance (the offset alone would push a journal into its wall).
    pub fn rotor_warnings(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        let cmin = self
            .bearings
            .iter()
            .filter_map(|b| b.clearance())
            .fold(f64::INFINITY, f64::min);
        if cmin.is_finite() {
            for (i, c) in self.couplings.iter().enumerate() {
                if c.radial_offset.abs() > cmin {
                    out.push(Warning {
                        field: format!("couplings[{i}].radial_offset"),
                        message: format!(
                            "{} m is larger than the smallest bearing clearance {} m: the journals will likely touch their walls",
                            show(c.radial_offset),
                            show(cmin)
                        ),
                    });
                }
            }
        }
        for (k, sup) in self.supports.iter().enumerate() {
            let linked = self.bearings.iter().any(|b| b.support() == Some(k));
            if !linked {
                out.push(Warning {
                    field: format!("supports[{k}]"),
                    message: "no bearing connects a shaft node to this support (give a bearing `support = k`)".into(),
                });
            } else if !sup.grounded() {
                out.push(Warning {
                    field: format!("supports[{k}]"),
                    message: "no stiffness to ground (kxx = kxy = kyx = kyy = 0): the support moves freely with the rotor".into(),
                });
            }
        }
        out
    }
}

/// `{"elements": [...]}` -> per-element lists (the older JSON form of a shaft).
fn expand_element_list(shaft: &mut serde_json::Value) {
    let Some(obj) = shaft.as_object_mut() else {
        return;
    };
    let Some(serde_json::Value::Array(elements)) = obj.remove("elements") else {
        return;
    };
    let pick = |key: &str, default: serde_json::Value| -> serde_json::Value {
        serde_json::Value::Array(
            elements
                .iter()
                .map(|e| e.get(key).cloned().unwrap_or(default.clone()))
                .collect(),
        )
    };
    obj.insert(
        "element_lengths".into(),
        pick("length", serde_json::Value::Null),
    );
    obj.insert(
        "outer_diameters".into(),
        pick("outer_diameter", serde_json::Value::Null),
    );
    obj.insert("inner_diameters".into(), pick("inner_diameter", 0.0.into()));
    obj.insert("material".into(), pick("material", serde_json::Value::Null));
}
