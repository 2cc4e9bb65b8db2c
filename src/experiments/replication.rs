//! The paper's two experiments over many runs: `stickyfeet tournament` (two tiers: groups of
//! types, then their winners) and `stickyfeet replicate` (the whole study: lone-ancestor runs,
//! a between-generation contest per run, the tournament over the runs' final winners, and a
//! report).
//!
//! Every contest and tournament encounter is written as a scenario file in the output folder
//! (creatures named by checkpoint and type, `…/step_NNNNNNNNNN.json#T`) and run from it, so any
//! one of them can be rerun alone with `stickyfeet contest FILE`. The folder of a replication:
//!
//! | path | what |
//! |---|---|
//! | `runs/seed_NNNN/` | the lone-ancestor runs (a `stickyfeet batch`), checkpoints at 25 % and 100 % |
//! | `contests/seed_NNNN/` | the between-generation contest of each run: `scenario.ron`, `summary.json`, … |
//! | `tournament/tier1_K/`, `tournament/final/` | the tournament's encounters |
//! | `report/contests.csv` | one row per run: seed, earlier and later type, their captures, outcome |
//! | `report/figure5.svg`, `.png` | captures by the earlier against the later creature, diagonal drawn |
//! | `report/bracket.md` | the tournament, tier by tier |
//! | `report/winners.svg`, `.png` | gallery of the tournament's entrants, the final's winner first |
//! | `report/report.md`, `report/report.json` | the counts with a 95 % interval, the disk the replication takes, and the rest |
//!
//! Everything already finished (a run's `summary.json`, a contest's) is kept and skipped, so an
//! interrupted replication resumes where it stopped.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::experiments::against_paper;
use crate::io::checkpoint::Checkpoint;
use crate::io::output::write_atomic;
use crate::io::population::LoadedScenario;
use crate::sim::run::{RunOptions, Start, execute};

/// A replication file (`scenarios/replication.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Replication {
    /// A plain name (the default output folder is `runs/<name>`).
    #[serde(deserialize_with = "crate::base::bounds::plain_name")]
    pub name: String,
    /// The lone-ancestor scenario each run starts from (relative to this file).
    pub world: String,
    pub runs: u64,
    #[serde(default = "one")]
    pub first_seed: u64,
    /// Steps of each run (default: the world scenario's).
    #[serde(default)]
    pub steps: Option<u64>,
    /// The earlier creature is the most numerous type at this fraction of the run.
    #[serde(default = "quarter")]
    pub early_fraction: f64,
    pub contest: ContestSpec,
    pub tournament: TournamentSpec,
}

fn one() -> u64 {
    1
}

fn quarter() -> f64 {
    0.25
}

/// One between-generation contest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContestSpec {
    /// Copies of each of the two types.
    pub copies: u32,
    pub steps: u64,
}

/// A two-tier tournament.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TournamentSpec {
    /// Types per encounter in the first tier (the winners then meet in the final).
    pub group: usize,
    /// Copies of each type in an encounter.
    pub copies: u32,
    /// Step cap of an encounter (then the most numerous type wins, reported as such).
    pub steps: u64,
    pub seed: u64,
}

impl Replication {
    /// Reads a replication file; one error naming the file and the line if it is not one.
    pub fn load(path: &Path) -> Result<Replication> {
        let text = crate::base::input::read_text(path, "read the replication file")?;
        Replication::from_ron(&text, path)
    }

    /// As [`Replication::load`], from the file's text; `path` names it in errors. Checks the
    /// same things, as `load` does.
    pub fn from_ron(text: &str, path: &Path) -> Result<Replication> {
        let r: Replication = crate::body::creature::ron_options()
            .from_str(text)
            .map_err(|e| Error::ron(path, &e))?;
        let bad = |what: &str| Err(Error::input(path, None, what.to_string()));
        r.check().or_else(|what| bad(&what))?;
        Ok(r)
    }

    /// The plan's rules, for the file and for the command line's values alike (checked again
    /// once flags are applied, before the first step): counts of at least 1 and within what a
    /// world may hold, an early checkpoint that is not a checkpoint every step.
    pub fn check(&self) -> std::result::Result<(), String> {
        let r = self;
        let most = crate::io::scenario::MAX_CREATURES;
        if r.runs == 0 || r.runs > 100_000 {
            return Err(format!("runs is {}: give 1 to 100000", r.runs));
        }
        if r.steps == Some(0) {
            return Err("steps must be at least 1".into());
        }
        if !(r.early_fraction >= 0.001 && r.early_fraction < 1.0) {
            return Err(format!(
                "early_fraction is {}: it must be at least 0.001 and below 1 (the paper's is 0.25; a smaller one would checkpoint all but every step)",
                r.early_fraction
            ));
        }
        let contest = u64::from(r.contest.copies) * 2;
        if contest > most {
            return Err(format!(
                "contest: copies is {}, so a contest would hold {} creatures, more than the {most} a world may hold: lower it",
                r.contest.copies, contest
            ));
        }
        let group = u64::from(r.tournament.copies).saturating_mul(r.tournament.group as u64);
        if group > most {
            return Err(format!(
                "tournament: a group of {} entrants with {} copies each would hold {group} creatures, more than the {most} a world may hold: lower them",
                r.tournament.group, r.tournament.copies
            ));
        }
        if r.contest.copies == 0 || r.contest.steps == 0 {
            return Err("contest: copies and steps must be at least 1".into());
        }
        if r.tournament.group < 2 || r.tournament.copies == 0 || r.tournament.steps == 0 {
            return Err("tournament: group must be at least 2, copies and steps at least 1".into());
        }
        Ok(())
    }
}

