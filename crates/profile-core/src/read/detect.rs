//! Format detection by content (being built).
