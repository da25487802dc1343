//! ISO 25178-7 / BCR SDF reader (being built).
