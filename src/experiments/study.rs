//! `stickyfeet study`: one study, the same for every rule it is given, and a tournament across
//! the rules. Each rule is an *arm*: a replication file (`scenarios/study_paper.ron`,
//! `scenarios/study_energy.ron`, …) whose world scenario switches the rule on or leaves it off.
//!
//! For each arm, in `OUT/<arm name>/`:
//! - the whole replication ([`crate::experiments::phase::replicate`]): its runs, the
//!   later-versus-earlier contest of each run (under the paper's contest rule, so that every arm's
//!   creatures are judged alike), its tournament, its report;
//! - the final winner of each run (its most numerous type with a mouth at the end), measured
//!   alone as `stickyfeet speed` measures it: points, segments, live sensors, speed (per 1,000
//!   steps, over the second half of [`SPEED_STEPS`]), sensor turn (degrees towards a heart
//!   after [`TURN_STEPS`]);
//! - the first step at which a creature turns towards prey: the first step of the earliest type
//!   of the run that reached [`crate::io::history::BODIES_FROM_PEAK`] creatures at once (so its
//!   body was kept) and whose sensor turn is above 0.
//!
//! Then, in `OUT/cross/`, every arm's final winners meet in one two-tier tournament (the first
//! arm's tournament settings; the paper's rules), taken in turn from each arm so that every
//! first-tier group mixes them: which arm's creatures win.
//!
//! `OUT/report.md` and `OUT/study.json` hold every figure with its 95 % interval;
//! `OUT/winners.csv` one row per run and arm; `OUT/winners.svg`/`.png` (with the `pictures`
//! feature) each arm's final winners, speed against size. Everything finished is kept, so running the study
//! again resumes it.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::body::creature::CreatureDesc;
use crate::experiments::batch::Shard;
use crate::experiments::phase::{Phase, play_tournament, read_tournament, replicate, run_phase};
use crate::experiments::replication::{
    Bracket, Entrant, Overrides, Plan, Progress, Replication, Report, TournamentSpec,
    batch_winners, run_tournament,
};
use crate::experiments::statistics;
use crate::io::checkpoint::Checkpoint;
use crate::io::output::write_atomic;

/// Steps a final winner is simulated alone for its speed (as `stickyfeet speed`).
pub const SPEED_STEPS: u64 = 2_000;
/// Steps a body is simulated alone, with and without a heart at its sensor, for its turn.
pub const TURN_STEPS: u64 = 300;

/// One run's final winner, measured alone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Winner {
    pub arm: String,
    pub seed: u64,
    pub r#type: u32,
    pub name: String,
    pub alive: u64,
    pub points: usize,
    pub segments: usize,
    /// Sensors that can fire (radius > 0, strength ≠ 0).
    pub live_sensors: usize,
    pub speed: f64,
    /// `None`: no live sensor, or it does not move.
    pub sensor_turn: Option<f64>,
    /// The first step of the run's earliest kept type that turns towards a heart.
    pub first_turn_step: Option<u64>,
    /// Torsional springs (only a world with `evolution.torsion` makes any).
    pub hinges: usize,
}

/// A mean with its 95 % interval (Student's t on n − 1 degrees of freedom), over `n` values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub n: usize,
    pub mean: f64,
    pub low: f64,
    pub high: f64,
    /// The squared standard error of `mean` (what a difference of two means needs).
    #[serde(skip)]
    squared_error: f64,
    /// The degrees of freedom of the interval's t (Welch–Satterthwaite's for a difference).
    #[serde(skip)]
    df: f64,
}