/// What the command line may change in a replication file (`replicate`, and every arm of a
/// `study` alike): each `None` leaves the file's value.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides {
    pub runs: Option<u64>,
    pub steps: Option<u64>,
    pub contest_steps: Option<u64>,
    pub tournament_steps: Option<u64>,
}

impl Overrides {
    /// `config` with these values in place of its own (counts of at least 1).
    pub fn apply_to(&self, config: &mut Replication) {
        if let Some(r) = self.runs {
            config.runs = r.max(1);
        }
        if self.steps.is_some() {
            config.steps = self.steps;
        }
        if let Some(s) = self.contest_steps {
            config.contest.steps = s.max(1);
        }
        if let Some(s) = self.tournament_steps {
            config.tournament.steps = s.max(1);
        }
    }
}

/// A creature type taking part in a tournament: a label for people and a creature reference
/// (`…/types.ron#T` or `…/step_….json#T`, absolute or relative to the current folder).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Entrant {
    pub label: String,
    pub creature: PathBuf,
    pub species: u32,
}

/// The most numerous type with a mouth in a checkpoint (ties: the lower type index): (type,
/// name, count). `None` if no creature with a mouth is alive.
pub fn most_numerous(checkpoint: &Checkpoint) -> Option<(u32, String, u64)> {
    checkpoint
        .types
        .iter()
        .filter(|(_, t)| t.alive > 0 && t.description.as_ref().is_some_and(|d| d.mouth.is_some()))
        .max_by(|a, b| a.1.alive.cmp(&b.1.alive).then(b.0.cmp(a.0)))
        .map(|(&i, t)| (i, t.name.clone(), t.alive))
}

/// The checkpoint file of step `step` of the run in `run`.
pub fn checkpoint_path(run: &Path, step: u64) -> PathBuf {
    run.join("checkpoints")
        .join(format!("step_{step:010}.json"))
}

/// `target` relative to folder `base` (both made absolute first), for scenario files that move
/// with their folder.
fn relative(target: &Path, base: &Path) -> PathBuf {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (t, b) = (abs(target), abs(base));
    let tc: Vec<_> = t.components().collect();
    let bc: Vec<_> = b.components().collect();
    let common = tc.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return t;
    }
    let mut out = PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c);
    }
    out
}

fn creature_ref(e: &Entrant, dir: &Path) -> String {
    let path = e.creature.to_string_lossy();
    let (file, index) = path.rsplit_once('#').unwrap_or((&path, "0"));
    format!("{}#{index}", relative(Path::new(file), dir).display())
}

/// Whether a unit of work (a contest, a tournament encounter) is run when it is not finished, or
/// only read back (`Read`: `None` for one not finished).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Play {
    Run,
    Read,
}

/// Writes the scenario of one encounter into `dir` and runs it there (skipped if it already
/// finished); returns its summary. With [`Play::Read`] it writes and runs nothing: `None` if the
/// encounter has not finished.
fn encounter(
    dir: &Path,
    name: &str,
    rule: &str,
    seed: u64,
    steps: u64,
    entrants: &[(&Entrant, u32)],
    play: Play,
) -> Result<Option<ContestRecord>> {
    let file = dir.join("scenario.ron");
    let summary_path = dir.join(crate::io::output::SUMMARY);
    let mut text = format!(
        "// Written by stickyfeet; run it again with `stickyfeet contest scenario.ron`.\n(\n    name: \"{name}\",\n    seed: {seed},\n    steps: {steps},\n    evolution: (rule: {rule}),\n    population: [\n"
    );
    for (e, copies) in entrants {
        text.push_str(&format!(
            "        // {}\n        (creature: \"{}\", count: {copies}),\n",
            e.label,
            creature_ref(e, dir)
        ));
    }
    text.push_str("    ],\n    output: (census_every: 10000),\n)\n");
    // A finished encounter is reused only if it is this very encounter: a batch that grew since
    // (more runs, so other entrants) or other settings run it again.
    let same = summary_path.exists()
        && std::fs::read_to_string(&file).is_ok_and(|written| written == text);
    if !same {
        if play == Play::Read {
            return Ok(None);
        }
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the folder", e))?;
        write_atomic(&file, text.as_bytes())?;
        let loaded = LoadedScenario::load(&file)?;
        let options = RunOptions {
            out: dir.to_path_buf(),
            overwrite: true,
            quiet: true,
            threads: 1,
            pictures: None,
        };
        execute(Start::Fresh(loaded), &options)?;
    }
    read_result(&summary_path).map(Some)
}

