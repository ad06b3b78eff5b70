//! Progress bars for long learning runs and checks (indicatif on stderr), drawn only
//! when stderr is a terminal, so piped or redirected output stays clean. The CLI
//! creates them; library code only takes callbacks.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// A bar of `len` steps labelled `prefix`, or `None` when stderr is not a terminal.
pub fn bar(len: u64, prefix: &str) -> Option<ProgressBar> {
    bar_if(std::io::stderr().is_terminal(), len, prefix)
}

fn bar_if(draw: bool, len: u64, prefix: &str) -> Option<ProgressBar> {
    if !draw {
        return None;
    }
    let pb = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix(prefix.to_string());
    Some(pb)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Off a terminal nothing is created; on one the bar has the requested length.
    #[test]
    fn drawn_only_when_asked() {
        assert!(bar_if(false, 10, "learn").is_none());
        let b = bar_if(true, 10, "learn").expect("bar");
        assert_eq!(b.length(), Some(10));
    }
}
