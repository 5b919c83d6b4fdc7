//! `vena --frame-log FILE`: one JSON object per frame, appended, so tests and benchmarks can show
//! that no frame was held up (`ui_ms`: the UI thread's time in the frame; `draw_ms`: its part that
//! recorded and queued the 3D drawing, which it never waits for; `gpu_ms`: what the part or quick
//! picture the GPU finished just before this frame took there, from being queued to being done),
//! and why one was: what the frame queued (`drew`: quick or full, whole or a part, its triangles, and
//! the look it drew with — stereo mode, clipping, transparency, wireframe), the parts of the frame
//! that took long (`spans`), and the last action before it (`after`), which started the work.
//! Also where `vena --frames N` is in its run ([`Benchmark`]; the run itself is benchmark.rs).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

use crate::view3d::{Drew, OnScreen};

pub struct FrameLog {
    out: BufWriter<File>,
    start: Instant,
}

impl FrameLog {
    pub fn create(path: &Path) -> std::io::Result<FrameLog> {
        let file = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
        Ok(FrameLog { out: BufWriter::new(file), start: Instant::now() })
    }

    /// Writes one frame's line; flushed at once, so a killed viewer leaves every frame it drew.
    pub fn record(&mut self, frame: &Frame<'_>) {
        let on_screen = frame.on_screen;
        let mut line = serde_json::json!({
            "t": self.start.elapsed().as_secs_f64(),
            "frame_ms": frame.frame_ms,
            "draw_ms": frame.draw_ms,
            "ui_ms": frame.ui_ms,
            "triangles": on_screen.map_or(0, |s| s.triangles),
            "level": on_screen.map(|s| s.level),
            "picture": on_screen.map(|s| if s.full { "full" } else { "quick" }),
            "state": frame.state,
        });
        if let Some(ms) = frame.gpu_ms {
            line["gpu_ms"] = serde_json::json!(ms);
        }
        if let Some(drew) = &frame.drew {
            line["drew"] = serde_json::json!({
                "picture": if drew.quick { "quick" } else { "full" },
                "whole": drew.whole,
                "triangles": drew.triangles,
                "stereo": serde_json::to_value(drew.stereo).unwrap_or_default(),
                "clipped": drew.clipped,
                "transparent": drew.transparent,
                "wireframe": drew.wireframe,
            });
        }
        if !frame.spans.is_empty() {
            line["spans"] = frame.spans.iter().map(|&(k, ms)| (k.to_owned(), serde_json::json!(ms))).collect();
        }
        if let Some(after) = frame.after {
            line["after"] = serde_json::to_value(after).unwrap_or_default();
        }
        if !frame.keys.is_empty() {
            line["keys"] = serde_json::json!(frame.keys);
        }
        if !frame.actions.is_empty() {
            line["actions"] = serde_json::to_value(frame.actions).unwrap_or_default();
        }
        let _ = writeln!(self.out, "{line}").and_then(|()| self.out.flush());
    }
}

/// One frame, as the log writes it.
#[derive(Default)]
pub struct Frame<'a> {
    /// Since the frame before.
    pub frame_ms: f32,
    pub draw_ms: f32,
    pub gpu_ms: Option<f32>,
    pub ui_ms: f32,
    /// The picture in the view (its triangles, level, and whether it is the full picture or the
    /// stand-in), none before the first.
    pub on_screen: Option<OnScreen>,
    pub state: &'a str,
    pub drew: Option<Drew>,
    /// The parts of the frame that took [`Spans::SHOWN_MS`] or longer.
    pub spans: &'a [(&'static str, f32)],
    /// The last action carried out before this frame drew (this frame's own, if any).
    pub after: Option<&'a crate::bindings::Action>,
    /// The keys pressed in the frame.
    pub keys: &'a [String],
    /// What was carried out, which `vena_app::replay` can play back.
    pub actions: &'a [crate::bindings::Action],
}

