mod apf;
mod astar;
mod bspline;
pub mod common;
mod offline;