impl Estimate {
    /// The mean of `values` and its interval (`None` for no values).
    pub fn of(values: &[f64]) -> Option<Estimate> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        let squared_error = var / n as f64;
        let df = (n - 1) as f64;
        let half = statistics::t95(df) * squared_error.sqrt();
        Some(Estimate {
            n,
            mean,
            low: mean - half,
            high: mean + half,
            squared_error,
            df,
        })
    }

    /// The difference of two means (`self − other`) with Welch's 95 % interval, on
    /// Welch–Satterthwaite's degrees of freedom (not rounded).
    pub fn minus(&self, other: &Estimate) -> Estimate {
        let (sa, sb) = (self.squared_error, other.squared_error);
        let se = (sa + sb).sqrt();
        let df = if se > 0.0 {
            let num = (sa + sb).powi(2);
            let den = sa * sa / (self.n as f64 - 1.0).max(1.0)
                + sb * sb / (other.n as f64 - 1.0).max(1.0);
            num / den
        } else {
            1.0
        };
        let d = self.mean - other.mean;
        let half = statistics::t95(df) * se;
        Estimate {
            n: self.n.min(other.n),
            mean: d,
            low: d - half,
            high: d + half,
            squared_error: sa + sb,
            df,
        }
    }

    /// The two-sided p-value of the mean against 0 (Student's t on this estimate's degrees of
    /// freedom); `None` when the values do not vary, so that there is nothing to test.
    pub fn p_value(&self) -> Option<f64> {
        let se = self.squared_error.sqrt();
        (se > 0.0 && self.df > 0.0).then(|| statistics::t_two_sided_p(self.mean / se, self.df))
    }

    fn show(&self, digits: usize) -> String {
        if !(self.low.is_finite() && self.high.is_finite()) {
            return format!("{:.d$} (one value: no interval)", self.mean, d = digits);
        }
        format!(
            "{:.d$} ({:.d$} to {:.d$})",
            self.mean,
            self.low,
            self.high,
            d = digits
        )
    }
}

/// One arm's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Arm {
    pub name: String,
    pub file: String,
    pub report: Report,
    pub winners: Vec<Winner>,
}

/// What `study.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyReport {
    pub arms: Vec<Arm>,
    /// The cross-rule tournament (none with one arm).
    pub cross: Option<Bracket>,
    /// The arm of the cross-rule champion, and how many first-tier groups each arm's entrants won.
    pub champion_arm: Option<String>,
    pub group_wins: Vec<(String, usize)>,
}

/// Each file's replication, `overrides` applied; one error for two arms of one name.
fn arms_of(files: &[PathBuf], overrides: Overrides) -> Result<Vec<(Replication, &PathBuf)>> {
    let mut configs = Vec::new();
    for file in files {
        let mut config = Replication::load(file)?;
        overrides.apply_to(&mut config);
        if configs
            .iter()
            .any(|(c, _): &(Replication, &PathBuf)| c.name == config.name)
        {
            return Err(Error::input(
                file,
                None,
                format!(
                    "another arm is also named {:?}: each arm's replication file needs its own name",
                    config.name
                ),
            ));
        }
        configs.push((config, file));
    }
    if configs.is_empty() {
        return Err(Error::Usage("name at least one replication file".into()));
    }
    Ok(configs)
}

/// Runs (or resumes) the study of `files` into `out`: every phase still missing, in order.
pub fn study(
    files: &[PathBuf],
    overrides: Overrides,
    out: &Path,
    jobs: usize,
    progress: &dyn Progress,
) -> Result<StudyReport> {
    let configs = arms_of(files, overrides)?;
    let cross_spec: TournamentSpec = configs[0].0.tournament;
    let mut arms = Vec::new();
    let mut by_arm: Vec<Vec<Entrant>> = Vec::new();
    for (config, file) in &configs {
        let dir = out.join(&config.name);
        let report = replicate(config, file, &dir, jobs, progress)?;
        let (arm, mine) = measured(config, file, &dir, report, progress)?;
        arms.push(arm);
        by_arm.push(mine);
    }
    let entrants = cross_entrants(&by_arm);
    let cross = if arms.len() > 1 && entrants.len() >= 2 {
        let groups = entrants.len().div_ceil(cross_spec.group) as u64;
        progress.stage("cross-rule tournament", groups + u64::from(groups > 1));
        Some(run_tournament(
            &entrants,
            &cross_spec,
            &out.join("cross"),
            jobs,
            &|| progress.tick(),
        )?)
    } else {
        None
    };
    write_study(arms, cross, out)
}

