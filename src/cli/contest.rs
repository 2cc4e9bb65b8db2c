//! `stickyfeet contest` and `tournament`.

use std::path::PathBuf;

use sticky_feet::base::error::{Error, Result};
use sticky_feet::io::population::LoadedScenario;
use sticky_feet::sim::run::{Start, execute};

use crate::cli::cores;
use crate::cli::run::{How, Overrides, pictures_line};

pub fn contest(
    path: PathBuf,
    steps: Option<u64>,
    seed: Option<u64>,
    out: Option<PathBuf>,
    how: How,
) -> Result<()> {
    use sticky_feet::io::scenario::Rule;
    let mut loaded = LoadedScenario::load(&path)?;
    match loaded.scenario.evolution.map(|e| e.rule) {
        Some(Rule::Contest | Rule::Tournament) => {}
        _ => {
            return Err(Error::input(
                &path,
                None,
                "not a contest: give the scenario `evolution: (rule: Contest)` or `(rule: Tournament)`",
            ));
        }
    }
    let overrides = Overrides {
        steps,
        seed,
        record_every: None,
        census_every: None,
        checkpoint_every: None,
        all_bodies: false,
        error_estimate_every: None,
    };
    overrides.apply(&mut loaded.scenario);
    let s = &loaded.scenario;
    let out = out
        .or_else(|| s.output.dir.as_ref().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("runs").join(&s.name));
    let summary = execute(Start::Fresh(loaded), &how.options(&out))?;
    if let Some(c) = &summary.contest {
        let captures: Vec<String> = c.captures.iter().map(|(k, v)| format!("{k} {v}")).collect();
        println!(
            "captures: {}; winner: {} ({}); wrote {}",
            captures.join(", "),
            c.winner.as_deref().unwrap_or("none, a tie"),
            c.decided_by,
            out.join("summary.json").display()
        );
    }
    if !how.quiet {
        println!("{}", pictures_line(&out));
    }
    Ok(())
}

pub fn tournament(
    source: &std::path::Path,
    spec: sticky_feet::experiments::replication::TournamentSpec,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::replication::{batch_winners, run_tournament};
    if spec.group < 2 || spec.copies == 0 || spec.steps == 0 {
        return Err(Error::Usage(
            "--group must be at least 2, --copies and --steps at least 1".into(),
        ));
    }
    if !source.is_dir() {
        return Err(Error::Usage(format!(
            "{}: not a batch folder (a folder of seed_NNNN runs)",
            source.display()
        )));
    }
    let entrants = batch_winners(source)?;
    let out = out.unwrap_or_else(|| source.join("tournament"));
    let groups = entrants.len().div_ceil(spec.group) as u64;
    let bar = sticky_feet::io::progress::bar(groups + u64::from(groups > 1), quiet);
    let bracket = run_tournament(&entrants, &spec, &out, cores(jobs), &|| bar.inc(1))?;
    bar.finish_and_clear();
    if !quiet {
        println!(
            "{} entrants, {} first-tier encounters; champion: {}; wrote {}",
            entrants.len(),
            bracket.tier1.len(),
            bracket.champion,
            out.join("bracket.md").display()
        );
    }
    Ok(())
}
