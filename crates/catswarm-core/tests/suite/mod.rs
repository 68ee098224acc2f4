mod apf;
mod astar;
mod bspline;
mod common;
mod offline;
