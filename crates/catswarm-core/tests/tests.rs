//! The core crate's one integration-test binary (one module per subject: faster to link).

mod verify;