/// Does one phase of the study, or shard `shard` of it ([`crate::experiments::phase`]): the
/// phase of every arm's replication and, for the tournament, the cross-rule tournament's groups
/// (whole: its final too). The report phase reads every arm's finished work (running none) and
/// writes the study's report.
pub fn study_phase(
    files: &[PathBuf],
    overrides: Overrides,
    out: &Path,
    phase: Phase,
    shard: Shard,
    jobs: usize,
    progress: &dyn Progress,
) -> Result<Option<StudyReport>> {
    let configs = arms_of(files, overrides)?;
    let cross_spec: TournamentSpec = configs[0].0.tournament;
    let mut plans = Vec::new();
    for (config, file) in &configs {
        plans.push(Plan::new(config, file, &out.join(&config.name))?);
    }
    if phase != Phase::Report {
        for plan in &plans {
            run_phase(plan, phase, shard, jobs, progress)?;
        }
        let entrants = cross_entrants(&arm_entrants(&plans)?);
        if phase == Phase::Tournament && plans.len() > 1 && entrants.len() >= 2 {
            play_tournament(
                &entrants,
                &cross_spec,
                &out.join("cross"),
                shard,
                jobs,
                progress,
            )?;
        }
        return Ok(None);
    }
    let mut arms = Vec::new();
    for ((config, file), plan) in configs.iter().zip(&plans) {
        let Some(report) = run_phase(plan, Phase::Report, shard, jobs, progress)? else {
            return Err(Error::Usage(format!("{}: no report", config.name)));
        };
        arms.push(measured(config, file, &plan.out, report, progress)?.0);
    }
    let entrants = cross_entrants(&arm_entrants(&plans)?);
    let cross = if plans.len() > 1 && entrants.len() >= 2 {
        match read_tournament(&entrants, &cross_spec, &out.join("cross"))? {
            Ok(b) => Some(b),
            Err(missing) => {
                return Err(Error::Usage(format!(
                    "the study's report needs the cross-rule tournament's {}, not finished: run the study with --phase tournament (every shard, then once without --shard) first",
                    missing.join(", ")
                )));
            }
        }
    } else {
        None
    };
    write_study(arms, cross, out).map(Some)
}

/// Every arm's final winners, labelled with the arm's name (each arm's runs must have finished).
fn arm_entrants(plans: &[Plan]) -> Result<Vec<Vec<Entrant>>> {
    let mut by_arm = Vec::new();
    for plan in plans {
        let mut mine = batch_winners(&plan.runs_dir())?;
        for e in &mut mine {
            e.label = format!("{}: {}", plan.config.name, e.label);
        }
        by_arm.push(mine);
    }
    Ok(by_arm)
}

/// The cross-rule tournament's entrants: taken in turn from each arm, so that every first-tier
/// group mixes the arms.
fn cross_entrants(by_arm: &[Vec<Entrant>]) -> Vec<Entrant> {
    let longest = by_arm.iter().map(Vec::len).max().unwrap_or(0);
    (0..longest)
        .flat_map(|k| by_arm.iter().filter_map(move |a| a.get(k).cloned()))
        .collect()
}

/// One arm's results: its replication's report and its runs' final winners measured alone; and
/// those winners as cross-rule entrants.
fn measured(
    config: &Replication,
    file: &Path,
    dir: &Path,
    report: Report,
    progress: &dyn Progress,
) -> Result<(Arm, Vec<Entrant>)> {
    progress.stage(&format!("{}: measuring the final winners", config.name), 0);
    let runs = dir.join("runs");
    let mut mine = batch_winners(&runs)?;
    let winners = measure_winners(&config.name, &runs, &mine)?;
    for e in &mut mine {
        e.label = format!("{}: {}", config.name, e.label);
    }
    let arm = Arm {
        name: config.name.clone(),
        file: file.display().to_string(),
        report,
        winners,
    };
    Ok((arm, mine))
}