/// The UI thread's time in a frame, by part: each [`Spans::mark`] ends a part.
pub struct Spans {
    last: Instant,
    pub parts: Vec<(&'static str, f32)>,
}

impl Spans {
    /// Parts shorter than this are left out.
    pub const SHOWN_MS: f32 = 3.0;

    pub fn start() -> Spans {
        Spans { last: Instant::now(), parts: Vec::new() }
    }

    /// Ends the part called `name` (less `inner_ms` already counted elsewhere, such as the draw).
    pub fn mark(&mut self, name: &'static str, inner_ms: f32) {
        let now = Instant::now();
        let ms = (now - self.last).as_secs_f32() * 1e3 - inner_ms;
        self.last = now;
        if ms >= Self::SHOWN_MS {
            self.parts.push((name, ms));
        }
    }
}

/// The actions of a frame log (or of a recording cut from one), frame by frame: each line that
/// carried any out gives the list it carried out. Lines without actions are skipped; a line that
/// is not JSON, or an action this viewer does not know, is an error naming the line.
pub fn recorded_actions(log: &str) -> Result<Vec<Vec<crate::bindings::Action>>, String> {
    let mut frames = Vec::new();
    for (k, line) in log.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let value: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("line {}: not a frame log line: {e}", k + 1))?;
        if let Some(actions) = value.get("actions") {
            let actions = serde_json::from_value(actions.clone())
                .map_err(|e| format!("line {}: an action this viewer does not know: {e}", k + 1))?;
            frames.push(actions);
        }
    }
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bindings::Action;

    #[test]
    fn a_log_gives_back_the_actions_it_recorded() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("frames.jsonl");
        let mut log = FrameLog::create(&path).unwrap();
        let done = [Action::ToggleStereo, Action::OpenFile("a b.obj".into()), Action::ColourBy(None)];
        let frame = |keys, actions| Frame { frame_ms: 16.0, state: "idle", keys, actions, ..Frame::default() };
        log.record(&frame(&[], &done[..1]));
        log.record(&frame(&[], &[]));
        log.record(&Frame {
            drew: Some(Drew {
                quick: true,
                whole: false,
                triangles: 20_000,
                stereo: vena_render::StereoMode::RowInterlaced,
                clipped: true,
                transparent: false,
                wireframe: false,
            }),
            spans: &[("actions", 12.5)],
            after: Some(&done[0]),
            ..frame(&["F3".to_owned()], &done[1..])
        });
        drop(log);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(recorded_actions(&text).unwrap(), vec![done[..1].to_vec(), done[1..].to_vec()]);
        // A slow frame says what it drew, with what, what took long and after which action.
        let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
        assert_eq!(last["drew"]["stereo"], "row-interlaced");
        assert_eq!(last["drew"]["clipped"], true);
        assert_eq!(last["drew"]["triangles"], 20_000);
        assert_eq!(last["spans"]["actions"], 12.5);
        assert_eq!(last["after"], "ToggleStereo");
        let e = recorded_actions("{\"actions\": [\"Juggle\"]}").unwrap_err();
        assert!(e.starts_with("line 1: an action this viewer does not know"), "{e}");
    }
}

/// Where `vena --frames N` is (its run is benchmark.rs).
#[derive(Debug, Clone, Copy)]
pub struct Benchmark {
    pub(crate) frames: u32,
    /// 0: the view moving (what turning the model feels like); 1: every picture in full detail.
    pub(crate) phase: u32,
    /// Pictures finished.
    pub(crate) done: u32,
    /// Frames drawn.
    pub(crate) frames_drawn: u32,
    pub(crate) started: Option<Instant>,
    pub(crate) draw_ms: f32,
}

impl Benchmark {
    pub fn new(frames: u32) -> Benchmark {
        Benchmark { frames, phase: 0, done: 0, frames_drawn: 0, started: None, draw_ms: 0.0 }
    }

    /// Whether this frame counts as moving.
    pub fn moving(&self) -> bool {
        self.phase == 0
    }
}