/// The `contest` section of a `summary.json`, as read back.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct ContestRecord {
    pub types: Vec<String>,
    pub captures: std::collections::BTreeMap<String, u64>,
    pub alive: std::collections::BTreeMap<String, u64>,
    pub winner: Option<String>,
    pub decided_by: String,
    pub decided_at: Option<u64>,
}

fn read_result(path: &Path) -> Result<ContestRecord> {
    #[derive(Deserialize)]
    struct S {
        contest: Option<ContestRecord>,
    }
    let text = crate::base::input::read_text(path, "read the summary")?;
    let s: S = serde_json::from_str(&text)
        .map_err(|e| Error::Usage(format!("{}: not a contest summary: {e}", path.display())))?;
    s.contest
        .ok_or_else(|| Error::Usage(format!("{}: has no contest section", path.display())))
}

/// Runs `jobs` at a time of `tasks`, in order of their index; the first error stops the rest.
pub(crate) fn parallel<T: Send>(
    count: usize,
    jobs: usize,
    task: &(dyn Fn(usize) -> Result<T> + Sync),
    on_done: &(dyn Fn() + Sync),
) -> Result<Vec<T>> {
    let next = Mutex::new(0usize);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..count).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(count.max(1)) {
            scope.spawn(|| {
                loop {
                    let k = {
                        let Ok(mut n) = next.lock() else { return };
                        let k = *n;
                        *n += 1;
                        k
                    };
                    if k >= count {
                        return;
                    }
                    let r = task(k);
                    let failed = r.is_err();
                    if let Ok(mut all) = results.lock() {
                        all[k] = Some(r);
                    }
                    on_done();
                    if failed {
                        if let Ok(mut n) = next.lock() {
                            *n = count;
                        }
                        return;
                    }
                }
            });
        }
    });
    let all = results
        .into_inner()
        .map_err(|_| Error::Usage("a worker thread panicked".into()))?;
    let mut out = Vec::with_capacity(count);
    for r in all {
        match r {
            Some(Ok(v)) => out.push(v),
            Some(Err(e)) => return Err(e),
            None => return Err(Error::Usage("a task did not run".into())),
        }
    }
    Ok(out)
}

/// One encounter of a tournament, for the bracket.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Encounter {
    pub folder: String,
    pub entrants: Vec<String>,
    /// Label of the winner (the first listed of the leaders if the encounter was a tie).
    pub winner: String,
    pub decided_by: String,
    pub decided_at: Option<u64>,
    /// Creatures of each entrant alive at the end, in entrant order.
    pub alive: Vec<u64>,
}

/// A two-tier tournament's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bracket {
    pub tier1: Vec<Encounter>,
    pub final_: Option<Encounter>,
    pub champion: String,
}

impl Bracket {
    /// The bracket as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "# Tournament\n\n## Tier one\n\n| encounter | entrants | winner | decided by | at step |\n|---|---|---|---|---|\n",
        );
        let row = |s: &mut String, e: &Encounter| {
            let entrants: Vec<String> = e
                .entrants
                .iter()
                .zip(&e.alive)
                .map(|(n, a)| format!("{n} ({a})"))
                .collect();
            s.push_str(&format!(
                "| {} | {} | **{}** | {} | {} |\n",
                e.folder,
                entrants.join(", "),
                e.winner,
                e.decided_by,
                e.decided_at.map_or("–".to_string(), |s| s.to_string())
            ));
        };
        for e in &self.tier1 {
            row(&mut s, e);
        }
        if let Some(f) = &self.final_ {
            s.push_str("\n## Final\n\n| encounter | entrants | winner | decided by | at step |\n|---|---|---|---|---|\n");
            row(&mut s, f);
        }
        s.push_str(&format!(
            "\nChampion: **{}**\n\n(In parentheses: creatures alive at the end.)\n",
            self.champion
        ));
        s
    }
}

