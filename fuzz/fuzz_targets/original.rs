#![no_main]
// The original reader; the entry point is sticky_feet::experiments::fuzzing::original.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = sticky_feet::experiments::fuzzing::original(data);
});
