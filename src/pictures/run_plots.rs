//! The plots of a run (`stickyfeet plot`), drawn with [`crate::pictures::plots`]:
//!
//! | file | what |
//! |---|---|
//! | `lineage.svg`/`.png` | population of every type over time as a lineage (Muller) plot: each type a band as tall as its creatures and its descendants', nested inside its parent's band, one colour per type ([`crate::pictures::palette`]); small types are counted in their nearest drawn ancestor |
//! | `captures.svg`/`.png` | captures and births (children placed) per bin of steps, from `events.csv`; for a contest or tournament, captures of another type per census interval, from `census.csv` |
//! | `energy.svg`/`.png` | under the energy model: hunters and food alive over time and the hunters' mean energy, from `energy.csv` |
//! | `speed.svg`/`.png` | solo speed ([`crate::sim::measure::solo_motion`], per 1,000 steps) of the most numerous type that has a mouth, over time |
//!
//! Populations over time are rebuilt from `types.ron` and `events.csv`: a type starts with the
//! creatures placed at step 0 (its `born` minus the children of its type in the events), gains
//! one per child placed and loses one per creature captured. The rebuilt final counts must equal
//! `types.ron`'s `alive`, or the run is refused. Contest and tournament runs log no capture
//! events, so they have no lineage plot, nor a speed plot (a contest's counts do not change):
//! only the captures plot, from their census.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::io::recording::{CaptureEvent, RunFolder};
use crate::pictures::canvas::{Colour, ImageFormat};
use crate::pictures::palette::type_colour;
use crate::pictures::plots::{Axes, Band, BandPlot, Chart, LinePlot, Series, ticks};

/// Creatures of each type at sample steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Populations {
    /// The sample steps, from 0 to the run's last step.
    pub steps: Vec<u64>,
    /// `counts[k][t]`: creatures of type `t` alive after step `steps[k]`.
    pub counts: Vec<Vec<u32>>,
}

/// Rebuilds the population of every type at `samples` + 1 evenly spaced steps.
pub fn populations(
    run: &RunFolder,
    events: &[CaptureEvent],
    samples: usize,
) -> Result<Populations> {
    let n = type_slots(run);
    let mut count: Vec<i64> = (0..n as u32)
        .map(|t| run.types.get(&t).map_or(0, |t| t.born as i64))
        .collect();
    // Every change of a type's count, by step: captures (the prey leaves, the child arrives)
    // and, under the energy model, starvations and food placed.
    let mut changes: Vec<(u64, u32, i64)> = Vec::with_capacity(events.len() * 2);
    for e in events {
        changes.push((e.step, e.prey_type, -1));
        if let Some((_, t)) = e.child {
            changes.push((e.step, t, 1));
        }
    }
    for e in run.energy_events()? {
        changes.push((e.step, e.species, if e.starved { -1 } else { 1 }));
    }
    changes.sort_by_key(|c| c.0);
    let apply = |count: &mut [i64], &(_, t, d): &(u64, u32, i64)| {
        if let Some(c) = count.get_mut(t as usize) {
            *c += d;
        }
    };
    for &(_, t, d) in &changes {
        // What the creatures placed at step 0 are: the types' births less their later arrivals.
        if d > 0
            && let Some(c) = count.get_mut(t as usize)
        {
            *c -= d;
        }
    }
    let samples = samples.max(1);
    let last = run.steps.max(1);
    let steps: Vec<u64> = (0..=samples)
        .map(|k| (last as u128 * k as u128 / samples as u128) as u64)
        .collect();
    let mut counts = Vec::with_capacity(steps.len());
    let mut next = 0;
    let snapshot = |count: &[i64]| count.iter().map(|&c| c.max(0) as u32).collect::<Vec<u32>>();
    for &s in &steps {
        // Events of step e happen during step e, so they count from step e + 1 on.
        while next < changes.len() && changes[next].0 < s {
            apply(&mut count, &changes[next]);
            next += 1;
        }
        counts.push(snapshot(&count));
    }
    for c in &changes[next..] {
        apply(&mut count, c);
    }
    for (&t, info) in &run.types {
        let t = t as usize;
        if count[t] != info.alive as i64 {
            return Err(Error::Usage(format!(
                "{}: the events do not add up to the types' counts (type {t}: {} from the events, {} in types.ron); contest and tournament runs log no events, so have no lineage",
                run.dir.display(),
                count[t],
                info.alive
            )));
        }
    }
    if let Some(last) = counts.last_mut() {
        *last = snapshot(&count);
    }
    Ok(Populations { steps, counts })
}

