//! Integration tests of the envelope decomposition.

mod properties;
mod real_profile;
