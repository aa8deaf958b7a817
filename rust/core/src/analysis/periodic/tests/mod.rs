mod duffing;
mod forced_linear;
mod interrupt;
mod linearized;
pub(crate) mod supports;
pub(crate) mod whirl;