/// One more than the highest type index: the length of tables indexed by type.
fn type_slots(run: &RunFolder) -> usize {
    run.types.keys().next_back().map_or(0, |&t| t as usize + 1)
}

/// The lineage (Muller) plot: the `drawn` most abundant types (summed over time), their
/// ancestors and the founders each get a band; the rest are counted in their nearest drawn
/// ancestor. The ten most abundant are named in the legend.
pub fn lineage_plot(run: &RunFolder, pops: &Populations, drawn: usize) -> BandPlot {
    let n = type_slots(run);
    let parent = |t: usize| {
        run.types
            .get(&(t as u32))?
            .parent
            .map(|p| p as usize)
            .filter(|&p| p < n && p != t)
    };
    let total: Vec<u64> = (0..n)
        .map(|t| pops.counts.iter().map(|c| u64::from(c[t])).sum())
        .collect();
    let mut by_total: Vec<usize> = (0..n).filter(|&t| total[t] > 0).collect();
    by_total.sort_by(|&a, &b| total[b].cmp(&total[a]).then(a.cmp(&b)));
    let mut keep = vec![false; n];
    for &t in by_total.iter().take(drawn) {
        let mut u = Some(t);
        while let Some(x) = u {
            if keep[x] {
                break;
            }
            keep[x] = true;
            u = parent(x);
        }
    }
    for (t, k) in keep.iter_mut().enumerate() {
        if parent(t).is_none() {
            *k = true;
        }
    }
    // Each type's nearest drawn ancestor (itself if drawn).
    let owner: Vec<usize> = (0..n)
        .map(|t| {
            let mut u = t;
            while !keep[u] {
                match parent(u) {
                    Some(p) => u = p,
                    None => break,
                }
            }
            u
        })
        .collect();
    let mut children: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    let mut roots = Vec::new();
    for t in (0..n).filter(|&t| keep[t]) {
        match parent(t) {
            Some(p) => children.entry(owner[p]).or_default().push(t),
            None => roots.push(t),
        }
    }
    // Pre-order: parents before children, so children are drawn over their parent's band.
    let mut order = Vec::new();
    let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
    while let Some(t) = stack.pop() {
        order.push(t);
        if let Some(c) = children.get(&t) {
            stack.extend(c.iter().rev());
        }
    }
    let samples = pops.steps.len();
    let mut own = vec![vec![0f64; samples]; n];
    for (k, c) in pops.counts.iter().enumerate() {
        for t in 0..n {
            own[owner[t]][k] += f64::from(c[t]);
        }
    }
    let mut clade = own.clone();
    for &t in order.iter().rev() {
        if let Some(p) = parent(t).map(|p| owner[p]) {
            let add = clade[t].clone();
            for (a, b) in clade[p].iter_mut().zip(&add) {
                *a += b;
            }
        }
    }
    let mut lower = vec![vec![0f64; samples]; n];
    for k in 0..samples {
        let mut base = 0.0;
        for &r in &roots {
            lower[r][k] = base;
            base += clade[r][k];
        }
        for &t in &order {
            let mut next = lower[t][k] + own[t][k] / 2.0;
            for &c in children.get(&t).into_iter().flatten() {
                lower[c][k] = next;
                next += clade[c][k];
            }
        }
    }
    let named: Vec<usize> = by_total
        .iter()
        .copied()
        .filter(|&t| keep[t])
        .take(10)
        .collect();
    let x: Vec<f64> = pops.steps.iter().map(|&s| s as f64).collect();
    let mut plot = BandPlot::new(Axes::new(
        &format!("Lineage of {} (seed {})", run.scenario, run.seed),
        "step",
        "creatures (each type nested in its parent's band)",
    ));
    plot.axes.x_range = Some((0.0, run.steps.max(1) as f64));
    // Named bands first, for the legend, then the rest, keeping the pre-order for nesting.
    for &t in &order {
        let info = run.types.get(&(t as u32)).filter(|_| named.contains(&t));
        let colour = type_colour(t as u32, run.is_food(t as u32));
        plot.bands.push(Band {
            name: info.map_or(String::new(), |i| format!("{} (peak {})", i.name, i.peak)),
            label: info.map(|i| i.name.clone()),
            // The named types in their colours, the others paler, so that they stand out.
            colour: if info.is_some() { colour } else { pale(colour) },
            x: x.clone(),
            lower: lower[t].clone(),
            upper: (0..samples).map(|k| lower[t][k] + clade[t][k]).collect(),
        });
    }
    plot
}