/// Plays (or, with [`Play::Read`], reads back) the encounter of `group` in `dir/folder`: `None`
/// if it is read and has not finished.
pub(crate) fn decide(
    dir: &Path,
    folder: &str,
    group: &[Entrant],
    spec: &TournamentSpec,
    play: Play,
) -> Result<Option<(Encounter, Entrant)>> {
    let copies: Vec<(&Entrant, u32)> = group.iter().map(|e| (e, spec.copies)).collect();
    let Some(result) = encounter(
        &dir.join(folder),
        folder,
        "Tournament",
        spec.seed,
        spec.steps,
        &copies,
        play,
    )?
    else {
        return Ok(None);
    };
    let alive: Vec<u64> = result
        .types
        .iter()
        .map(|n| result.alive.get(n).copied().unwrap_or(0))
        .collect();
    let winner_index = result
        .winner
        .as_ref()
        .and_then(|w| result.types.iter().position(|n| n == w))
        .unwrap_or_else(|| {
            // A tie: the first listed of the most numerous.
            let top = alive.iter().copied().max().unwrap_or(0);
            alive.iter().position(|&a| a == top).unwrap_or(0)
        });
    let winner = group
        .get(winner_index)
        .cloned()
        .ok_or_else(|| Error::Usage(format!("{folder}: the winner is not an entrant")))?;
    Ok(Some((
        Encounter {
            folder: folder.to_string(),
            entrants: group.iter().map(|e| e.label.clone()).collect(),
            winner: winner.label.clone(),
            decided_by: if result.winner.is_some() {
                result.decided_by.clone()
            } else {
                "tie: first listed of the most numerous".to_string()
            },
            decided_at: result.decided_at,
            alive,
        },
        winner,
    )))
}

/// The first tier's groups of a tournament of `entrants`, in order.
pub fn tier1_groups<'a>(entrants: &'a [Entrant], spec: &TournamentSpec) -> Vec<&'a [Entrant]> {
    entrants.chunks(spec.group.max(1)).collect()
}

/// The folder of the `k`-th (0-based) first-tier group.
pub fn group_folder(k: usize) -> String {
    format!("tier1_{:02}", k + 1)
}

/// Plays (or reads back) the `k`-th first-tier group, `group`, in `dir`: a lone last entrant
/// advances without an encounter. `None` if it is read and has not finished.
pub fn play_group(
    dir: &Path,
    k: usize,
    group: &[Entrant],
    spec: &TournamentSpec,
    play: Play,
) -> Result<Option<(Encounter, Entrant)>> {
    if let [lone] = group {
        return Ok(Some((
            Encounter {
                folder: group_folder(k),
                entrants: vec![lone.label.clone()],
                winner: lone.label.clone(),
                decided_by: "bye".into(),
                decided_at: None,
                alive: vec![u64::from(spec.copies)],
            },
            lone.clone(),
        )));
    }
    decide(dir, &group_folder(k), group, spec, play)
}

/// The bracket from the first tier's results: plays (or reads back) the final between their
/// winners (none if one group), and writes `bracket.md` and `bracket.json` in `dir`. `None` if
/// the final is read and has not finished.
pub fn finish_tournament(
    dir: &Path,
    tier1: Vec<(Encounter, Entrant)>,
    spec: &TournamentSpec,
    play: Play,
) -> Result<Option<Bracket>> {
    let (encounters, winners): (Vec<Encounter>, Vec<Entrant>) = tier1.into_iter().unzip();
    let (final_, champion) = match winners.as_slice() {
        [] => return Err(Error::Usage("a tournament without groups".into())),
        [one] => (None, one.label.clone()),
        _ => match decide(dir, "final", &winners, spec, play)? {
            Some((e, w)) => (Some(e), w.label),
            None => return Ok(None),
        },
    };
    let bracket = Bracket {
        tier1: encounters,
        final_,
        champion,
    };
    write_atomic(&dir.join("bracket.md"), bracket.markdown().as_bytes())?;
    let json = serde_json::to_string_pretty(&bracket)
        .map_err(|e| Error::Usage(format!("bracket: {e}")))?;
    write_atomic(&dir.join("bracket.json"), json.as_bytes())?;
    Ok(Some(bracket))
}

/// Runs the paper's two-tier tournament over `entrants` in `dir`: groups of `spec.group` in
/// tier one (`tier1_K/`), then their winners in `final/` (none if one group).
pub fn run_tournament(
    entrants: &[Entrant],
    spec: &TournamentSpec,
    dir: &Path,
    jobs: usize,
    on_done: &(dyn Fn() + Sync),
) -> Result<Bracket> {
    if entrants.len() < 2 {
        return Err(Error::Usage(format!(
            "a tournament needs at least 2 entrants, not {}",
            entrants.len()
        )));
    }
    let groups = tier1_groups(entrants, spec);
    let tier1 = parallel(
        groups.len(),
        jobs,
        &|k| played(play_group(dir, k, groups[k], spec, Play::Run)?),
        on_done,
    )?;
    let bracket = played(finish_tournament(dir, tier1, spec, Play::Run)?)?;
    if bracket.final_.is_some() {
        on_done();
    }
    Ok(bracket)
}

/// The result of a unit run with [`Play::Run`] (which always has one).
pub(crate) fn played<T>(unit: Option<T>) -> Result<T> {
    unit.ok_or_else(|| Error::Usage("an encounter that was run has no result".into()))
}

