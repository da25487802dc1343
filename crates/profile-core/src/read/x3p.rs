//! ISO 5436-2 / X3P reader and writer (being built).
