#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| kobuchi_fuzz::prism_structured(data));