/// `c` halfway to white.
fn pale(Colour(r, g, b): Colour) -> Colour {
    let half = |v: u8| ((u16::from(v) + 255) / 2) as u8;
    Colour(half(r), half(g), half(b))
}

/// `n` with thousands separated by commas.
pub fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Captures and births per bin of steps (about 100 bins).
pub fn captures_plot(run: &RunFolder, events: &[CaptureEvent]) -> LinePlot {
    let last = run.steps.max(1);
    let (_, width) = ticks(0.0, last as f64 / 100.0, 1);
    let width = (width.max(1.0)) as u64;
    let bins = last.div_ceil(width) as usize;
    let mut captures = vec![0u64; bins.max(1)];
    let mut births = vec![0u64; bins.max(1)];
    for e in events {
        let b = ((e.step / width) as usize).min(captures.len() - 1);
        captures[b] += 1;
        if e.child.is_some() {
            births[b] += 1;
        }
    }
    let series = |v: &[u64]| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = v
            .iter()
            .enumerate()
            .map(|(k, &c)| ((k as u64 * width) as f64, c as f64))
            .collect();
        if let Some(&(_, y)) = pts.last() {
            pts.push(((v.len() as u64 * width).min(last) as f64, y));
        }
        pts
    };
    let mut plot = LinePlot::new(Axes::new(
        &format!(
            "Captures and births in {} (seed {}): {} captures, {} births",
            run.scenario,
            run.seed,
            thousands(events.len() as u64),
            thousands(events.iter().filter(|e| e.child.is_some()).count() as u64)
        ),
        "step",
        &format!("per {} steps", thousands(width)),
    ));
    plot.axes.x_range = Some((0.0, last as f64));
    let mut c = Series::new("captures", Colour(200, 40, 40), series(&captures));
    c.steps = true;
    c.fill = true;
    let mut b = Series::new("births", Colour(30, 90, 200), series(&births));
    b.steps = true;
    b.dashed = true;
    plot.series = vec![c, b];
    plot
}

/// The most numerous type with a mouth at each sample (`None` where there is none, or where
/// the run did not keep its body), and its solo speed, measured once per type.
pub fn dominant_speeds(run: &RunFolder, pops: &Populations) -> Vec<(u64, Option<(u32, f64)>)> {
    let mut speeds: BTreeMap<u32, Option<f64>> = BTreeMap::new();
    pops.steps
        .iter()
        .zip(&pops.counts)
        .map(|(&s, c)| {
            let top = c
                .iter()
                .enumerate()
                .filter(|&(t, &n)| n > 0 && !run.is_food(t as u32))
                .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))
                .map(|(t, _)| t as u32);
            let v = top.and_then(|t| {
                let speed = *speeds.entry(t).or_insert_with(|| {
                    let body = run.types.get(&t)?.description.as_ref()?;
                    Some(crate::sim::measure::solo_motion(body, run.physics, 2000).speed)
                });
                Some((t, speed?))
            });
            (s, v)
        })
        .collect()
}

pub fn speed_plot(run: &RunFolder, dominant: &[(u64, Option<(u32, f64)>)]) -> LinePlot {
    let pts: Vec<(f64, f64)> = dominant
        .iter()
        .filter_map(|&(s, v)| v.map(|(_, speed)| (s as f64, speed)))
        .collect();
    let changes = dominant
        .windows(2)
        .filter(|w| w[0].1.map(|v| v.0) != w[1].1.map(|v| v.0))
        .count();
    let last = dominant.last().and_then(|d| d.1);
    let mut plot = LinePlot::new(Axes::new(
        &format!(
            "Speed of the most numerous hunter in {} (seed {}){}",
            run.scenario,
            run.seed,
            last.map_or(String::new(), |(t, v)| format!(
                ": {} at the end, {v:.2}",
                run.types.get(&t).map_or("?", |x| x.name.as_str())
            ))
        ),
        &format!("step ({changes} changes of the most numerous type)"),
        "solo speed per 1,000 steps",
    ));
    plot.axes.x_range = dominant.last().map(|&(s, _)| (0.0, (s as f64).max(1.0)));
    let mut s = Series::new("", Colour(20, 140, 60), pts);
    s.steps = true;
    plot.series = vec![s];
    // Name the type where it takes over; the plot leaves out a name that would cover another,
    // so the names of the types that held on longest go first.
    let mut takeovers: Vec<(usize, u64, f64, u32)> = Vec::new();
    let mut previous = None;
    for &(step, v) in dominant {
        match v {
            Some((t, speed)) if previous != Some(t) => takeovers.push((1, step, speed, t)),
            Some(_) => {
                if let Some(last) = takeovers.last_mut() {
                    last.0 += 1;
                }
            }
            None => {}
        }
        previous = v.map(|v| v.0);
    }
    takeovers.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    plot.notes = takeovers
        .into_iter()
        .map(|(_, step, speed, t)| {
            (
                step as f64,
                speed,
                run.types.get(&t).map_or("?".into(), |x| x.name.clone()),
            )
        })
        .collect();
    plot
}

