//! ISO 13473-1 mean profile depth (being built).
