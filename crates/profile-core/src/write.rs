//! Writers (being built).
