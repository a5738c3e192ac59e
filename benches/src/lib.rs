//! `quatvo-benches`: holds no library code. Its `benches/` are the
//! criterion benches (`cargo bench -p quatvo-benches`): `plant_step`,
//! `avoidance` (beside dodgy_3d's ORCA) and `closed_loop`. They live in
//! their own package so that `cargo test --workspace` builds neither
//! criterion nor dodgy_3d.
