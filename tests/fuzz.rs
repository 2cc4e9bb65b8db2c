//! Fuzzing the three readers (creature files, scenario files, the original format) with
//! proptest: mutated copies of the corpus (`tests/fuzz-corpus`, plus the shipped files) and raw
//! noise. Every input must give `Ok` (and then a valid body) or a clear error — never a panic, a
//! hang, or an allocation that the input's size does not bound.
//!
//! CI runs a bounded pass (256 cases a target). A longer one:
//! `PROPTEST_CASES=200000 cargo test --release --test fuzz`.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use proptest::prelude::*;
use sticky_feet::body::creature::CreatureDesc;
use sticky_feet::io::original::OriginalFile;
use sticky_feet::io::population::LoadedScenario;

fn corpus(ext: &str) -> Vec<(PathBuf, String)> {
    let mut dirs = vec![repo().join("tests/fuzz-corpus")];
    dirs.push(match ext {
        "txt" => repo().join("tests/data/turk-files"),
        _ => repo().join("assets/creatures"),
    });
    dirs.push(repo().join("scenarios"));
    let mut files = Vec::new();
    for d in dirs {
        for e in std::fs::read_dir(&d).expect("corpus folder") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == ext) {
                let text = std::fs::read_to_string(&p).expect("corpus file");
                // The original program's files are large: their first 3,000 characters are
                // enough (the shipped RON files are read whole, as they must parse).
                let cut = if ext == "txt" {
                    text.char_indices().nth(3000).map_or(text.len(), |(i, _)| i)
                } else {
                    text.len()
                };
                files.push((p, text[..cut].to_string()));
            }
        }
    }
    assert!(files.len() >= 3, "corpus for .{ext}");
    files
}

/// One edit of a text: replace, insert or delete a run, or cut the text short.
#[derive(Debug, Clone)]
enum Edit {
    Replace(usize, String),
    Insert(usize, String),
    Delete(usize, usize),
    Truncate(usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let token = prop_oneof![
        "[ -~]{0,6}",
        Just("(".to_string()),
        Just(")".to_string()),
        Just(",".to_string()),
        Just("-1".to_string()),
        Just("1e308".to_string()),
        Just("NaN".to_string()),
        Just("99999999999".to_string()),
        Just("\n".to_string()),
        Just("creature_start 4096 4096\n".to_string()),
        Just("Some(".to_string()),
        Just("[[[[[[[[[[[[[[[[".to_string()),
    ];
    let edit = prop_oneof![
        (any::<usize>(), token.clone()).prop_map(|(i, t)| Edit::Replace(i, t)),
        (any::<usize>(), token).prop_map(|(i, t)| Edit::Insert(i, t)),
        (any::<usize>(), 1..20usize).prop_map(|(i, n)| Edit::Delete(i, n)),
        any::<usize>().prop_map(Edit::Truncate),
    ];
    proptest::collection::vec(edit, 1..6)
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
        match e {
            Edit::Replace(i, t) => {
                let k = at(*i, s.len()).min(s.len().saturating_sub(1));
                let end = (k + t.chars().count()).min(s.len());
                s.splice(k..end, t.chars());
            }
            Edit::Insert(i, t) => {
                let k = at(*i, s.len());
                s.splice(k..k, t.chars());
            }
            Edit::Delete(i, n) => {
                let k = at(*i, s.len());
                let end = (k + n).min(s.len());
                s.drain(k..end);
            }
            Edit::Truncate(i) => s.truncate(at(*i, s.len())),
        }
    }
    s.into_iter().collect()
}

fn check_creature(text: &str, path: &Path) {
    if let Ok(desc) = CreatureDesc::from_ron(text, path) {
        desc.validate().expect("an accepted body is valid");
    }
}

fn check_scenario(text: &str, path: &Path) {
    if let Ok(loaded) = LoadedScenario::from_ron(text, path) {
        assert!(!loaded.groups.is_empty());
        for g in &loaded.groups {
            g.desc.validate().expect("an accepted body is valid");
        }
    }
}

fn check_original(text: &str, path: &Path) {
    if let Ok(file) = OriginalFile::parse_with(text, path, true) {
        for c in &file.creatures {
            c.body.validate().expect("an accepted body is valid");
        }
        // What was read writes and reads back the same.
        let again =
            OriginalFile::parse(&file.write(), Path::new("again.txt")).expect("written text reads");
        assert_eq!(again.creatures.len(), file.creatures.len());
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn creature_files_never_panic(pick in any::<usize>(), e in edits()) {
        let files = corpus("ron");
        let (path, text) = &files[pick % files.len()];
        check_creature(&apply(text, &e), path);
    }

    #[test]
    fn scenario_files_never_panic(pick in any::<usize>(), e in edits()) {
        let files = corpus("ron");
        let (path, text) = &files[pick % files.len()];
        check_scenario(&apply(text, &e), path);
    }

    #[test]
    fn original_files_never_panic(pick in any::<usize>(), e in edits()) {
        let files = corpus("txt");
        let (path, text) = &files[pick % files.len()];
        check_original(&apply(text, &e), path);
    }

    #[test]
    fn noise_never_panics(noise in "(?s).{0,400}") {
        let p = Path::new("noise");
        check_creature(&noise, p);
        check_scenario(&noise, p);
        check_original(&noise, p);
    }
}

#[test]
fn the_corpus_itself_reads() {
    for (path, text) in corpus("ron") {
        if path.starts_with(repo().join("assets"))
            || path.ends_with("lone-point.ron")
            || path.ends_with("sensor.ron")
        {
            CreatureDesc::from_ron(&text, &path).unwrap_or_else(|e| panic!("{e}"));
        }
        // Replication files: `replication.ron` and the study's arms, `study_*.ron`.
        let study_arm = path
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("study_"));
        if path.ends_with("replication.ron") || study_arm {
            sticky_feet::experiments::replication::Replication::load(&path)
                .unwrap_or_else(|e| panic!("{e}"));
            continue;
        }
        if path.starts_with(repo().join("scenarios")) || path.ends_with("scenario-min.ron") {
            LoadedScenario::from_ron(&text, &path).unwrap_or_else(|e| panic!("{e}"));
        }
    }
    let p = repo().join("tests/fuzz-corpus/original-min.txt");
    let f = OriginalFile::load(&p).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        f.creatures[0].body.segments[0]
            .sensor
            .as_ref()
            .map(|s| s.strength),
        Some(0.1f32 as f64)
    );
}
