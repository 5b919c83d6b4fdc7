//! `vena --frame-log FILE`: one JSON object per frame, appended, so tests and benchmarks can show
//! that no frame was held up (`ui_ms`: the UI thread's time in the frame, the 3D drawing included
//! when it waited for it; `draw_ms`: that drawing, a part of the full picture or a quick one).
//! Also where `vena --frames N` is in its run ([`Benchmark`]; the run itself is benchmark.rs).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

use crate::view3d::OnScreen;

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
    /// `on_screen`: the picture in the view (its triangles, level, and whether it is the full
    /// picture or the stand-in), none before the first; `keys`: the keys pressed in the frame;
    /// `actions`: what was carried out, which `vena_app::replay` can play back.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        frame_ms: f32,
        draw_ms: f32,
        ui_ms: f32,
        on_screen: Option<OnScreen>,
        state: &str,
        keys: &[String],
        actions: &[crate::bindings::Action],
    ) {
        let mut line = serde_json::json!({
            "t": self.start.elapsed().as_secs_f64(),
            "frame_ms": frame_ms,
            "draw_ms": draw_ms,
            "ui_ms": ui_ms,
            "triangles": on_screen.map_or(0, |s| s.triangles),
            "level": on_screen.map(|s| s.level),
            "picture": on_screen.map(|s| if s.full { "full" } else { "quick" }),
            "state": state,
        });
        if !keys.is_empty() {
            line["keys"] = serde_json::json!(keys);
        }
        if !actions.is_empty() {
            line["actions"] = serde_json::to_value(actions).unwrap_or_default();
        }
        let _ = writeln!(self.out, "{line}").and_then(|()| self.out.flush());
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
        log.record(16.0, 5.0, 6.0, None, "idle", &[], &done[..1]);
        log.record(16.0, 5.0, 6.0, None, "idle", &[], &[]);
        log.record(16.0, 5.0, 6.0, None, "idle", &["F3".to_owned()], &done[1..]);
        drop(log);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(recorded_actions(&text).unwrap(), vec![done[..1].to_vec(), done[1..].to_vec()]);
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
