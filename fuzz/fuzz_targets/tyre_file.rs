//! Bytes as a tyre file (TOML or JSON) through `TyreParams::from_toml_str` / `from_json_str`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| tyre_contact_fuzz::tyre_file(data));
