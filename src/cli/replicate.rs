//! `stickyfeet replicate`: the paper's whole replication.

use std::path::PathBuf;

use sticky_feet::base::error::Result;
use sticky_feet::experiments::replication::Overrides;

use crate::cli::cores;

pub struct Bars {
    quiet: bool,
    bar: std::sync::Mutex<Option<sticky_feet::io::progress::Bar>>,
}

impl sticky_feet::experiments::replication::Progress for Bars {
    fn stage(&self, name: &str, total: u64) {
        if let Ok(mut b) = self.bar.lock() {
            if let Some(old) = b.take() {
                old.finish_and_clear();
            }
            if !self.quiet {
                eprintln!("{name}: {total}");
            }
            *b = Some(sticky_feet::io::progress::bar(total, self.quiet));
        }
    }
    fn tick(&self) {
        if let Ok(b) = self.bar.lock()
            && let Some(b) = b.as_ref()
        {
            b.inc(1);
        }
    }
}

/// What of a replication `stickyfeet replicate` does: one phase (or a shard of it), every
/// missing phase, or only its status.
pub struct Which {
    pub phase: Option<sticky_feet::experiments::phase::Phase>,
    pub shard: Option<sticky_feet::experiments::batch::Shard>,
    pub status: bool,
}

pub fn replicate(
    file: &std::path::Path,
    overrides: Overrides,
    out: Option<PathBuf>,
    which: Which,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::batch::Shard;
    use sticky_feet::experiments::phase;
    use sticky_feet::experiments::replication::{Plan, Replication};
    let plan = if which.status && out.is_none() && file.is_dir() {
        phase::plan_of_folder(file)?
    } else {
        let mut config = Replication::load(file)?;
        overrides.apply_to(&mut config);
        let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&config.name));
        Plan::new(&config, file, &out)?
    };
    if which.status {
        println!("{}", plan.out.display());
        for s in phase::status(&plan)? {
            println!("{}", s.line());
        }
        return Ok(());
    }
    let bars = Bars {
        quiet,
        bar: std::sync::Mutex::new(None),
    };
    let report = match which.phase {
        None => Some(phase::run_all(&plan, cores(jobs), &bars)?),
        Some(p) => phase::run_phase(
            &plan,
            p,
            which.shard.unwrap_or(Shard::WHOLE),
            cores(jobs),
            &bars,
        )?,
    };
    if let Ok(mut b) = bars.bar.lock()
        && let Some(b) = b.take()
    {
        b.finish_and_clear();
    }
    match report {
        Some(report) if !quiet => {
            let (lo, hi) = report.later_share_95;
            println!(
                "{} runs: later won {}, earlier {}, ties {} (share of later wins {:.2}, 95% {:.2}–{:.2}); champion {}; {:.0} s; wrote {}",
                report.runs,
                report.later_wins,
                report.earlier_wins,
                report.ties,
                report.later_share,
                lo,
                hi,
                report.champion,
                report.wall_seconds,
                plan.out.join("report").display()
            );
        }
        None if !quiet => {
            if let Some(p) = which.phase {
                println!(
                    "phase {}{} done in {}",
                    p.name(),
                    which.shard.map_or(String::new(), |s| format!(
                        " shard {}/{}",
                        s.index + 1,
                        s.count
                    )),
                    plan.out.display()
                );
            }
        }
        _ => {}
    }
    Ok(())
}

/// `stickyfeet study`: the same study under each rule, and a tournament across them.
pub fn study(
    files: &[PathBuf],
    overrides: Overrides,
    out: Option<PathBuf>,
    which: Which,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::study::{study, study_phase};
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join("study"));
    let bars = Bars {
        quiet,
        bar: std::sync::Mutex::new(None),
    };
    let report = match which.phase {
        None => Some(study(files, overrides, &out, cores(jobs), &bars)?),
        Some(p) => study_phase(
            files,
            overrides,
            &out,
            p,
            which
                .shard
                .unwrap_or(sticky_feet::experiments::batch::Shard::WHOLE),
            cores(jobs),
            &bars,
        )?,
    };
    if let Ok(mut b) = bars.bar.lock()
        && let Some(b) = b.take()
    {
        b.finish_and_clear();
    }
    let Some(report) = report else {
        return Ok(());
    };
    if !quiet {
        for arm in &report.arms {
            let r = &arm.report;
            println!(
                "{}: {} runs, later won {}, earlier {}, ties {}",
                arm.name, r.runs, r.later_wins, r.earlier_wins, r.ties
            );
        }
        if let Some(cross) = &report.cross {
            println!("cross-rule champion: {}", cross.champion);
        }
        println!("wrote {}", out.join("report.md").display());
    }
    Ok(())
}
