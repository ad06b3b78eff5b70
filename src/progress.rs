//! Progress of the long stages (det(B,K), the product, the fixpoints and value
//! iterations, the K of a sweep, the runs of a validation, learning) as [`Event`]s
//! sent to a [`Progress`] sink. The library only reports; a shell draws (the CLI's
//! bars (`cli::progress`), only when standard error is a terminal).
//!
//! The sink is scoped to the calling thread, as a default subscriber is: [`with_sink`]
//! installs one for the duration of a call, and without one (the default: tests,
//! bindings, piped output) reporting costs one thread-local read per call and sends
//! nothing. Stages report from their own thread only; a stage that fans out over rayon
//! hands its [`Handle`] (which is `Sync`) to the workers and runs their nested stages
//! [`silenced`], so a sink sees one properly nested sequence of tasks.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// A long stage whose progress is reported; each names what its count counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Building det(B,K) for this K: automaton states explored.
    Determinise {
        /// The counter bound K.
        k: u32,
    },
    /// Building the product S × F: product states explored (reachable product) or
    /// model states laid out (full product).
    Product,
    /// The winning region W (a greatest fixpoint by predecessor counting): states
    /// removed from W.
    Winning,
    /// Interval value iteration for Pr_max: sweeps.
    Reach,
    /// The min risk on W, bottom strongly connected component first: components solved.
    Risk,
    /// A K sweep: values of K analysed.
    Sweep,
    /// A validation: learning runs finished.
    Validate,
    /// Learning (phase 1): episodes.
    Learn,
}

/// What a stage knows besides its count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Detail {
    /// States and transitions found so far (an automaton or a product).
    Size {
        /// States.
        states: u64,
        /// Transitions (successor entries of a product; edges of an automaton).
        transitions: u64,
    },
    /// The widest interval [lower, upper] of the values after a sweep.
    Width(f64),
    /// |W_p^k| of a learner after the episode.
    WpSize(u64),
    /// The counter bound now analysed.
    K(u32),
}

/// One report of a stage. `Start` and `Finish` of one thread nest properly.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// A stage begins; `total` is its count when done, if known in advance.
    Start {
        /// The stage.
        task: Task,
        /// The final count, when known.
        total: Option<u64>,
    },
    /// A stage's count (and detail) so far.
    Advance {
        /// The stage.
        task: Task,
        /// Its count so far.
        done: u64,
        /// What else it knows.
        detail: Option<Detail>,
    },
    /// A stage ends (normally or not).
    Finish {
        /// The stage.
        task: Task,
        /// Its final count.
        done: u64,
        /// What else it knows at the end (e.g. the size of what it built).
        detail: Option<Detail>,
    },
}

/// A receiver of progress events (called from the reporting stage's thread, or from
/// the rayon workers of a stage that fans out).
pub trait Progress: Send + Sync {
    /// Receives one event.
    fn event(&self, event: &Event);
}

/// The sink that receives nothing (what a thread without [`with_sink`] has).
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn event(&self, _: &Event) {}
}

thread_local! {
    static SINK: RefCell<Option<Arc<dyn Progress>>> = const { RefCell::new(None) };
}

/// Restores the previous sink of the thread when dropped (also on a panic).
struct Restore(Option<Arc<dyn Progress>>);

impl Drop for Restore {
    fn drop(&mut self) {
        let previous = self.0.take();
        SINK.with(|s| *s.borrow_mut() = previous);
    }
}

fn scoped<R>(sink: Option<Arc<dyn Progress>>, f: impl FnOnce() -> R) -> R {
    let previous = SINK.with(|s| s.replace(sink));
    let _restore = Restore(previous);
    f()
}

/// Runs `f` with `sink` receiving the progress of the stages it calls on this thread.
pub fn with_sink<R>(sink: Arc<dyn Progress>, f: impl FnOnce() -> R) -> R {
    scoped(Some(sink), f)
}

/// Runs `f` with no sink on this thread (the nested stages of one item of a parallel
/// stage, which reports the items itself).
pub fn silenced<R>(f: impl FnOnce() -> R) -> R {
    scoped(None, f)
}

/// Begins `task` on this thread's sink: the handle reports its advances and, when
/// dropped, its end. Without a sink the handle is inert.
pub fn start(task: Task, total: Option<u64>) -> Handle {
    let sink = SINK.with(|s| s.borrow().clone());
    if let Some(s) = &sink {
        s.event(&Event::Start { task, total });
    }
    Handle {
        sink,
        task,
        done: AtomicU64::new(0),
    }
}

