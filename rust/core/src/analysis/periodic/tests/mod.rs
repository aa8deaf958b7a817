mod duffing;
mod forced_linear;
mod linearized;
pub(crate) mod whirl;
