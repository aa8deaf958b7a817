mod duffing;
mod forced_linear;
mod linearized;
mod whirl;
