//! Fuzzes the .vti volume reader and the surfaces of what it reads.
#![no_main]

#[path = "volume_check.rs"]
mod volume_check;

libfuzzer_sys::fuzz_target!(|data: &[u8]| volume_check::check(data, "vti"));
