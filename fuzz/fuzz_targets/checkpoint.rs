#![no_main]
// The checkpoint reader; the entry point is sticky_feet::experiments::fuzzing::checkpoint.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = sticky_feet::experiments::fuzzing::checkpoint(data);
});
