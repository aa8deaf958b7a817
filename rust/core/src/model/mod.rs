//! The model description, field for field what a user writes (a model file, or the Python model
//! classes: `rotor.model_dump()` deserializes into [`RotorSpec`] as is), validated here once.
//!
//! * Every struct refuses unknown fields; bearings are tagged by `kind` (`"linear"`, `"short"`,
//!   `"mr"`, `"finite"`): adding a bearing kind means adding a variant to [`BearingSpec`] and its
//!   arms.
//! * [`RotorSpec::validate`] checks ranges and cross-field rules and names the offending field by
//!   its path (`shafts[0].element_lengths[2]`); [`RotorSpec::warnings`] reports valid but
//!   implausible models (units slips, approximations outside their range).
//! * [`RotorSpec::topology`] owns the node numbering: nodes are numbered globally from the left
//!   end, 0-based; a shaft of k elements adds k + 1 nodes; a [`RigidCoupling`] ties the last node
//!   of one shaft to the first node of the next, and the two flange nodes share their DOFs (the
//!   misalignment is a prescribed offset between them: the coupling force law of the FE layer).
//!   Every node has the DOFs `[x, y, rx, ry]`.
//!
//! This layer names only the foundation (`error`): the checks that need a force law or an
//! element matrix (building each bearing once, the finite film's derived constants) are the
//! bearing layer's, in `RotorSpec::validate`, `RotorSpec::from_json` and `RotorSpec::warnings`
//! (`bearing/validate.rs`), which run this layer's [`RotorSpec::validate_with`] with them.
//!
//! Files by topic: `shaft` (material, per-element values, shafts), `section` (cross-section
//! properties), `element` (layers and element options), `disk`, `coupling` (rigid couplings,
//! misalignment model), `bearings` (the bearing specs tagged by `kind`), `finite`, `sfd` and
//! `circuit` (the specs of the finite film, the squeeze-film damper and the magnetic circuit),
//! `control` (the magnetic bearing, its sensor and controller),
//! `tabulated`, `supports`, `rotor` (the whole rotor, its numbering and checks), `schema` (the
//! JSON Schema of the model).

use std::fmt;

use crate::error::{Error, Result};

mod bearings;
pub mod circuit;
pub mod contact;
pub mod control;
mod coupling;
mod disk;
mod element;
pub mod finite;
mod rotor;
mod schema;
pub mod section;
pub mod sfd;
mod shaft;
mod supports;
mod tabulated;
#[cfg(test)]
pub(crate) mod tests;

pub use bearings::{
    BearingSpec, LinearBearing, MmfConvention, MrBearingSpec, ShortBearingSpec, YieldLaw,
    YieldLawKind,
};
pub use circuit::{BhCurve, MagneticCircuitSpec};
pub use contact::ContactRingSpec;
pub use control::{
    ControllerSpec, MagneticBearingSpec, PidSpec, SensorKind, SensorSpec, StateSpaceSpec,
};
pub use coupling::{MisalignmentModel, RigidCoupling};
pub use disk::Disk;
pub use element::{
    ElementOptions, Indices, Layer, LayerSection, ShearCoefficient, Span, MAX_LAYER_ELEMENTS,
};
pub use finite::FiniteBearingSpec;
pub use rotor::{RotorSpec, Topology};
pub use schema::model_schema;
pub use sfd::SqueezeFilmDamperSpec;
pub(crate) use shaft::index_ranges;
pub use shaft::{
    Element, Material, PerElement, Shaft, MASS_RATIO, MAX_PLAUSIBLE, REPRESENTABLE, STEEL,
    STIFFNESS_RATIO,
};
pub use supports::{PointMass, Support};
pub use tabulated::{
    Extrapolation, Interpolation, TabulatedBearingSpec, MAX_TABLE_SPEEDS, TABLE_NAMES,
};

// ---------------------------------------------------------------------------------------------
// checks

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite and >= 0"))
    }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid_number(field, v, "must be finite"))
    }
}

/// A plausibility warning: the model is valid but probably not what was meant.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Path of the component or field, e.g. `bearings[1]`.
    pub field: String,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}
