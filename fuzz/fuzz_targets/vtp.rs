//! Fuzzes the vtp reader: any bytes give a valid mesh or an error, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vena_mesh::{Format, LoadOptions};

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions { format: Some(Format::Vtp), ..LoadOptions::default() };
    if let Ok(loaded) = vena_mesh::load_bytes(data, "fuzz.vtp", &options) {
        loaded.mesh.validate().expect("a loaded mesh keeps its invariants");
    }
});