/// The study's report from its arms and cross-rule tournament, written to `out`.
fn write_study(arms: Vec<Arm>, cross: Option<Bracket>, out: &Path) -> Result<StudyReport> {
    let (champion_arm, group_wins) = match &cross {
        Some(bracket) => {
            let arm_of = |label: &str| {
                arms.iter()
                    .map(|a| a.name.clone())
                    .find(|n| label.starts_with(&format!("{n}: ")))
            };
            let wins = arms
                .iter()
                .map(|a| {
                    let n = bracket
                        .tier1
                        .iter()
                        .filter(|e| arm_of(&e.winner).as_deref() == Some(a.name.as_str()))
                        .count();
                    (a.name.clone(), n)
                })
                .collect();
            (arm_of(&bracket.champion), wins)
        }
        None => (None, Vec::new()),
    };
    let report = StudyReport {
        arms,
        cross,
        champion_arm,
        group_wins,
    };
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create the study folder", e))?;
    write_atomic(&out.join("report.md"), report.markdown().as_bytes())?;
    let json =
        serde_json::to_string_pretty(&report).map_err(|e| Error::Usage(format!("study: {e}")))?;
    write_atomic(&out.join("study.json"), json.as_bytes())?;
    let mut csv = String::from(
        "arm,seed,type,name,alive,points,segments,live_sensors,speed,sensor_turn,first_turn_step,hinges\n",
    );
    for w in report.arms.iter().flat_map(|a| &a.winners) {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            w.arm,
            w.seed,
            w.r#type,
            w.name,
            w.alive,
            w.points,
            w.segments,
            w.live_sensors,
            w.speed,
            w.sensor_turn.map_or(String::new(), |t| t.to_string()),
            w.first_turn_step.map_or(String::new(), |s| s.to_string()),
            w.hinges
        ));
    }
    write_atomic(&out.join("winners.csv"), csv.as_bytes())?;
    #[cfg(feature = "pictures")]
    {
        let plot = size_and_speed(&report);
        use crate::pictures::plots::Chart;
        let canvas = plot.draw();
        canvas.save(&out.join("winners.svg"))?;
        canvas.save(&out.join("winners.png"))?;
    }
    Ok(report)
}

/// `winners.svg`/`.png`: each arm's final winners, speed alone against points, one colour per
/// arm (each arm's dots set a little apart so that equal sizes do not hide each other).
#[cfg(feature = "pictures")]
fn size_and_speed(report: &StudyReport) -> crate::pictures::plots::ScatterPlot {
    use crate::pictures::canvas::Colour;
    use crate::pictures::plots::{Axes, DotGroup, ScatterPlot};
    const COLOURS: [Colour; 4] = [
        Colour(30, 90, 200),
        Colour(200, 40, 40),
        Colour(40, 150, 60),
        Colour(150, 80, 170),
    ];
    let mut plot = ScatterPlot::new(Axes::new(
        "The runs' final winners: speed alone against size",
        "points (each arm's dots set apart by 0.15)",
        "speed alone (per 1,000 steps)",
    ));
    let n = report.arms.len() as f64;
    plot.groups = report
        .arms
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let offset = (k as f64 - (n - 1.0) / 2.0) * 0.15;
            DotGroup {
                name: format!("{} ({})", a.name, a.winners.len()),
                colour: COLOURS[k % COLOURS.len()],
                points: a
                    .winners
                    .iter()
                    .map(|w| (w.points as f64 + offset, w.speed))
                    .collect(),
            }
        })
        .collect();
    plot.note = Some("each dot one run's most numerous type with a mouth at the end".into());
    plot
}

