//! The terminal side of [`crate::progress`]: one indicatif bar per running stage on
//! standard error, nested stages stacked below their parent and cleared when they end.
//! Created only when standard error is a terminal, so piped or redirected output (and
//! JSON on standard output) never holds a byte of it.

use crate::progress::{Detail, Event, Progress, Task};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::{Arc, Mutex};

/// The bars of the stages in progress, innermost last.
pub(crate) struct Bars {
    multi: MultiProgress,
    open: Mutex<Vec<Open>>,
}

/// A stage in progress: its bar, drawn once the stage has run for [`DELAY`] (a
/// det(B,K) or a fixpoint of a few milliseconds draws nothing).
struct Open {
    task: Task,
    bar: ProgressBar,
    shown: bool,
}

/// How long a stage runs before its bar appears.
const DELAY: std::time::Duration = std::time::Duration::from_millis(250);

/// The sink for `main`: bars on standard error when it is a terminal, else none.
pub(crate) fn terminal() -> Option<Arc<dyn Progress>> {
    let bars = Bars::on(
        std::io::stderr().is_terminal(),
        ProgressDrawTarget::stderr(),
    )?;
    Some(Arc::new(bars))
}

impl Bars {
    /// Bars drawn to `target`, or `None` unless `draw`.
    fn on(draw: bool, target: ProgressDrawTarget) -> Option<Bars> {
        draw.then(|| Bars {
            multi: MultiProgress::with_draw_target(target),
            open: Mutex::new(Vec::new()),
        })
    }

    fn start(&self, open: &mut Vec<Open>, task: Task, total: Option<u64>) {
        let template = match total {
            Some(_) => "{prefix:>14} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
            None => "{prefix:>14} {spinner} {pos} {msg} ({elapsed})",
        };
        let bar = ProgressBar::with_draw_target(total, ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(label(task));
        bar.set_message(unit(task));
        open.push(Open {
            task,
            bar,
            shown: false,
        });
    }

    /// Draws the bars of the stages that have run for [`DELAY`], each at its place in
    /// the stack (a parent started first, so it is shown first).
    fn reveal(&self, open: &mut [Open]) {
        let mut at = 0;
        for o in open.iter_mut() {
            if !o.shown && o.bar.elapsed() >= DELAY {
                o.bar = self.multi.insert(at, o.bar.clone());
                o.shown = true;
            }
            at += usize::from(o.shown);
        }
    }
}

impl Progress for Bars {
    fn event(&self, event: &Event) {
        let Ok(mut open) = self.open.lock() else {
            return;
        };
        match *event {
            Event::Start { task, total } => self.start(&mut open, task, total),
            Event::Advance { task, done, detail } => {
                if let Some(o) = open.iter().rev().find(|o| o.task == task) {
                    o.bar.set_position(done);
                    if let Some(d) = detail {
                        o.bar.set_message(format!("{} {}", unit(task), describe(d)));
                    }
                }
            }
            Event::Finish { task, .. } => {
                if let Some(i) = open.iter().rposition(|o| o.task == task) {
                    let o = open.remove(i);
                    o.bar.finish_and_clear();
                    if o.shown {
                        self.multi.remove(&o.bar);
                    }
                }
            }
        }
        self.reveal(&mut open);
    }
}

/// The name of a stage on its bar.
fn label(task: Task) -> String {
    match task {
        Task::Determinise { k } => format!("det(B,K={k})"),
        Task::Product => "product".into(),
        Task::Winning => "W".into(),
        Task::Reach => "Pr_max".into(),
        Task::Risk => "min risk".into(),
        Task::Sweep => "K sweep".into(),
        Task::Validate => "validate".into(),
        Task::Learn => "learn".into(),
    }
}

/// What a stage's count counts.
fn unit(task: Task) -> &'static str {
    match task {
        Task::Determinise { .. } => "states explored",
        Task::Product => "states explored",
        Task::Winning => "states removed",
        Task::Reach => "sweeps",
        Task::Risk => "components",
        Task::Sweep => "K done",
        Task::Validate => "runs",
        Task::Learn => "episodes",
    }
}

/// A stage's detail as its bar shows it.
fn describe(d: Detail) -> String {
    match d {
        Detail::Size {
            states,
            transitions,
        } => format!("({states} found, {transitions} transitions)"),
        Detail::Width(w) => format!("(interval width {w:.2e})"),
        Detail::WpSize(n) => format!("(|W_p^k| {n})"),
        Detail::K(k) => format!("(now K = {k})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Off a terminal nothing is created; on one, a stage's bar opens at its start,
    /// follows its count, is drawn once the stage has run for [`DELAY`], and closes at its
    /// end, nested stages stacked in order.
    #[test]
    fn bars_follow_the_stages() {
        assert!(Bars::on(false, ProgressDrawTarget::hidden()).is_none());
        let bars = Bars::on(true, ProgressDrawTarget::hidden()).expect("bars");
        let open = |b: &Bars| -> Vec<(Task, Option<u64>, u64)> {
            let v = b.open.lock().unwrap();
            v.iter()
                .map(|o| (o.task, o.bar.length(), o.bar.position()))
                .collect()
        };
        bars.event(&Event::Start {
            task: Task::Sweep,
            total: Some(3),
        });
        bars.event(&Event::Start {
            task: Task::Product,
            total: None,
        });
        bars.event(&Event::Advance {
            task: Task::Sweep,
            done: 2,
            detail: Some(Detail::K(4)),
        });
        assert_eq!(
            open(&bars),
            vec![(Task::Sweep, Some(3), 2), (Task::Product, None, 0)]
        );
        let shown =
            |b: &Bars| -> Vec<bool> { b.open.lock().unwrap().iter().map(|o| o.shown).collect() };
        assert_eq!(
            shown(&bars),
            vec![false, false],
            "drawn only after {DELAY:?}"
        );
        std::thread::sleep(DELAY);
        bars.event(&Event::Advance {
            task: Task::Product,
            done: 5,
            detail: None,
        });
        assert_eq!(shown(&bars), vec![true, true]);
        bars.event(&Event::Finish {
            task: Task::Product,
            done: 10,
            detail: None,
        });
        assert_eq!(open(&bars), vec![(Task::Sweep, Some(3), 2)]);
        bars.event(&Event::Finish {
            task: Task::Sweep,
            done: 3,
            detail: None,
        });
        assert!(open(&bars).is_empty());
    }
}