/// The plots of `run` by name: `lineage`, `captures`, `speed` (and `energy` under the energy
/// model). A contest or tournament logs no
/// capture events, so it has no lineage, and no most numerous type to follow (a contest's counts
/// do not change): only its captures, from `census.csv`.
pub fn run_charts(run: &RunFolder) -> Result<Vec<(&'static str, Box<dyn Chart>)>> {
    if run.contest {
        let mut census = census_captures(&run.dir)?;
        // The census is taken every so many steps; the summary has the totals at the end.
        if census.last().is_none_or(|r| r.0 < run.steps) {
            census.push((run.steps, run.captures, run.births));
        }
        return Ok(vec![(
            "captures",
            Box::new(contest_captures_plot(run, &census)),
        )]);
    }
    let events = run.events()?;
    let pops = populations(run, &events, 300)?;
    let dominant = dominant_speeds(run, &populations(run, &events, 100)?);
    let mut charts: Vec<(&'static str, Box<dyn Chart>)> = vec![
        ("lineage", Box::new(lineage_plot(run, &pops, 40))),
        ("captures", Box::new(captures_plot(run, &events))),
        ("speed", Box::new(speed_plot(run, &dominant))),
    ];
    let energy = run.dir.join("energy.csv");
    if energy.exists() {
        charts.push(("energy", Box::new(energy_plot(run, &read_energy(&energy)?))));
    }
    Ok(charts)
}

/// One row of `energy.csv`, the columns the plot draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyRow {
    pub step: u64,
    pub hunters: f64,
    pub food: f64,
    pub mean_hunter_energy: f64,
    pub starved: u64,
    pub regrown: u64,
}

/// `energy.csv`'s rows.
fn read_energy(path: &Path) -> Result<Vec<EnergyRow>> {
    let rows = csv_columns::<f64, 6>(
        path,
        "read the energy census",
        [
            "step",
            "hunters",
            "food",
            "mean_hunter_energy",
            "starved",
            "regrown",
        ],
        "not an energy row (step,hunters,food,energy,mean_hunter_energy,starved,regrown,…)",
    )?;
    Ok(rows
        .into_iter()
        .map(|[step, hunters, food, mean, starved, regrown]| EnergyRow {
            step: step as u64,
            hunters,
            food,
            mean_hunter_energy: mean,
            starved: starved as u64,
            regrown: regrown as u64,
        })
        .collect())
}

