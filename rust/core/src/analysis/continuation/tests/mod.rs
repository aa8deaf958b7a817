mod alpha;
mod dedup;
mod duffing;
mod whirl;
