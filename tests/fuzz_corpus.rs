//! The smoke pass of the fuzz targets (`fuzz/`, see docs/errors.md, "Fuzzing"): every committed
//! seed of every target (`fuzz/corpus/<target>/`) goes through that target's entry point in
//! `sticky_feet::experiments::fuzzing` and must be accepted (each seed is a valid file of its kind); every
//! reproducer the fuzzer found (`fuzz/artifacts-found/<target>/`) and every file of both corpora
//! goes through every entry point and must not panic; and no input takes 5 s or more.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::repo;
use sticky_feet::experiments::fuzzing::{TARGETS, Target};

const LIMIT: Duration = Duration::from_secs(5);

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Runs `target` on the file, within the time limit; whether it was accepted.
fn feed(name: &str, target: Target, file: &Path) -> bool {
    let data = std::fs::read(file).expect("corpus file");
    let start = Instant::now();
    let accepted = target(&data);
    let took = start.elapsed();
    assert!(took < LIMIT, "{name} took {took:?} on {}", file.display());
    accepted
}

#[test]
fn every_seed_is_accepted_by_its_target() {
    for (name, target) in TARGETS {
        let seeds = files(&repo().join("fuzz/corpus").join(name));
        assert!(!seeds.is_empty(), "no seed for {name}");
        for seed in &seeds {
            assert!(
                feed(name, target, seed),
                "{name} refuses its seed {}",
                seed.display()
            );
        }
    }
}

#[test]
fn every_file_goes_through_every_target() {
    let mut all = files(&repo().join("tests/fuzz-corpus"));
    for (name, _) in TARGETS {
        all.extend(files(&repo().join("fuzz/corpus").join(name)));
        all.extend(files(&repo().join("fuzz/artifacts-found").join(name)));
    }
    for file in &all {
        for (name, target) in TARGETS {
            feed(name, target, file);
        }
    }
}

#[test]
fn what_is_not_its_kind_is_refused() {
    let creature = repo().join("fuzz/corpus/creature/ancestor.ron");
    let scenario = repo().join("fuzz/corpus/scenario/ancestor_alone.ron");
    let checkpoint = repo().join("fuzz/corpus/checkpoint/ancestor_alone.json");
    for (name, target) in TARGETS {
        for (file, kind) in [
            (&creature, "creature"),
            (&scenario, "scenario"),
            (&checkpoint, "checkpoint"),
        ] {
            if name != kind {
                assert!(!feed(name, target, file), "{name} accepts a {kind}");
            }
        }
        assert!(
            !target(&[0xff, 0xfe, 0]),
            "{name} accepts bytes that are not UTF-8"
        );
        // An empty file of the original program is one with no creature, which is allowed.
        assert_eq!(target(b""), name == "original", "{name} on an empty file");
    }
}

/// Found by the `original` target: `counter -00059999999999990 …` is read as a `u64` (the
/// negative number cast) and written back as `counter 18446684073709551626 …`, which the reader
/// refuses. Fixed: a negative counter is an error naming its line.
#[test]
fn a_negative_counter_is_refused() {
    use sticky_feet::io::original::OriginalFile;
    let p = repo().join("fuzz/artifacts-found/original/negative-counter.txt");
    let text = std::fs::read_to_string(&p).expect("reproducer");
    let e = OriginalFile::parse_with(&text, &p, true).expect_err("a negative counter is refused");
    assert!(e.to_string().contains("negative-counter.txt:"), "{e}");
}

/// Found by the `checkpoint` target: a checkpoint whose type 0 has a segment naming point 8 of
/// a two-point body loads; once restored, the first capture's child is born from that body and
/// the mutation panics (`index out of bounds` in `valences`, src/evolution/mutation.rs, from
/// `reproduce` → `mutated_copy` → `try_mutate_once` → `fuse_dangling_ends`). The fix (check
/// the types' bodies, as creature files are checked) is in `Checkpoint::validate`.
#[test]
fn a_checkpoint_with_a_bad_type_body_is_refused() {
    refused("type-segment-out-of-range.json");
}

fn refused(name: &str) {
    use sticky_feet::io::checkpoint::Checkpoint;
    let p = repo().join("fuzz/artifacts-found/checkpoint").join(name);
    let text = std::fs::read_to_string(&p).expect("reproducer");
    let e = Checkpoint::from_json(&text, &p).expect_err("the checkpoint is refused");
    assert!(e.to_string().contains("types[0].description"), "{e}");
}

/// Found by the `checkpoint` target (with overflow checks): a checkpoint whose type 0 has a
/// point at x = 6.7·10¹⁰⁹ loads; the first child born from it is placed with a box so large that
/// its cell range overflows (`attempt to subtract with overflow` in `Occupancy::covered`,
/// src/evolution/placement.rs:166, from `reproduce` → `free_pose` → `place_randomly` → `is_clear`). A
/// scenario refuses such a body (it must span under a quarter of the world); a checkpoint does
/// not. Fixed: `Checkpoint::validate` holds the types' bodies to the scenario's rule.
#[test]
fn a_checkpoint_with_a_huge_type_body_is_refused() {
    refused("type-body-too-large-placement-overflow.json");
}
