//! The phases of a replication, so that it can be spread over a cluster's job array or several
//! machines sharing its folder: `runs` (the lone-ancestor runs), `contests` (one per run),
//! `tournament` (its first-tier groups, then the final) and `report`.
//!
//! Each unit of work — a run, a contest, a tournament encounter — is written to its own folder
//! and is finished once its `summary.json` is in place (written last, atomically); a finished
//! unit is skipped, so running a phase or a shard again finishes what an interrupted one left.
//! A shard `I/N` takes the units whose index `k` (seed order, group order) has
//! `k % N == I - 1`: the split depends on the replication alone, never on timing, and every
//! unit's result depends only on its own inputs, so any split gives the same folder as one
//! process. A phase whose inputs are not finished refuses to start and names them.
//!
//! | phase | needs | writes |
//! |---|---|---|
//! | `runs` | — | `runs/seed_NNNN/` |
//! | `contests` | the runs of its seeds | `contests/seed_NNNN/` |
//! | `tournament` | every run | `tournament/tier1_KK/`; unsharded also `tournament/final/`, `bracket.*` |
//! | `report` | every run, contest and encounter, the final included | `report/`, `runs/batch.csv` |
//!
//! The final needs every group's winner, so a sharded `tournament` phase plays groups only; the
//! tournament phase run once without `--shard` (or the plain `replicate`, which does every
//! missing phase in order) plays the final.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::experiments::batch::Shard;
use crate::experiments::replication::{
    Bracket, Entrant, Plan, Play, Progress, Replication, Report, TournamentSpec, decide,
    finish_tournament, group_folder, parallel, play_group, played, run_tournament, tier1_groups,
};

/// One phase of a replication.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Runs,
    Contests,
    Tournament,
    Report,
}

impl Phase {
    /// Every phase, in order.
    pub const ALL: [Phase; 4] = [
        Phase::Runs,
        Phase::Contests,
        Phase::Tournament,
        Phase::Report,
    ];

    /// The phase's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Runs => "runs",
            Phase::Contests => "contests",
            Phase::Tournament => "tournament",
            Phase::Report => "report",
        }
    }

    /// Parses a phase's name.
    pub fn parse(text: &str) -> std::result::Result<Phase, String> {
        Phase::ALL
            .into_iter()
            .find(|p| p.name() == text)
            .ok_or_else(|| format!("`{text}`: a phase is runs, contests, tournament or report"))
    }
}

/// What `OUT/replication.json` holds: the replication (command-line overrides applied) and its
/// file, so that `replicate OUT --status` can find them.
#[derive(Debug, Serialize, Deserialize)]
struct Record {
    file: PathBuf,
    config: Replication,
}

/// The record's file name in a replication's folder.
pub const RECORD: &str = "replication.json";

/// Writes `OUT/replication.json` if it does not hold this replication yet. Shards starting at
/// once may write it together: each through its own temporary name, then a rename.
fn record(plan: &Plan) -> Result<()> {
    let out = &plan.out;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create the folder", e))?;
    let file = std::path::absolute(&plan.file).unwrap_or_else(|_| plan.file.clone());
    let record = Record {
        file,
        config: plan.config.clone(),
    };
    let text = serde_json::to_string_pretty(&record)
        .map_err(|e| Error::Usage(format!("{RECORD}: {e}")))?;
    let path = out.join(RECORD);
    if std::fs::read_to_string(&path).is_ok_and(|held| held == text) {
        return Ok(());
    }
    let tmp = out.join(format!("{RECORD}.{}.partial", std::process::id()));
    std::fs::write(&tmp, &text)
        .and_then(|()| std::fs::rename(&tmp, &path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            Error::io(&path, "write", e)
        })
}

/// The replication whose folder is `out` (as its `replication.json` records it).
pub fn plan_of_folder(out: &Path) -> Result<Plan> {
    let path = out.join(RECORD);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::io(
            &path,
            "read the replication's record (is this a replication folder? else give FILE --out DIR)",
            e,
        )
    })?;
    let record: Record = serde_json::from_str(&text)
        .map_err(|e| Error::input(&path, Some((e.line(), e.column())), e.to_string()))?;
    Plan::new(&record.config, &record.file, out)
}

