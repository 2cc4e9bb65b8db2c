//! How a replication's between-generation contests differ from the paper's, with the tests that
//! say whether they do, and the choices the paper leaves open that a replication has to make.
//! The replication's `report.md` carries this section (see [`markdown`]).

use crate::experiments::statistics::{chi_square_two_samples, fisher_exact, p_clause, show_p};

/// The outcomes of a set of between-generation contests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outcomes {
    pub later: u64,
    pub earlier: u64,
    /// Every tie, the runs whose most numerous type stayed the same included.
    pub ties: u64,
    /// Of `ties`: the runs whose most numerous type was the same at both times (scored a tie
    /// without a contest).
    pub same_type: u64,
}

/// The paper's 100 contests: 87 later wins, 11 earlier, 2 ties (it does not say whether any
/// was the same type at both times).
pub const PAPER: Outcomes = Outcomes {
    later: 87,
    earlier: 11,
    ties: 2,
    same_type: 0,
};

impl Outcomes {
    fn contests(&self) -> u64 {
        self.later + self.earlier + self.ties
    }
    fn decided(&self) -> u64 {
        self.later + self.earlier
    }
}

/// The three tests of `here` against the paper, each as (what, here, the paper, p).
pub fn tests(here: Outcomes) -> [(String, String, String, f64); 3] {
    let (n, m) = (here.contests(), PAPER.contests());
    let earlier = fisher_exact(
        here.earlier,
        n - here.earlier,
        PAPER.earlier,
        m - PAPER.earlier,
    );
    let (_, df, mix) = chi_square_two_samples(
        &[here.later, here.earlier, here.ties],
        &[PAPER.later, PAPER.earlier, PAPER.ties],
    );
    let later_decided = fisher_exact(here.later, here.earlier, PAPER.later, PAPER.earlier);
    let share = |k: u64, of: u64| format!("{k} of {of} ({:.3})", k as f64 / of.max(1) as f64);
    [
        (
            "earlier wins among all contests (Fisher's exact test)".into(),
            share(here.earlier, n),
            share(PAPER.earlier, m),
            earlier,
        ),
        (
            format!("the whole mix, later / earlier / ties (Pearson's χ², {df} df)"),
            format!("{} / {} / {}", here.later, here.earlier, here.ties),
            format!("{} / {} / {}", PAPER.later, PAPER.earlier, PAPER.ties),
            mix,
        ),
        (
            "later wins among decided contests (Fisher's exact test)".into(),
            share(here.later, here.decided()),
            share(PAPER.later, PAPER.decided()),
            later_decided,
        ),
    ]
}

/// The section "Against the paper" of a replication's report: the tests, what they say, and
/// the assumptions the paper does not fix. `steps`: this replication's run length and early
/// step, the paper's being 2,000,000 and 500,000; `contest_steps`: the contest's length;
/// `tournament_steps`: the tournament encounter's cap.
pub fn markdown(
    here: Outcomes,
    steps: (u64, u64),
    contest_steps: u64,
    tournament_steps: u64,
) -> String {
    let mut s = String::from("## Against the paper\n\n");
    if steps != (2_000_000, 500_000) {
        s.push_str(&format!(
            "These runs are not the paper's length ({} steps, the early type taken at step {}, against the paper's 2000000 and 500000): the tests below compare different experiments.\n\n",
            steps.0, steps.1
        ));
    }
    s.push_str("| test | this replication | the paper | p (two-sided) |\n|---|---|---|---|\n");
    let tests = tests(here);
    for (what, mine, theirs, p) in &tests {
        s.push_str(&format!(
            "| {what} | {mine} | {theirs} | {} |\n",
            show_p(*p)
        ));
    }
    let [earlier, mix, decided] = tests.map(|t| t.3);
    let found = |p: f64| {
        if p < 0.05 {
            "differs"
        } else {
            "does not differ"
        }
    };
    s.push_str(&format!(
        "\nAt the 5 % level, the share of earlier wins {} from the paper's ({}), the whole mix {} ({}), and the later creature's share of the decided contests {} ({}).",
        found(earlier),
        p_clause("p", earlier),
        found(mix),
        p_clause("p", mix),
        found(decided),
        p_clause("p", decided)
    ));
    if here.same_type > 0 {
        s.push_str(&format!(
            " The share of later wins among all runs ({:.2} against the paper's {:.2}) is close in part because {} of the {} ties are runs whose most numerous type was the same at both times: they are scored ties without a contest, where the paper reports {} ties in all.",
            here.later as f64 / here.contests().max(1) as f64,
            PAPER.later as f64 / PAPER.contests() as f64,
            here.same_type,
            here.ties,
            PAPER.ties
        ));
    }
    s.push_str(&format!(
        "\n\n### What the paper does not fix\n\n\
         - **The contest's length.** The paper counts captures \"in a fixed number of time steps\" and does not give the number; this replication's contests run {contest_steps} steps. A longer contest may let a slower earlier creature catch up, a shorter one leave more ties.\n\
         - **The tournament's cap.** The paper's encounters end when one type is left, with no cap; here an encounter ends at {tournament_steps} steps at the latest, won by the most numerous type.\n\
         - **The same type at both times.** The paper does not say what happens when a run's most numerous type at the early step is still the most numerous at the end. Here such a run is a tie without a contest, and Figure 5 draws it at (0, 0).\n\
         - **Ties.** Here a tie is equal captures; the paper does not define its two.\n\n\
         Whether the gap in earlier wins comes from the contest's length is open: the contests of a subset of runs, again at half and at twice the length (`--contest-steps {}` and `{}`), would say; that check needs the 2,000,000-step runs' checkpoints and was not run for this report.\n",
        contest_steps / 2,
        contest_steps * 2
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_replication_s_numbers_give_the_published_tests() {
        let here = Outcomes {
            later: 89,
            earlier: 2,
            ties: 9,
            same_type: 9,
        };
        let [earlier, mix, decided] = tests(here).map(|t| t.3);
        assert!((earlier - 0.0184).abs() < 1e-4, "{earlier}");
        assert!((mix - 0.0047).abs() < 1e-4, "{mix}");
        assert!((decided - 0.0193).abs() < 1e-4, "{decided}");
        let md = markdown(here, (2_000_000, 500_000), 100_000, 500_000);
        assert!(!md.contains("not the paper's length"));
        assert!(
            md.contains("| 2 of 100 (0.020) | 11 of 100 (0.110) | 0.018 |"),
            "{md}"
        );
        assert!(md.contains("9 of the 9 ties"));
        assert!(md.contains("run 100000 steps"));
    }

    #[test]
    fn the_paper_against_itself_differs_in_nothing() {
        let [a, b, c] = tests(PAPER).map(|t| t.3);
        assert!(a > 0.99 && b > 0.99 && c > 0.99, "{a} {b} {c}");
        let md = markdown(PAPER, (500_000, 125_000), 10, 20);
        assert!(!md.contains(" differs ") && md.contains("not the paper's length"));
    }
}
