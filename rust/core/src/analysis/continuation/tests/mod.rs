mod dedup;
mod duffing;
mod whirl;