/// Every phase still missing, in order, in one process: the plain `stickyfeet replicate`.
pub fn run_all(plan: &Plan, jobs: usize, progress: &dyn Progress) -> Result<Report> {
    record(plan)?;
    let started = std::time::Instant::now();
    runs(plan, Shard::WHOLE, jobs, progress)?;
    progress.stage("between-generation contests", plan.seeds.len() as u64);
    let contests = parallel(
        plan.seeds.len(),
        jobs,
        &|k| played(plan.contest(plan.seeds[k], Play::Run)?),
        &|| progress.tick(),
    )?;
    let entrants = plan.entrants()?;
    tournament_stage(&entrants, plan, progress);
    let bracket = if entrants.len() >= 2 {
        Some(run_tournament(
            &entrants,
            &plan.config.tournament,
            &plan.tournament_dir(),
            jobs,
            &|| progress.tick(),
        )?)
    } else {
        None
    };
    plan.report(contests, bracket.as_ref(), &entrants, started)
}

/// Runs one phase, or shard `shard` of it; the report phase returns the report.
pub fn run_phase(
    plan: &Plan,
    phase: Phase,
    shard: Shard,
    jobs: usize,
    progress: &dyn Progress,
) -> Result<Option<Report>> {
    record(plan)?;
    match phase {
        Phase::Runs => runs(plan, shard, jobs, progress).map(|()| None),
        Phase::Contests => contests(plan, shard, jobs, progress).map(|()| None),
        Phase::Tournament => tournament(plan, shard, jobs, progress).map(|()| None),
        Phase::Report if shard != Shard::WHOLE => Err(Error::Usage(
            "the report is one unit: run --phase report without --shard".into(),
        )),
        Phase::Report => report(plan).map(Some),
    }
}

/// The items of `all` that belong to `shard`, with their index.
fn share<T: Copy>(all: &[T], shard: Shard) -> Vec<T> {
    all.iter()
        .enumerate()
        .filter(|(k, _)| k % shard.count == shard.index)
        .map(|(_, &x)| x)
        .collect()
}

/// ` (shard I/N)` for a stage's name, or nothing for the whole.
fn shard_label(shard: Shard) -> String {
    if shard == Shard::WHOLE {
        String::new()
    } else {
        format!(" (shard {}/{})", shard.index + 1, shard.count)
    }
}

/// The runs phase: the shard's unfinished runs, then (whole only) `runs/batch.csv`.
fn runs(plan: &Plan, shard: Shard, jobs: usize, progress: &dyn Progress) -> Result<()> {
    let runs_dir = plan.runs_dir();
    let mine = share(&plan.seeds, shard).len() as u64;
    progress.stage(&format!("lone-ancestor runs{}", shard_label(shard)), mine);
    crate::experiments::batch::run_batch(
        &plan.loaded,
        &plan.seeds,
        shard,
        &runs_dir,
        jobs,
        &|_| progress.tick(),
    )?;
    if shard == Shard::WHOLE {
        // Shards finishing at once would race on it: the report phase writes it for them.
        crate::experiments::batch::merge(&runs_dir, &plan.loaded)?;
    }
    Ok(())
}

/// The contests phase: the contest of each of the shard's runs (all of which must be finished).
fn contests(plan: &Plan, shard: Shard, jobs: usize, progress: &dyn Progress) -> Result<()> {
    let mine = share(&plan.seeds, shard);
    refuse_unless_runs(plan, &mine, Phase::Contests)?;
    progress.stage(
        &format!("between-generation contests{}", shard_label(shard)),
        mine.len() as u64,
    );
    parallel(
        mine.len(),
        jobs,
        &|k| played(plan.contest(mine[k], Play::Run)?).map(|_| ()),
        &|| progress.tick(),
    )?;
    Ok(())
}

fn tournament_stage(entrants: &[Entrant], plan: &Plan, progress: &dyn Progress) {
    let groups = entrants.len().div_ceil(plan.config.tournament.group) as u64;
    progress.stage("tournament", groups + u64::from(groups > 1));
}

/// The tournament phase: the shard's first-tier groups, or (whole) every group and the final.
fn tournament(plan: &Plan, shard: Shard, jobs: usize, progress: &dyn Progress) -> Result<()> {
    refuse_unless_runs(plan, &plan.seeds, Phase::Tournament)?;
    let entrants = plan.entrants()?;
    if entrants.len() < 2 {
        progress.stage("tournament: fewer than 2 entrants, none to play", 0);
        return Ok(());
    }
    play_tournament(
        &entrants,
        &plan.config.tournament,
        &plan.tournament_dir(),
        shard,
        jobs,
        progress,
    )
}

