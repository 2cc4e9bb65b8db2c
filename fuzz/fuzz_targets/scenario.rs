#![no_main]
// The scenario reader; the entry point is sticky_feet::experiments::fuzzing::scenario.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = sticky_feet::experiments::fuzzing::scenario(data);
});
