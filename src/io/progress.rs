//! The progress bar of long runs: on a terminal only, and only with the `cli` feature (without
//! it, a [`Bar`] draws nothing and the library does not depend on `indicatif`).

/// A progress bar over a number of steps (or runs); hidden when quiet, off a terminal, or built
/// without the `cli` feature.
pub struct Bar {
    #[cfg(feature = "cli")]
    bar: indicatif::ProgressBar,
}

impl Bar {
    pub fn inc(&self, n: u64) {
        #[cfg(feature = "cli")]
        self.bar.inc(n);
        #[cfg(not(feature = "cli"))]
        let _ = n;
    }

    pub fn set_position(&self, n: u64) {
        #[cfg(feature = "cli")]
        self.bar.set_position(n);
        #[cfg(not(feature = "cli"))]
        let _ = n;
    }

    pub fn finish_and_clear(&self) {
        #[cfg(feature = "cli")]
        self.bar.finish_and_clear();
    }
}

/// A bar over `total` showing the count, the rate and the ETA; hidden when `quiet` or when
/// standard error is not a terminal.
#[cfg(feature = "cli")]
pub fn bar(total: u64, quiet: bool) -> Bar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return Bar {
            bar: ProgressBar::hidden(),
        };
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {human_pos}/{human_len} steps  {per_sec}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    Bar { bar }
}

/// Without the `cli` feature: a bar that draws nothing.
#[cfg(not(feature = "cli"))]
pub fn bar(_total: u64, _quiet: bool) -> Bar {
    Bar {}
}