/// Plays the first-tier groups of shard `shard` of the tournament of `entrants` in `dir`, or
/// (whole) every group and the final.
pub fn play_tournament(
    entrants: &[Entrant],
    spec: &TournamentSpec,
    dir: &Path,
    shard: Shard,
    jobs: usize,
    progress: &dyn Progress,
) -> Result<()> {
    if shard == Shard::WHOLE {
        let groups = entrants.len().div_ceil(spec.group) as u64;
        progress.stage("tournament", groups + u64::from(groups > 1));
        run_tournament(entrants, spec, dir, jobs, &|| progress.tick())?;
        return Ok(());
    }
    let groups = tier1_groups(entrants, spec);
    let indices: Vec<usize> = (0..groups.len()).collect();
    let mine = share(&indices, shard);
    progress.stage(
        &format!("tournament groups{}", shard_label(shard)),
        mine.len() as u64,
    );
    parallel(
        mine.len(),
        jobs,
        &|i| {
            let k = mine[i];
            played(play_group(dir, k, groups[k], spec, Play::Run)?).map(|_| ())
        },
        &|| progress.tick(),
    )?;
    Ok(())
}

/// The finished tournament of `entrants` in `dir`, read back (nothing is run): the bracket, or
/// the names of the encounters not finished yet.
pub fn read_tournament(
    entrants: &[Entrant],
    spec: &TournamentSpec,
    dir: &Path,
) -> Result<std::result::Result<Bracket, Vec<String>>> {
    let mut tier1 = Vec::new();
    let mut missing = Vec::new();
    for (k, g) in tier1_groups(entrants, spec).into_iter().enumerate() {
        match play_group(dir, k, g, spec, Play::Read)? {
            Some(r) => tier1.push(r),
            None => missing.push(group_folder(k)),
        }
    }
    if !missing.is_empty() {
        return Ok(Err(missing));
    }
    Ok(finish_tournament(dir, tier1, spec, Play::Read)?.ok_or_else(|| vec!["final".to_string()]))
}

/// The report phase: reads every contest and encounter (running none) and writes the report.
fn report(plan: &Plan) -> Result<Report> {
    let started = std::time::Instant::now();
    refuse_unless_runs(plan, &plan.seeds, Phase::Report)?;
    let mut contests = Vec::with_capacity(plan.seeds.len());
    let mut missing = Vec::new();
    for &seed in &plan.seeds {
        match plan.contest(seed, Play::Read)? {
            Some(c) => contests.push(c),
            None => missing.push(format!("seed {seed}")),
        }
    }
    refuse(plan, Phase::Report, "contests", &missing, Phase::Contests)?;
    let entrants = plan.entrants()?;
    let bracket = if entrants.len() >= 2 {
        let read = read_tournament(&entrants, &plan.config.tournament, &plan.tournament_dir())?;
        match read {
            Ok(b) => Some(b),
            Err(missing) => return Err(refuse_tournament(plan, &missing)),
        }
    } else {
        None
    };
    crate::experiments::batch::merge(&plan.runs_dir(), &plan.loaded)?;
    plan.report(contests, bracket.as_ref(), &entrants, started)
}

/// The report's refusal when the tournament's encounters `missing` have not finished.
fn refuse_tournament(plan: &Plan, missing: &[String]) -> Error {
    if missing == ["final"] {
        return Error::Usage(format!(
            "the report needs the tournament's final, not played yet: run `{}` (without --shard) first",
            command(plan, Phase::Tournament)
        ));
    }
    match refuse(
        plan,
        Phase::Report,
        "tournament groups",
        missing,
        Phase::Tournament,
    ) {
        Err(e) => e,
        Ok(()) => Error::Usage("the tournament has not finished".into()),
    }
}

/// Refuses `phase` unless the runs of `seeds` have finished.
fn refuse_unless_runs(plan: &Plan, seeds: &[u64], phase: Phase) -> Result<()> {
    let mut missing = Vec::new();
    for &seed in seeds {
        if !plan.run_finished(seed)? {
            missing.push(format!("seed {seed}"));
        }
    }
    refuse(plan, phase, "runs", &missing, Phase::Runs)
}

/// One error naming the unfinished inputs `missing` (`what`) of `phase`, and the phase to run.
fn refuse(plan: &Plan, phase: Phase, what: &str, missing: &[String], from: Phase) -> Result<()> {
    if missing.is_empty() {
        return Ok(());
    }
    Err(Error::Usage(format!(
        "the {} phase needs {what} that have not finished: {} ({} in all); run `{}` (every shard of it) first",
        phase.name(),
        listing(missing),
        missing.len(),
        command(plan, from)
    )))
}

/// The first few of `items`, joined.
fn listing(items: &[String]) -> String {
    const SHOWN: usize = 8;
    let mut s = items
        .iter()
        .take(SHOWN)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if items.len() > SHOWN {
        s.push_str(", …");
    }
    s
}