/// The columns `names` of every row of the CSV file `path` (found by its header), each parsed
/// as a `T`; `reading` says what reading it is for in an I/O error, `not_a_row` what a row that
/// does not parse is not.
fn csv_columns<T: std::str::FromStr + Copy + Default, const N: usize>(
    path: &Path,
    reading: &'static str,
    names: [&str; N],
    not_a_row: &str,
) -> Result<Vec<[T; N]>> {
    let text = crate::base::input::read_text(path, reading)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut columns = [0; N];
    for (c, name) in columns.iter_mut().zip(names) {
        *c = header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| Error::input(path, Some((1, 1)), format!("no `{name}` column")))?;
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let mut row = [T::default(); N];
        for (v, &c) in row.iter_mut().zip(&columns) {
            *v = f
                .get(c)
                .and_then(|v| v.trim().parse::<T>().ok())
                .ok_or_else(|| Error::input(path, Some((k + 2, 1)), not_a_row.to_string()))?;
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Under the energy model: hunters and food alive over time, and the hunters' mean energy
/// (dashed, on the same axis), from `energy.csv`.
pub fn energy_plot(run: &RunFolder, rows: &[EnergyRow]) -> LinePlot {
    let (starved, regrown) = rows.last().map_or((0, 0), |r| (r.starved, r.regrown));
    let mut plot = LinePlot::new(Axes::new(
        &format!(
            "Hunters and food in {} (seed {}) under the energy model",
            run.scenario, run.seed
        ),
        "step",
        "creatures alive; hunters' mean energy",
    ));
    plot.axes.x_range = Some((0.0, run.steps.max(1) as f64));
    plot.note = Some(format!(
        "{} starved, {} food regrown (from energy.csv)",
        thousands(starved),
        thousands(regrown)
    ));
    let series = |pick: fn(&EnergyRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.step as f64, pick(r))).collect()
    };
    let mut mean = Series::new(
        "mean energy",
        Colour(120, 120, 120),
        series(|r| r.mean_hunter_energy),
    );
    mean.dashed = true;
    plot.series = vec![
        Series::new("hunters", Colour(200, 40, 40), series(|r| r.hunters)),
        Series::new("food", Colour(40, 150, 60), series(|r| r.food)),
        mean,
    ];
    plot
}

/// `census.csv`'s running totals: (step, captures, births).
fn census_captures(dir: &Path) -> Result<Vec<(u64, u64, u64)>> {
    let rows = csv_columns::<u64, 3>(
        &dir.join("census.csv"),
        "read the census",
        ["step", "captures", "births"],
        "not a census row (step,population,live_types,births,captures,…)",
    )?;
    Ok(rows.into_iter().map(|[s, c, b]| (s, c, b)).collect())
}

/// A contest's (or tournament's) captures of other types (and, in a tournament, the winners'
/// copies) per census interval, from `census.csv`'s running totals; the title gives each
/// type's captures (`types.csv`).
pub fn contest_captures_plot(run: &RunFolder, census: &[(u64, u64, u64)]) -> LinePlot {
    let interval = census
        .windows(2)
        .map(|w| w[1].0.saturating_sub(w[0].0))
        .max()
        .unwrap_or(run.steps.max(1));
    let per = |pick: fn(&(u64, u64, u64)) -> u64| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = census
            .windows(2)
            .map(|w| {
                (
                    w[0].0 as f64,
                    pick(&w[1]).saturating_sub(pick(&w[0])) as f64,
                )
            })
            .collect();
        if let (Some(&(_, y)), Some(last)) = (pts.last(), census.last()) {
            pts.push((last.0 as f64, y));
        }
        pts
    };
    let total = census.last().map_or(0, |r| r.1);
    let births = census.last().map_or(0, |r| r.2);
    let by_type: Vec<String> = run
        .types
        .values()
        .filter(|t| t.captures > 0)
        .map(|t| format!("{} {}", t.name, t.captures))
        .collect();
    let mut plot = LinePlot::new(Axes::new(
        &format!(
            "Captures of another type in {} (seed {}): {}",
            run.scenario,
            run.seed,
            thousands(total)
        ),
        "step",
        &format!("per {} steps (from census.csv)", thousands(interval)),
    ));
    plot.axes.x_range = Some((0.0, run.steps.max(1) as f64));
    plot.note = Some(if by_type.is_empty() {
        "no captures of another type".to_string()
    } else {
        format!("by {}", by_type.join(", "))
    });
    let mut c = Series::new("captures", Colour(200, 40, 40), per(|r| r.1));
    c.steps = true;
    c.fill = true;
    plot.series = vec![c];
    if births > 0 {
        let mut b = Series::new("copies", Colour(30, 90, 200), per(|r| r.2));
        b.steps = true;
        b.dashed = true;
        plot.series.push(b);
    }
    plot
}