/// A stage in progress (see [`start`]); `Sync`, so the workers of a parallel stage
/// may advance it.
pub struct Handle {
    sink: Option<Arc<dyn Progress>>,
    task: Task,
    done: AtomicU64,
}

impl Handle {
    /// Whether anything receives the reports (to skip computing a costly detail).
    pub fn is_active(&self) -> bool {
        self.sink.is_some()
    }
    /// The count is now `done`.
    pub fn set(&self, done: u64, detail: Option<Detail>) {
        self.done.store(done, Ordering::Relaxed);
        self.send_advance(done, detail);
    }
    /// The count grows by `n` (from any thread).
    pub fn add(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        self.send_advance(done, None);
    }
    fn send_advance(&self, done: u64, detail: Option<Detail>) {
        if let Some(s) = &self.sink {
            s.event(&Event::Advance {
                task: self.task,
                done,
                detail,
            });
        }
    }
    /// Ends the stage with its final count and what it built.
    pub fn finish(mut self, done: u64, detail: Option<Detail>) {
        self.done.store(done, Ordering::Relaxed);
        self.send_finish(detail);
        self.sink = None;
    }
    fn send_finish(&self, detail: Option<Detail>) {
        if let Some(s) = &self.sink {
            s.event(&Event::Finish {
                task: self.task,
                done: self.done.load(Ordering::Relaxed),
                detail,
            });
        }
    }
}

impl Drop for Handle {
    fn drop(&mut self) {
        self.send_finish(None);
    }
}

/// A sink that records every event, for tests of the stages' reports.
#[derive(Debug, Default)]
pub struct Recorder(std::sync::Mutex<Vec<Event>>);

impl Progress for Recorder {
    fn event(&self, event: &Event) {
        if let Ok(mut v) = self.0.lock() {
            v.push(event.clone());
        }
    }
}

impl Recorder {
    /// Runs `f` with a new recorder as this thread's sink; its result and the events.
    pub fn record<R>(f: impl FnOnce() -> R) -> (R, Vec<Event>) {
        let rec = Arc::new(Recorder::default());
        let r = with_sink(rec.clone(), f);
        let events = rec.0.lock().map(|v| v.clone()).unwrap_or_default();
        (r, events)
    }
}

/// The events of `task` among `events` (its starts, advances and finishes).
pub fn of_task(events: &[Event], task: Task) -> Vec<&Event> {
    events
        .iter()
        .filter(|e| match e {
            Event::Start { task: t, .. }
            | Event::Advance { task: t, .. }
            | Event::Finish { task: t, .. } => *t == task,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without a sink nothing is sent; with one, start, advances and the end (by drop
    /// or by `finish`) arrive in order, and the previous sink is back afterwards.
    #[test]
    fn events_reach_the_scoped_sink_only() {
        let h = start(Task::Sweep, Some(2));
        assert!(!h.is_active());
        drop(h);
        let ((), ev) = Recorder::record(|| {
            let h = start(Task::Sweep, Some(2));
            h.set(1, Some(Detail::K(3)));
            h.add(1);
            drop(h);
            let inner = start(Task::Reach, None);
            silenced(|| start(Task::Learn, None).add(5));
            inner.finish(7, Some(Detail::Width(0.5)));
        });
        assert_eq!(
            ev,
            vec![
                Event::Start {
                    task: Task::Sweep,
                    total: Some(2)
                },
                Event::Advance {
                    task: Task::Sweep,
                    done: 1,
                    detail: Some(Detail::K(3))
                },
                Event::Advance {
                    task: Task::Sweep,
                    done: 2,
                    detail: None
                },
                Event::Finish {
                    task: Task::Sweep,
                    done: 2,
                    detail: None
                },
                Event::Start {
                    task: Task::Reach,
                    total: None
                },
                Event::Finish {
                    task: Task::Reach,
                    done: 7,
                    detail: Some(Detail::Width(0.5))
                },
            ]
        );
        assert!(!start(Task::Sweep, None).is_active());
    }

    /// A panic inside the scope restores the previous sink.
    #[test]
    fn a_panic_restores_the_sink() {
        let r = std::panic::catch_unwind(|| {
            with_sink(Arc::new(Silent), || panic!("inside"));
        });
        assert!(r.is_err());
        assert!(!start(Task::Sweep, None).is_active());
    }
}
