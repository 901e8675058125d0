#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cas_fuzz::bundle_with(cas_fuzz::Companions::Generic, "domain.ron", data);
});
