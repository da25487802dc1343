//! Bytes as a file of format `Grid` through `profile_core::read::read_path`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use profile_core::read::Format;

fuzz_target!(|data: &[u8]| tyre_contact_fuzz::read_as(Format::Grid, data));
