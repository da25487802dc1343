//! Strip profiles (being built).
