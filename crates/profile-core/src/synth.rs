//! Synthetic surfaces (being built).