/// The final most numerous type (with a mouth) of every finished run of a batch folder, in seed
/// order, as entrants.
pub fn batch_winners(batch: &Path) -> Result<Vec<Entrant>> {
    let mut out = Vec::new();
    for run in crate::io::recording::finished_runs(batch)? {
        let Some(last) = last_checkpoint(&run)? else {
            continue;
        };
        let cp = Checkpoint::load(&last)?;
        if let Some((t, name, _)) = most_numerous(&cp) {
            let seed = cp.scenario.seed;
            out.push(Entrant {
                label: format!("seed {seed} {name}"),
                creature: PathBuf::from(format!("{}#{t}", last.display())),
                species: t,
            });
        }
    }
    Ok(out)
}

/// The last checkpoint of a run folder.
fn last_checkpoint(run: &Path) -> Result<Option<PathBuf>> {
    let dir = run.join("checkpoints");
    let Ok(listing) = std::fs::read_dir(&dir) else {
        return Ok(None);
    };
    let mut files: Vec<PathBuf> = listing
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_some_and(|x| x == "json")
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("step_"))
        })
        .collect();
    files.sort();
    Ok(files.pop())
}

/// The between-generation contest of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunContest {
    pub seed: u64,
    pub early_step: u64,
    pub early_type: u32,
    pub early_name: String,
    pub late_step: u64,
    pub late_type: u32,
    pub late_name: String,
    pub early_captures: u64,
    pub late_captures: u64,
    /// `later`, `earlier`, `tie`, `same type` (the run's most numerous type did not change), or
    /// [`DIED_OUT`].
    pub outcome: String,
}

/// The outcome of a run with no creature with a mouth at the early step or at the end.
pub const DIED_OUT: &str = "died out";

/// Wilson's 95 % score interval for a proportion of `k` in `n`.
pub fn wilson_interval(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let denominator = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denominator;
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

/// What `report/report.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub name: String,
    pub runs: u64,
    pub steps: u64,
    pub early_step: u64,
    /// Copies of each type in a contest.
    pub contest_copies: u32,
    /// Steps of a between-generation contest, and the cap of a tournament encounter.
    pub contest_steps: u64,
    pub tournament_steps: u64,
    pub later_wins: u64,
    pub earlier_wins: u64,
    pub ties: u64,
    /// Of which: runs whose most numerous type was the same at both times.
    pub same_type: u64,
    /// Runs with no creature with a mouth at the early step or at the end (hunters can die out
    /// under the energy model): no contest, no entrant.
    pub died_out: u64,
    /// Share of later wins among the runs with a contest (all runs but those whose hunters died
    /// out), with Wilson's 95 % interval.
    pub later_share: f64,
    pub later_share_95: (f64, f64),
    pub contests: Vec<RunContest>,
    pub champion: String,
    pub wall_seconds: f64,
    /// Bytes on disk of the replication's folders (the report's own files aside).
    pub disk: DiskUse,
}

/// What a replication's folder holds on disk, in bytes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct DiskUse {
    /// The lone-ancestor runs' checkpoints (the contests and the tournament take their
    /// creatures from them).
    pub run_checkpoints: u64,
    /// The rest of the runs' folders: their tables (`events.csv`, `types.csv`, …) and summaries.
    pub run_tables: u64,
    pub contests: u64,
    pub tournament: u64,
    pub total: u64,
}

impl DiskUse {
    /// Measures the replication folder `out`.
    pub fn of(out: &Path) -> DiskUse {
        let mut d = DiskUse::default();
        walk(&out.join("runs"), &mut |path, bytes| {
            if path.components().any(|c| c.as_os_str() == "checkpoints") {
                d.run_checkpoints += bytes;
            } else {
                d.run_tables += bytes;
            }
        });
        walk(&out.join("contests"), &mut |_, bytes| d.contests += bytes);
        walk(&out.join("tournament"), &mut |_, bytes| {
            d.tournament += bytes
        });
        d.total = d.run_checkpoints + d.run_tables + d.contests + d.tournament;
        d
    }
}

/// Calls `f` with every file under `dir` and its size.
fn walk(dir: &Path, f: &mut dyn FnMut(&Path, u64)) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        match e.metadata() {
            Ok(m) if m.is_dir() => walk(&path, f),
            Ok(m) => f(&path, m.len()),
            Err(_) => {}
        }
    }
}

/// `bytes` for people: `12.3 MB`.
fn megabytes(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}

/// What `stickyfeet replicate` reports as it goes.
pub trait Progress: Sync {
    fn stage(&self, name: &str, total: u64);
    fn tick(&self);
}

/// A run's most numerous type with a mouth at a checkpoint: (type, name, count), if any.
type Top = Option<(u32, String, u64)>;

