//! The one progress-bar helper every stage uses.
//!
//! The command line decides once whether bars may show (a terminal on stderr, no `--quiet`,
//! no `--json`); stages only ask for a bar of a given length and tick it. A hidden bar costs
//! nothing, so stages never branch on whether anyone is watching.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Hands out progress bars, visible or hidden as decided by the caller.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    visible: bool,
}

impl Progress {
    /// Bars that draw on stderr.
    pub fn visible() -> Progress {
        Progress { visible: true }
    }

    /// Bars that never draw (tests, CI, `--quiet`, `--json`).
    pub fn hidden() -> Progress {
        Progress { visible: false }
    }

    /// Whether bars draw.
    pub fn is_visible(&self) -> bool {
        self.visible
    }

    /// A bar over `len` items, labelled with the stage and what it counts.
    pub fn bar(&self, len: u64, stage: &str, unit: &str) -> ProgressBar {
        let bar = ProgressBar::with_draw_target(Some(len), self.target());
        let template = format!(
            "{{prefix:>10.bold}} [{{bar:32}}] {{pos}}/{{len}} {unit} {{msg}} ({{elapsed}}, eta {{eta}})"
        );
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(stage.to_string());
        bar
    }

    /// A spinner for work of unknown length.
    pub fn spinner(&self, stage: &str, message: &str) -> ProgressBar {
        let bar = ProgressBar::with_draw_target(None, self.target());
        if let Ok(style) =
            ProgressStyle::with_template("{prefix:>10.bold} {spinner} {msg} ({elapsed})")
        {
            bar.set_style(style);
        }
        bar.set_prefix(stage.to_string());
        bar.set_message(message.to_string());
        bar
    }

    fn target(&self) -> ProgressDrawTarget {
        if self.visible {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hidden_bars_still_count() {
        let bar = Progress::hidden().bar(10, "test", "items");
        bar.inc(3);
        assert_eq!(bar.position(), 3);
        assert!(bar.is_hidden());
    }
}
