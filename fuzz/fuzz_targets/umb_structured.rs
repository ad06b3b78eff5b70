#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| kobuchi_fuzz::umb_structured(data));