fn live_sensors(desc: &CreatureDesc) -> usize {
    desc.segments
        .iter()
        .filter(|s| s.sensor.as_ref().is_some_and(|x| x.can_fire()))
        .count()
}

/// Each of `entrants` (the final winners of the finished runs in `runs`), measured alone.
fn measure_winners(arm: &str, runs: &Path, entrants: &[Entrant]) -> Result<Vec<Winner>> {
    let mut out = Vec::new();
    for &Entrant {
        ref creature,
        species,
        ..
    } in entrants
    {
        let text = creature.display().to_string();
        let checkpoint_file = PathBuf::from(text.rsplit_once('#').map_or(&text[..], |p| p.0));
        let cp = Checkpoint::load(&checkpoint_file)?;
        let Some(info) = cp.types.get(&species) else {
            continue;
        };
        let Some(body) = info.description.as_ref() else {
            continue;
        };
        let physics = cp.scenario.physics;
        let run = checkpoint_file
            .parent()
            .and_then(Path::parent)
            .unwrap_or(runs)
            .to_path_buf();
        out.push(Winner {
            arm: arm.to_string(),
            seed: cp.scenario.seed,
            r#type: species,
            name: info.name.clone(),
            alive: info.alive,
            points: body.points.len(),
            segments: body.segments.len(),
            live_sensors: live_sensors(body),
            speed: crate::sim::measure::solo_motion(body, physics, SPEED_STEPS).speed,
            sensor_turn: crate::sim::measure::sensor_turn(body, physics, TURN_STEPS),
            first_turn_step: first_turn(&run, physics)?,
            hinges: body.hinges.len(),
        });
    }
    Ok(out)
}

/// The first step of the earliest kept type of the run in `run` whose body turns towards a heart.
fn first_turn(run: &Path, physics: crate::base::physics::Physics) -> Result<Option<u64>> {
    let types = crate::io::history::load_types(run)?;
    let mut kept: Vec<(u64, u32, &CreatureDesc)> = types
        .iter()
        .filter_map(|(&i, t)| {
            let d = t.description.as_ref()?;
            (d.mouth.is_some() && live_sensors(d) > 0).then_some((t.first_step, i, d))
        })
        .collect();
    kept.sort_by_key(|k| (k.0, k.1));
    for (step, _, body) in kept {
        if crate::sim::measure::sensor_turn(body, physics, TURN_STEPS).is_some_and(|t| t > 0.0) {
            return Ok(Some(step));
        }
    }
    Ok(None)
}

/// How a measure is read off a final winner (`None`: the winner has no such value).
type Pick = fn(&Winner) -> Option<f64>;

