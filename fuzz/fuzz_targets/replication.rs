#![no_main]
// The replication reader; the entry point is sticky_feet::experiments::fuzzing::replication.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = sticky_feet::experiments::fuzzing::replication(data);
});
