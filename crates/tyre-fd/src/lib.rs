//! # tyre-fd
//! Finite-difference tyre belt (placeholder while the crate is built).
