mod duffing;
mod whirl;
