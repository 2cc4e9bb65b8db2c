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

pub fn replicate(
    file: &std::path::Path,
    overrides: Overrides,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use sticky_feet::experiments::replication::{Replication, replicate};
    let mut config = Replication::load(file)?;
    overrides.apply_to(&mut config);
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&config.name));
    let bars = Bars {
        quiet,
        bar: std::sync::Mutex::new(None),
    };
    let report = replicate(&config, file, &out, cores(jobs), &bars)?;
    if let Ok(mut b) = bars.bar.lock()
        && let Some(b) = b.take()
    {
        b.finish_and_clear();
    }
    if !quiet {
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
            out.join("report").display()
        );
    }
    Ok(())
}

/// `stickyfeet study`: the same study under each rule, and a tournament across them.
pub fn study(
    files: &[PathBuf],
    overrides: Overrides,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    quiet: bool,
) -> Result<()> {
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join("study"));
    let bars = Bars {
        quiet,
        bar: std::sync::Mutex::new(None),
    };
    let report =
        sticky_feet::experiments::study::study(files, overrides, &out, cores(jobs), &bars)?;
    if let Ok(mut b) = bars.bar.lock()
        && let Some(b) = b.take()
    {
        b.finish_and_clear();
    }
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