/// A replication laid out: its runs' scenario (steps and checkpoints set), seeds and folders.
#[derive(Debug, Clone)]
pub struct Plan {
    pub config: Replication,
    /// The replication file (the world scenario is relative to it).
    pub file: PathBuf,
    pub out: PathBuf,
    /// The lone-ancestor scenario of every run, with the run's steps and a checkpoint every
    /// early step (at the early step and at the end).
    pub loaded: LoadedScenario,
    pub steps: u64,
    pub early_step: u64,
    pub seeds: Vec<u64>,
}

impl Plan {
    /// Lays out `config` (`file` is its path) in the folder `out`.
    pub fn new(config: &Replication, file: &Path, out: &Path) -> Result<Plan> {
        // The whole plan is checked before its first step, the command line's values by the
        // file's rules.
        config.check().map_err(|e| Error::input(file, None, e))?;
        let base = file.parent().unwrap_or(Path::new("."));
        let mut loaded = LoadedScenario::load(&base.join(&config.world))?;
        let steps = config.steps.unwrap_or(loaded.scenario.steps);
        if steps == 0 {
            return Err(Error::input(
                file,
                None,
                format!(
                    "its world {} runs 0 steps: give steps: N of at least 1",
                    config.world
                ),
            ));
        }
        let early_step = ((steps as f64 * config.early_fraction).round() as u64).clamp(1, steps);
        if !steps.is_multiple_of(early_step) {
            return Err(Error::Usage(format!(
                "the early step {early_step} must divide the run's {steps} steps (choose early_fraction so)"
            )));
        }
        loaded.scenario.steps = steps;
        loaded.scenario.output.checkpoint_every = Some(early_step);
        let Some(last) = config
            .runs
            .checked_sub(1)
            .and_then(|n| config.first_seed.checked_add(n))
        else {
            return Err(Error::Usage(format!(
                "first_seed {} and runs {}: runs must be at least 1, and the seeds must not pass 2^64 - 1 (choose a smaller first_seed)",
                config.first_seed, config.runs
            )));
        };
        Ok(Plan {
            config: config.clone(),
            file: file.to_path_buf(),
            out: out.to_path_buf(),
            loaded,
            steps,
            early_step,
            seeds: (config.first_seed..=last).collect(),
        })
    }

    pub fn runs_dir(&self) -> PathBuf {
        self.out.join("runs")
    }

    pub fn contests_dir(&self) -> PathBuf {
        self.out.join("contests")
    }

    pub fn tournament_dir(&self) -> PathBuf {
        self.out.join("tournament")
    }

    /// The folder of the run of `seed`.
    pub fn run_dir(&self, seed: u64) -> PathBuf {
        crate::experiments::batch::run_dir(&self.runs_dir(), seed)
    }

    /// Whether the run of `seed` has finished (an error if its folder holds another run).
    pub fn run_finished(&self, seed: u64) -> Result<bool> {
        let state = crate::experiments::batch::seed_run(&self.loaded, seed, &self.run_dir(seed))?;
        Ok(state == crate::experiments::batch::SeedRun::Finished)
    }

    /// The most numerous types with a mouth of the finished run of `seed`: at the early step and
    /// at the end.
    fn tops(&self, seed: u64) -> Result<(Top, Top)> {
        let run = self.run_dir(seed);
        let early = most_numerous(&Checkpoint::load(&checkpoint_path(&run, self.early_step))?);
        let late = most_numerous(&Checkpoint::load(&checkpoint_path(&run, self.steps))?);
        Ok((early, late))
    }

    /// The between-generation contest of the finished run of `seed`: the most numerous type at
    /// the early step against the one at the end, in `contests/seed_NNNN/`. Played if `play` is
    /// [`Play::Run`]; `None` if read and not finished.
    pub fn contest(&self, seed: u64, play: Play) -> Result<Option<RunContest>> {
        let (early_step, steps) = (self.early_step, self.steps);
        let (early, late) = self.tops(seed)?;
        let (Some(early), Some(late)) = (early.clone(), late.clone()) else {
            // Under a rule where hunters can die (the energy model), a run may end without
            // one: it has no contest and no entrant.
            let (e, l) = (early.unwrap_or_default(), late.unwrap_or_default());
            return Ok(Some(RunContest {
                seed,
                early_step,
                early_type: e.0,
                early_name: e.1,
                late_step: steps,
                late_type: l.0,
                late_name: l.1,
                early_captures: 0,
                late_captures: 0,
                outcome: DIED_OUT.into(),
            }));
        };
        let mut c = RunContest {
            seed,
            early_step,
            early_type: early.0,
            early_name: early.1.clone(),
            late_step: steps,
            late_type: late.0,
            late_name: late.1.clone(),
            early_captures: 0,
            late_captures: 0,
            outcome: "same type".into(),
        };
        if early.0 == late.0 {
            return Ok(Some(c));
        }
        let run = self.run_dir(seed);
        let early_file = checkpoint_path(&run, early_step);
        let late_file = checkpoint_path(&run, steps);
        let e = Entrant {
            label: format!("earlier {} (step {early_step})", early.1),
            creature: PathBuf::from(format!("{}#{}", early_file.display(), early.0)),
            species: early.0,
        };
        let l = Entrant {
            label: format!("later {} (step {steps})", late.1),
            creature: PathBuf::from(format!("{}#{}", late_file.display(), late.0)),
            species: late.0,
        };
        let dir = crate::experiments::batch::run_dir(&self.contests_dir(), seed);
        let copies = self.config.contest.copies;
        let Some(result) = encounter(
            &dir,
            &format!("contest_seed_{seed:04}"),
            "Contest",
            seed,
            self.config.contest.steps,
            &[(&e, copies), (&l, copies)],
            play,
        )?
        else {
            return Ok(None);
        };
        let captures = |i: usize| {
            result
                .types
                .get(i)
                .and_then(|n| result.captures.get(n))
                .copied()
                .unwrap_or(0)
        };
        c.early_captures = captures(0);
        c.late_captures = captures(1);
        c.outcome = match c.late_captures.cmp(&c.early_captures) {
            std::cmp::Ordering::Greater => "later",
            std::cmp::Ordering::Less => "earlier",
            std::cmp::Ordering::Equal => "tie",
        }
        .into();
        Ok(Some(c))
    }

