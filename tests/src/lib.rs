//! `quatvo-tests`: holds no library code. Its `tests/` folder has the
//! cross-crate integration tests, the property tests and the tidy checks
//! (layering, file headers) of the workspace.
