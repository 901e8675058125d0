#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    // The same file beside either domain: its checks depend on the domain's features.
    cas_fuzz::bundle_with(cas_fuzz::Companions::Campus, "levels.ron", data);
    cas_fuzz::bundle_with(cas_fuzz::Companions::Av, "levels.ron", data);
});
