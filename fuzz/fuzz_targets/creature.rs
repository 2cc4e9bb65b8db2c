#![no_main]
// The creature reader; the entry point is sticky_feet::experiments::fuzzing::creature.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = sticky_feet::experiments::fuzzing::creature(data);
});
