//! The core crate's integration tests: one binary (faster to link on 2 cores), one module per
//! subject.

mod bench;
mod collisions;
mod common;
mod continuous;
mod dynamic;
mod fuzz;
mod lacam;
mod online;
mod paper;
mod props;
mod refine;
mod report;
mod suite;
mod verify;
