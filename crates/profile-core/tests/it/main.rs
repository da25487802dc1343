//! Integration tests of profile-core, one module per area.

mod crg;
mod formats;
mod fuzz_corpus;
mod limits;
mod readers;
mod stream;
mod surface;
mod texture;
