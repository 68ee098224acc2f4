//! The core crate's integration tests: one binary (faster to link on 2 cores), one module per
//! subject.

mod bench;
mod dynamic;
mod lacam;
mod online;
mod suite;
mod verify;