fn command(plan: &Plan, phase: Phase) -> String {
    format!(
        "stickyfeet replicate {} --out {} --phase {}",
        plan.file.display(),
        plan.out.display(),
        phase.name()
    )
}

/// How far a phase has got.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PhaseStatus {
    pub phase: Phase,
    /// Units finished, of `total`.
    pub done: usize,
    pub total: usize,
    /// The first unfinished units, named.
    pub missing: Vec<String>,
    /// What else there is to say (what the phase waits for).
    pub note: String,
}

impl PhaseStatus {
    /// `done`, `partly done` or `missing`.
    pub fn state(&self) -> &'static str {
        if self.done == self.total {
            "done"
        } else if self.done > 0 {
            "partly done"
        } else {
            "missing"
        }
    }

    /// One line for people.
    pub fn line(&self) -> String {
        let mut s = format!(
            "{:<11} {:<12} {:>5} of {:<5}",
            self.phase.name(),
            self.state(),
            self.done,
            self.total
        );
        if !self.missing.is_empty() {
            s.push_str(&format!(" missing: {}", listing(&self.missing)));
        }
        if !self.note.is_empty() {
            s.push_str(&format!(" ({})", self.note));
        }
        s.trim_end().to_string()
    }
}

/// What each phase of the replication has done so far; reads only.
pub fn status(plan: &Plan) -> Result<Vec<PhaseStatus>> {
    let n = plan.seeds.len();
    let mut finished = Vec::new();
    let mut runs_missing = Vec::new();
    for &seed in &plan.seeds {
        if plan.run_finished(seed)? {
            finished.push(seed);
        } else {
            runs_missing.push(format!("seed {seed}"));
        }
    }
    let runs = PhaseStatus {
        phase: Phase::Runs,
        done: finished.len(),
        total: n,
        missing: runs_missing,
        note: String::new(),
    };
    let mut contests = PhaseStatus {
        phase: Phase::Contests,
        done: 0,
        total: n,
        missing: Vec::new(),
        note: String::new(),
    };
    for &seed in &plan.seeds {
        if finished.contains(&seed) && plan.contest(seed, Play::Read)?.is_some() {
            contests.done += 1;
        } else {
            contests.missing.push(format!("seed {seed}"));
        }
    }
    let tournament = tournament_status(plan, finished.len() == n)?;
    let report = PhaseStatus {
        phase: Phase::Report,
        done: usize::from(plan.out.join("report").join("report.json").is_file()),
        total: 1,
        missing: Vec::new(),
        note: String::new(),
    };
    Ok(vec![runs, contests, tournament, report])
}

/// The tournament's groups and final, done and missing (known once every run has finished).
fn tournament_status(plan: &Plan, runs_done: bool) -> Result<PhaseStatus> {
    let mut s = PhaseStatus {
        phase: Phase::Tournament,
        done: 0,
        total: 0,
        missing: Vec::new(),
        note: String::new(),
    };
    if !runs_done {
        s.total = 1;
        s.note = "its entrants are known once every run has finished".into();
        return Ok(s);
    }
    let entrants = plan.entrants()?;
    if entrants.len() < 2 {
        s.note = "fewer than 2 entrants: no tournament".into();
        return Ok(s);
    }
    let spec = &plan.config.tournament;
    let dir = plan.tournament_dir();
    let groups = tier1_groups(&entrants, spec);
    let mut tier1 = Vec::new();
    for (k, g) in groups.iter().enumerate() {
        match play_group(&dir, k, g, spec, Play::Read)? {
            Some(r) => tier1.push(r),
            None => s.missing.push(group_folder(k)),
        }
    }
    s.done = tier1.len();
    s.total = groups.len();
    if groups.len() > 1 {
        s.total += 1;
        if s.missing.is_empty() {
            let winners: Vec<Entrant> = tier1.into_iter().map(|(_, w)| w).collect();
            let final_ = decide(&dir, "final", &winners, spec, Play::Read)?;
            if final_.is_some() {
                s.done += 1;
            } else {
                s.missing.push("final".into());
            }
        } else {
            s.missing.push("final".into());
        }
    }
    Ok(s)
}

/// Runs the whole study of `config` (`file` is its path, for the world scenario) into `out`:
/// every phase still missing, in order.
pub fn replicate(
    config: &crate::experiments::replication::Replication,
    file: &Path,
    out: &Path,
    jobs: usize,
    progress: &dyn Progress,
) -> Result<Report> {
    let plan = Plan::new(config, file, out)?;
    run_all(&plan, jobs, progress)
}