/// Writes the plots of the run in `dir` into `out` in each of `formats`; returns the files.
pub fn write_run_plots(dir: &Path, out: &Path, formats: &[ImageFormat]) -> Result<Vec<PathBuf>> {
    let run = RunFolder::open(dir)?;
    if !dir.join("events.csv").exists() {
        return Err(Error::Usage(format!(
            "{}: this run has no events.csv (its world does not evolve): nothing to plot",
            dir.display()
        )));
    }
    let charts = run_charts(&run)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create the output folder", e))?;
    let mut written = Vec::new();
    for (name, chart) in &charts {
        let canvas = chart.draw();
        for f in formats {
            let path = out.join(format!("{name}.{}", f.extension()));
            canvas.save(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::creature::{CreatureDesc, PointDesc};
    use crate::evolution::species::TypeInfo;

    fn info(name: &str, parent: Option<u32>, born: u64, alive: u64, mouth: bool) -> TypeInfo {
        TypeInfo {
            name: name.into(),
            parent,
            description: Some(CreatureDesc {
                name: name.into(),
                points: vec![
                    PointDesc {
                        mark: None,
                        x: 0.0,
                        y: 0.0,
                        mass: None,
                    },
                    PointDesc {
                        mark: None,
                        x: 1.0,
                        y: 0.0,
                        mass: None,
                    },
                ],
                segments: Vec::new(),
                heart: 0,
                mouth: mouth.then_some(1),
                hinges: Vec::new(),
            }),
            mutations: Vec::new(),
            first_step: 0,
            extinct_step: None,
            alive,
            peak: alive,
            born,
            captures: 0,
        }
    }

    fn capture(step: u64, prey_type: u32, child_type: u32) -> CaptureEvent {
        CaptureEvent {
            step,
            predator: 0,
            predator_type: 0,
            prey: 1,
            prey_type,
            child: Some((100 + step, child_type)),
            mutations: String::new(),
        }
    }

    /// Food (type 0, 4 at the start), a hunter A (type 1, 1 at the start), its mutant B (type 2)
    /// and B's mutant C (type 3): each capture eats a food creature.
    fn world() -> (RunFolder, Vec<CaptureEvent>) {
        let events = vec![
            capture(10, 0, 1),
            capture(20, 0, 2),
            capture(30, 0, 3),
            capture(40, 1, 3),
        ];
        let run = RunFolder {
            dir: "x".into(),
            scenario: "t".into(),
            seed: 0,
            steps: 100,
            torus: crate::base::torus::Torus::default(),
            physics: crate::base::physics::Physics::default(),
            contest: false,
            captures: 4,
            births: 4,
            types: (0..)
                .zip([
                    info("food", None, 4, 1, false),
                    info("A", None, 2, 1, true),
                    info("B", Some(1), 1, 1, true),
                    info("C", Some(2), 2, 2, true),
                ])
                .collect(),
        };
        (run, events)
    }

    #[test]
    fn populations_follow_the_events_and_end_at_the_types_counts() {
        let (run, events) = world();
        let p = populations(&run, &events, 10).expect("adds up");
        assert_eq!(p.steps[..4], [0, 10, 20, 30]);
        assert_eq!(p.counts[0], vec![4, 1, 0, 0]);
        assert_eq!(p.counts[2], vec![3, 2, 0, 0]);
        assert_eq!(p.counts[10], vec![1, 1, 1, 2]);
        let mut wrong = run.clone();
        if let Some(c) = wrong.types.get_mut(&3) {
            c.alive = 5;
        }
        assert!(populations(&wrong, &events, 10).is_err());
    }

    #[test]
    fn each_band_lies_inside_its_parents_and_the_stack_is_the_population() {
        let (run, events) = world();
        let p = populations(&run, &events, 10).expect("adds up");
        let plot = lineage_plot(&run, &p, 10);
        // Founders in index order, each followed by its descendants: food, then A, B, C.
        let names: Vec<&str> = plot
            .bands
            .iter()
            .map(|b| b.name.split(' ').next().unwrap_or(""))
            .collect();
        assert_eq!(names, ["food", "A", "B", "C"]);
        let band = |k: usize| &plot.bands[k];
        for k in 0..p.steps.len() {
            let total: u32 = p.counts[k].iter().sum();
            let top = band(0).upper[k].max(band(1).upper[k]);
            assert_eq!(top, f64::from(total), "sample {k}");
            // C inside B inside A.
            for (child, parent) in [(3, 2), (2, 1)] {
                assert!(band(child).lower[k] >= band(parent).lower[k] - 1e-12);
                assert!(band(child).upper[k] <= band(parent).upper[k] + 1e-12);
            }
        }
        // At the end A's band is A, B and C: 1 + 1 + 2 creatures tall.
        assert_eq!(band(1).upper[10] - band(1).lower[10], 4.0);
    }
}