    /// The tournament's entrants: the final most numerous type of every run whose hunters did
    /// not die out, in seed order. Every run must have finished.
    pub fn entrants(&self) -> Result<Vec<Entrant>> {
        let mut out = Vec::new();
        for &seed in &self.seeds {
            let (Some(_), Some(late)) = self.tops(seed)? else {
                continue;
            };
            out.push(Entrant {
                label: format!("seed {seed} {}", late.1),
                creature: PathBuf::from(format!(
                    "{}#{}",
                    checkpoint_path(&self.run_dir(seed), self.steps).display(),
                    late.0
                )),
                species: late.0,
            });
        }
        Ok(out)
    }

    /// The report of the finished contests and tournament, written to `report/`.
    pub fn report(
        &self,
        contests: Vec<RunContest>,
        bracket: Option<&Bracket>,
        entrants: &[Entrant],
        started: std::time::Instant,
    ) -> Result<Report> {
        let count = |o: &str| contests.iter().filter(|c| c.outcome == o).count() as u64;
        let same_type = count("same type");
        let (later, earlier) = (count("later"), count("earlier"));
        let ties = count("tie") + same_type;
        let died_out = count(DIED_OUT);
        let n = contests.len() as u64;
        let held = n - died_out;
        let report = Report {
            name: self.config.name.clone(),
            runs: n,
            steps: self.steps,
            early_step: self.early_step,
            contest_copies: self.config.contest.copies,
            contest_steps: self.config.contest.steps,
            tournament_steps: self.config.tournament.steps,
            later_wins: later,
            earlier_wins: earlier,
            ties,
            same_type,
            died_out,
            later_share: later as f64 / held.max(1) as f64,
            later_share_95: wilson_interval(later, held),
            contests,
            champion: bracket.map_or_else(|| "–".to_string(), |b| b.champion.clone()),
            wall_seconds: started.elapsed().as_secs_f64(),
            disk: DiskUse::of(&self.out),
        };
        write_report(&report, bracket, entrants, &self.loaded, &self.out)?;
        Ok(report)
    }
}

