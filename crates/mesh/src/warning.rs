//! Load warnings: what a reader fixed or skipped, counted per kind so a million bad lines stay one message.

use std::fmt;

/// Where in a file something was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Location {
    #[default]
    None,
    /// 1-based line of a text file.
    Line(u64),
    /// 0-based byte offset, for binary data.
    Byte(u64),
}

impl Location {
    /// The location as a suffix for a file name: `:12` or `: byte 1234`.
    pub fn suffix(&self) -> String {
        match self {
            Location::None => String::new(),
            Location::Line(l) => format!(":{l}"),
            Location::Byte(b) => format!(": byte {b}"),
        }
    }
}

/// One kind of problem, where it first occurred, and how often.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// A stable name for tests and scripts, e.g. `unknown-statement`.
    pub kind: &'static str,
    pub location: Location,
    pub message: String,
    /// How many times it occurred (the message describes the first).
    pub count: u64,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Location::None => {}
            Location::Line(l) => write!(f, "line {l}: ")?,
            Location::Byte(b) => write!(f, "byte {b}: ")?,
        }
        write!(f, "{}", self.message)?;
        if self.count > 1 {
            write!(f, " ({} times)", self.count)?;
        }
        Ok(())
    }
}

/// Collects warnings while reading; positions are byte offsets until the reader turns them into lines.
#[derive(Debug, Default, Clone)]
pub(crate) struct Warnings {
    items: Vec<RawWarning>,
}

#[derive(Debug, Clone)]
struct RawWarning {
    kind: &'static str,
    offset: Option<u64>,
    message: String,
    count: u64,
}

impl Warnings {
    /// Records one occurrence; the message is built only for the first of its kind.
    pub fn add(&mut self, kind: &'static str, offset: Option<u64>, message: impl FnOnce() -> String) {
        self.add_many(kind, offset, 1, message);
    }

    pub fn add_many(&mut self, kind: &'static str, offset: Option<u64>, count: u64, message: impl FnOnce() -> String) {
        if count == 0 {
            return;
        }
        if let Some(w) = self.items.iter_mut().find(|w| w.kind == kind) {
            w.count += count;
        } else {
            self.items.push(RawWarning { kind, offset, message: message(), count });
        }
    }

    /// Appends another chunk's warnings that come later in the file.
    pub fn merge(&mut self, later: Warnings) {
        for w in later.items {
            if let Some(mine) = self.items.iter_mut().find(|m| m.kind == w.kind) {
                mine.count += w.count;
            } else {
                self.items.push(w);
            }
        }
    }

    /// Finishes the list, turning byte offsets into locations with `locate`.
    pub fn finish(self, mut locate: impl FnMut(u64) -> Location) -> Vec<Warning> {
        self.items
            .into_iter()
            .map(|w| Warning {
                kind: w.kind,
                location: w.offset.map_or(Location::None, &mut locate),
                message: w.message,
                count: w.count,
            })
            .collect()
    }
}
