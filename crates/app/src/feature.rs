//! What every feature of the viewer (centrelines, colour by value, groups, clipping, annotations,
//! cases) does the same way: forget what belonged to the old model when a new one opens, report
//! its work in flight to the status bar, and give that work up on Esc or Cancel. The app reaches
//! them through one list ([`crate::app::VenaApp::features_mut`]), so it wires none of them by hand.

/// Work a feature has in flight, as the status bar shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Working {
    /// What is being done, ready to show ("Computing the centrelines…").
    pub what: String,
    /// How far, 0 to 1.
    pub fraction: f32,
    /// Whether the status bar offers Cancel (a write to the case library is not given up).
    pub cancellable: bool,
}

impl Working {
    /// A job's label and (stage, fraction), as [`crate::loader::Job`] reports them.
    pub fn of(label: &str, (stage, fraction): (String, f32), cancellable: bool) -> Working {
        Working { what: format!("{stage}: {label}…"), fraction, cancellable }
    }
}

pub trait Feature {
    /// A new model replaced the old one: forget what belonged to the old one.
    fn model_opened(&mut self) {}

    /// The work in flight, if any.
    fn working(&self) -> Option<Working> {
        None
    }

    /// Gives up the work in flight (or the clicks of an unfinished measurement); whether there
    /// was any.
    fn cancel(&mut self) -> bool {
        false
    }
}