/// The measures a study compares: label, how to read it, digits shown.
fn measures() -> [(&'static str, Pick, usize); 7] {
    [
        ("final winner's points", |w| Some(w.points as f64), 1),
        ("final winner's segments", |w| Some(w.segments as f64), 1),
        (
            "final winner's live sensors",
            |w| Some(w.live_sensors as f64),
            2,
        ),
        (
            "final winner's speed (per 1,000 steps)",
            |w| Some(w.speed),
            2,
        ),
        ("final winner's sensor turn (degrees)", |w| w.sensor_turn, 1),
        ("final winner's hinges", |w| Some(w.hinges as f64), 1),
        (
            "first step a kept type turns towards a heart",
            |w| w.first_turn_step.map(|s| s as f64),
            0,
        ),
    ]
}

/// One arm's values of a measure.
fn values(winners: &[Winner], pick: Pick) -> Vec<f64> {
    winners.iter().filter_map(pick).collect()
}

/// One arm's row labels and cells of the report's table for its final winners: each measure's
/// mean with its 95 % interval and its count.
pub fn mean_cells(winners: &[Winner]) -> Vec<(String, String)> {
    measures()
        .iter()
        .map(|&(label, pick, digits)| {
            let cell = Estimate::of(&values(winners, pick))
                .map_or("–".into(), |e| format!("{} n={}", e.show(digits), e.n));
            (format!("{label}: mean (95 %)"), cell)
        })
        .collect()
}

/// The block "`other` minus `base`": each measure's difference with Welch's 95 % interval, its
/// p-value, and the p-value after Holm's correction within the block's family (the measures
/// that vary, so that a test can be made). The verdict follows the corrected p-value. Each arm
/// is its name and its final winners.
pub fn differences(other: (&str, &[Winner]), base: (&str, &[Winner])) -> String {
    let measures = measures();
    let ((other_name, other), (base_name, base)) = (other, base);
    let tested: Vec<Option<(Estimate, f64)>> = measures
        .iter()
        .map(|&(_, pick, _)| {
            let (a, b) = (
                Estimate::of(&values(other, pick))?,
                Estimate::of(&values(base, pick))?,
            );
            if a.n < 2 || b.n < 2 {
                return None;
            }
            let d = a.minus(&b);
            Some((d, d.p_value()?))
        })
        .collect();
    let family: Vec<f64> = tested.iter().flatten().map(|t| t.1).collect();
    let mut corrected = statistics::holm(&family).into_iter();
    let mut s = format!(
        "\n**{} minus {}** (Welch's 95 % interval and two-sided p-value; Holm's correction over the {} measures tested here; a difference is found when the corrected p is below 0.05):\n\n",
        other_name,
        base_name,
        family.len()
    );
    for (&(label, pick, digits), test) in measures.iter().zip(&tested) {
        let line = match test {
            Some((d, p)) => {
                let holm = corrected.next().unwrap_or(1.0);
                let verdict = match (holm < 0.05, d.mean > 0.0) {
                    (true, true) => "higher",
                    (true, false) => "lower",
                    (false, _) if *p < 0.05 => "no difference found after the correction",
                    (false, _) => "no difference found",
                };
                format!(
                    "{}, {}, {} — {verdict}",
                    d.show(digits),
                    statistics::p_clause("p", *p),
                    statistics::p_clause("Holm p", holm)
                )
            }
            None => {
                let (a, b) = (values(other, pick), values(base, pick));
                if a.len() < 2 || b.len() < 2 {
                    "too few values".into()
                } else {
                    format!(
                        "{} against {}: the values do not vary, nothing to test",
                        Estimate::of(&a).map_or(0.0, |e| e.mean),
                        Estimate::of(&b).map_or(0.0, |e| e.mean)
                    )
                }
            }
        };
        s.push_str(&format!("- {label}: {line}\n"));
    }
    let turned = |w: &[Winner]| w.iter().filter(|w| w.first_turn_step.is_some()).count();
    s.push_str(&format!(
        "- runs in which a kept type turned towards a heart: {} of {} against {} of {}\n",
        turned(other),
        other.len(),
        turned(base),
        base.len()
    ));
    s
}

impl StudyReport {
    /// `report.md`.
    pub fn markdown(&self) -> String {
        let mut s = String::from("# Study: the same experiment under each rule\n\n");
        s.push_str("| | ");
        s.push_str(
            &self
                .arms
                .iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(" | "),
        );
        s.push_str(" |\n|---|");
        s.push_str(&"---|".repeat(self.arms.len()));
        s.push('\n');
        let row = |s: &mut String, label: &str, f: &dyn Fn(&Arm) -> String| {
            s.push_str(&format!("| {label} |"));
            for a in &self.arms {
                s.push_str(&format!(" {} |", f(a)));
            }
            s.push('\n');
        };
        row(&mut s, "runs × steps", &|a| {
            format!("{} × {}", a.report.runs, a.report.steps)
        });
        row(&mut s, "later / earlier / ties (same type)", &|a| {
            format!(
                "{} / {} / {} ({})",
                a.report.later_wins, a.report.earlier_wins, a.report.ties, a.report.same_type
            )
        });
        row(&mut s, "runs whose hunters died out (no contest)", &|a| {
            a.report.died_out.to_string()
        });
        row(
            &mut s,
            "share of later wins among contests (95 %, Wilson)",
            &|a| {
                let (lo, hi) = a.report.later_share_95;
                format!("{:.2} ({lo:.2} to {hi:.2})", a.report.later_share)
            },
        );
        let cells: Vec<Vec<(String, String)>> =
            self.arms.iter().map(|a| mean_cells(&a.winners)).collect();
        for (k, (label, _)) in cells.first().into_iter().flatten().enumerate() {
            s.push_str(&format!("| {label} |"));
            for arm in &cells {
                s.push_str(&format!(" {} |", arm[k].1));
            }
            s.push('\n');
        }
        if let Some(base) = self.arms.first() {
            for other in &self.arms[1..] {
                s.push_str(&differences(
                    (&other.name, &other.winners),
                    (&base.name, &base.winners),
                ));
            }
        }
        if let Some(cross) = &self.cross {
            s.push_str("\n## Cross-rule tournament\n\n");
            s.push_str(&format!(
                "Every arm's final winners in one two-tier tournament under the paper's rules (cross/bracket.md). Champion: **{}**",
                cross.champion
            ));
            if let Some(arm) = &self.champion_arm {
                s.push_str(&format!(", from the {arm} arm"));
            }
            s.push_str(".\n\nFirst-tier groups won: ");
            s.push_str(
                &self
                    .group_wins
                    .iter()
                    .map(|(a, n)| format!("{a} {n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            );
            s.push_str(&format!(" (of {}).\n", cross.tier1.len()));
        }
        s.push_str(
            "\nEach arm's own report: `<arm>/report/report.md`; one row per run: winners.csv; speed against size: winners.png.\n",
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mean_s_interval_is_student_s() {
        // 1, 2, 3: mean 2, standard deviation 1, so the half-width is t(2) / sqrt(3).
        let e = Estimate::of(&[1.0, 2.0, 3.0]).expect("values");
        assert_eq!(e.mean, 2.0);
        let half = 4.302_653 / 3f64.sqrt();
        assert!((e.high - e.mean - half).abs() < 1e-6 && (e.mean - e.low - half).abs() < 1e-6);
        assert!(Estimate::of(&[]).is_none());
        let one = Estimate::of(&[5.0]).expect("a value");
        assert!(one.show(1).contains("one value"));
    }

    #[test]
    fn welch_s_difference_holds_zero_for_the_same_values_and_not_for_shifted_ones() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [11.0, 12.0, 13.0, 14.0];
        let (ea, eb) = (Estimate::of(&a).expect("a"), Estimate::of(&b).expect("b"));
        let same = ea.minus(&ea);
        assert!(same.low < 0.0 && same.high > 0.0 && same.mean == 0.0);
        let d = eb.minus(&ea);
        // Equal variances 5/3 and n = 4: se = sqrt(2 · 5/12), df = 6, t = 2.446912.
        let se = (2.0 * 5.0 / 12.0f64).sqrt();
        let half = 2.446_912 * se;
        assert_eq!(d.mean, 10.0);
        assert!((d.high - 10.0 - half).abs() < 1e-5, "{d:?}");
        assert!(d.low > 0.0);
        // t = 10 / se on 6 degrees of freedom.
        let p = d.p_value().expect("the values vary");
        let t = 10.0 / se;
        assert!((p - statistics::t_two_sided_p(t, 6.0)).abs() < 1e-9, "{p}");
        // 3.4364e-5, by the same integral computed apart (a Python port of the continued fraction).
        assert!((p - 3.4364e-5).abs() < 1e-8, "{p}");
        assert_eq!(same.p_value(), Some(1.0));
        let flat = Estimate::of(&[2.0, 2.0]).expect("values");
        assert_eq!(flat.minus(&flat).p_value(), None);
    }
}