fn write_report(
    report: &Report,
    bracket: Option<&Bracket>,
    entrants: &[Entrant],
    loaded: &LoadedScenario,
    out: &Path,
) -> Result<()> {
    let dir = out.join("report");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, "create the report folder", e))?;

    let mut csv = String::from(
        "seed,early_step,early_type,early_name,late_step,late_type,late_name,early_captures,late_captures,outcome\n",
    );
    for c in &report.contests {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            c.seed,
            c.early_step,
            c.early_type,
            c.early_name,
            c.late_step,
            c.late_type,
            c.late_name,
            c.early_captures,
            c.late_captures,
            c.outcome
        ));
    }
    write_atomic(&dir.join("contests.csv"), csv.as_bytes())?;

    #[cfg(feature = "pictures")]
    figure5(report, &dir)?;
    if let Some(b) = bracket {
        write_atomic(&dir.join("bracket.md"), b.markdown().as_bytes())?;
    }

    #[cfg(feature = "pictures")]
    winners(report, entrants, loaded, &dir)?;
    #[cfg(not(feature = "pictures"))]
    let _ = (entrants, loaded);

    let (lo, hi) = report.later_share_95;
    let md = format!(
        "# Replication: {}\n\n{} lone-ancestor runs of {} steps; in each, the most numerous type at step {} met the most numerous type at step {} ({} copies each).\n\n| outcome | this replication | the paper |\n|---|---|---|\n| later creature wins | {} | 87 |\n| earlier creature wins | {} | 11 |\n| ties | {} (of which {} same type) | 2 |\n\n{}Share of later wins: {:.2}, 95 % interval (Wilson) {:.2}–{:.2}.\n\nTournament champion: **{}** (see bracket.md).\n\nFigure 5: figure5.svg / figure5.png. Winners' bodies: winners.svg / winners.png. Every contest: contests.csv.\n\nWall time of this invocation (finished runs, contests and encounters found on disk are reused, not rerun): {:.0} s.\n\nDisk: {} in all: the runs' checkpoints {}, the runs' tables {}, the contests {}, the tournament {}.\n\n{}",
        report.name,
        report.runs,
        report.steps,
        report.early_step,
        report.steps,
        report.contest_copies,
        report.later_wins,
        report.earlier_wins,
        report.ties,
        report.same_type,
        if report.died_out > 0 {
            format!(
                "Hunters died out in {} of the {} runs (no creature with a mouth at step {} or at the end): they have no contest, and the share below is of the other {}.\n\n",
                report.died_out,
                report.runs,
                report.early_step,
                report.runs - report.died_out
            )
        } else {
            String::new()
        },
        report.later_share,
        lo,
        hi,
        report.champion,
        report.wall_seconds,
        megabytes(report.disk.total),
        megabytes(report.disk.run_checkpoints),
        megabytes(report.disk.run_tables),
        megabytes(report.disk.contests),
        megabytes(report.disk.tournament),
        against_paper::markdown(
            against_paper::Outcomes {
                later: report.later_wins,
                earlier: report.earlier_wins,
                ties: report.ties,
                same_type: report.same_type,
            },
            (report.steps, report.early_step),
            report.contest_steps,
            report.tournament_steps
        ),
    );
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    let json =
        serde_json::to_string_pretty(report).map_err(|e| Error::Usage(format!("report: {e}")))?;
    write_atomic(&dir.join("report.json"), json.as_bytes())?;
    Ok(())
}

/// The paper's Figure 5 (`figure5.svg`, `.png`): captures by the earlier creature against
/// captures by the later, the diagonal drawn.
#[cfg(feature = "pictures")]
fn figure5(report: &Report, dir: &Path) -> Result<()> {
    use crate::pictures::plots::{Axes, Chart, ScatterPlot};
    let mut plot = ScatterPlot::new(Axes {
        height: 560.0,
        ..Axes::new(
            "Between-generation contests (paper's Figure 5)",
            &format!(
                "captures by the earlier creature (step {})",
                report.early_step
            ),
            &format!("captures by the later creature (step {})", report.steps),
        )
    });
    plot.points = report
        .contests
        .iter()
        .filter(|c| c.outcome != "same type" && c.outcome != DIED_OUT)
        .map(|c| (c.early_captures as f64, c.late_captures as f64))
        .collect();
    plot.diagonal = true;
    plot.note = Some(format!(
        "later {} · earlier {} · ties {} of {}",
        report.later_wins, report.earlier_wins, report.ties, report.runs
    ));
    plot.save(&dir.join("figure5.svg"))?;
    plot.save(&dir.join("figure5.png"))?;
    Ok(())
}

/// The entrants' bodies (`winners.svg`, `.png`), the champion first.
#[cfg(feature = "pictures")]
fn winners(
    report: &Report,
    entrants: &[Entrant],
    loaded: &LoadedScenario,
    dir: &Path,
) -> Result<()> {
    let mut gallery = Vec::new();
    let mut ordered: Vec<&Entrant> = entrants.iter().collect();
    ordered.sort_by_key(|e| e.label != report.champion);
    for e in ordered {
        let path = e.creature.to_string_lossy();
        let Some((file, _)) = path.rsplit_once('#') else {
            continue;
        };
        let cp = Checkpoint::load(Path::new(file))?;
        let Some((info, body)) = cp
            .types
            .get(&e.species)
            .and_then(|t| Some((t, t.description.as_ref()?)))
        else {
            continue;
        };
        let motion = crate::sim::measure::solo_motion(
            body,
            loaded.scenario.physics,
            crate::pictures::gallery::SPEED_STEPS,
        );
        gallery.push(crate::pictures::gallery::GalleryEntry {
            title: if e.label == report.champion {
                format!("champion: {}", e.label)
            } else {
                e.label.clone()
            },
            species: e.species,
            desc: body.clone(),
            alive: info.alive,
            captures: info.captures,
            speed: motion.speed,
            heading: motion.heading_degrees,
        });
    }
    if !gallery.is_empty() {
        let canvas = crate::pictures::gallery::draw_gallery(
            "The runs' final winners",
            &gallery,
            &crate::pictures::gallery::GalleryOptions::default(),
        );
        canvas.save(&dir.join("winners.svg"))?;
        canvas.save(&dir.join("winners.png"))?;
    }

    Ok(())
}
