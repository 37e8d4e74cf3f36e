#![no_main]
mod common;
libfuzzer_sys::fuzz_target!(|data: &[u8]| common::check(data, fuzzypilot_fuzzy::Format::Fll));
