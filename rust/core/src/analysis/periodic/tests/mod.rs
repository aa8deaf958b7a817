mod duffing;
mod forced_linear;
mod linearized;
pub(crate) mod supports;
pub(crate) mod whirl;
