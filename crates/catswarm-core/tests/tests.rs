//! The core crate's integration tests: one binary, one module per subject (faster to link).

mod online;
