//! catswarm-viz's figures, checked as a person would look at them: the elements a reader needs
//! are there, maps are not upside down, the GIF plays and stays small, the HTML needs no network.
//! One test binary for the crate (faster to link); each test is named after what it guards.

mod common;
mod gif;
mod html;
mod svg;
