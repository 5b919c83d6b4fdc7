//! Long work's two pieces of plumbing, one shape in every crate: [`Progress`] (what stage, how
//! far) and [`Cancel`] (whether to stop). Loading, subdivision, levels of detail, centrelines,
//! volume surfaces and surface distances all take these, so the viewer's jobs and the command
//! line's progress bars wire any of them the same way.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

type Report = dyn Fn(&str, f32) + Send + Sync;

/// Where long work says how far it is: a stage for people ("Reading", "Smoothing") and the
/// fraction of the whole job done, 0 to 1. Called from worker threads; the default reports to
/// no one.
#[derive(Clone, Default)]
pub struct Progress {
    report: Option<Arc<Report>>,
    /// The share of the caller's whole job this work is: its fractions map onto it.
    start: f32,
    share: f32,
}

impl Progress {
    pub fn new(report: impl Fn(&str, f32) + Send + Sync + 'static) -> Progress {
        Progress { report: Some(Arc::new(report)), start: 0.0, share: 1.0 }
    }

    /// Reports to no one.
    pub fn none() -> Progress {
        Progress::default()
    }

    pub fn report(&self, stage: &str, fraction: f32) {
        if let Some(r) = &self.report {
            r(stage, self.start + self.share * fraction.clamp(0.0, 1.0));
        }
    }

    /// This progress for a part of the job that is `share` of it and starts at `start`: the
    /// part's own fractions 0–1 land in `start..start + share`.
    pub fn part(&self, start: f32, share: f32) -> Progress {
        Progress { report: self.report.clone(), start: self.start + self.share * start, share: self.share * share }
    }

    pub fn is_none(&self) -> bool {
        self.report.is_none()
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Progress").field("start", &self.start).field("share", &self.share).finish_non_exhaustive()
    }
}

/// A flag another thread raises to stop long work; cheap to check often. Clones share the flag.
/// The default can never be raised.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Option<Arc<AtomicBool>>);

/// Work stopped because it was cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

impl Cancel {
    /// A flag that can be raised.
    pub fn new() -> Cancel {
        Cancel(Some(Arc::new(AtomicBool::new(false))))
    }

    /// A flag that is never raised.
    pub fn never() -> Cancel {
        Cancel(None)
    }

    pub fn cancel(&self) {
        if let Some(c) = &self.0 {
            c.store(true, Ordering::Relaxed);
        }
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.as_ref().is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// `Err(Cancelled)` once raised, for `?`.
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_cancelled() { Err(Cancelled) } else { Ok(()) }
    }
}

impl From<Arc<AtomicBool>> for Cancel {
    fn from(flag: Arc<AtomicBool>) -> Cancel {
        Cancel(Some(flag))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn parts_map_onto_the_whole_and_cancel_is_shared() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let log = seen.clone();
        let p = Progress::new(move |stage, f| log.lock().unwrap().push((stage.to_owned(), f)));
        p.report("a", 0.5);
        let second = p.part(0.5, 0.5);
        second.report("b", 0.5);
        second.part(0.5, 0.5).report("c", 1.0);
        second.report("d", 7.0);
        let got = seen.lock().unwrap().clone();
        assert_eq!(got, [("a".into(), 0.5), ("b".into(), 0.75), ("c".into(), 1.0), ("d".into(), 1.0)]);
        Progress::none().report("nobody", 0.3);

        let c = Cancel::new();
        let clone = c.clone();
        assert!(c.check().is_ok());
        clone.cancel();
        assert_eq!(c.check(), Err(Cancelled));
        let never = Cancel::never();
        never.cancel();
        assert!(!never.is_cancelled());
    }
}
