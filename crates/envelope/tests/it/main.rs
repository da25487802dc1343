//! Integration tests of the envelope decomposition.

mod properties;
mod real_profile;
mod same_as_reference;
