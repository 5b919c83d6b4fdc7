//! `vena --frame-log FILE`: one JSON object per frame, appended, so tests and benchmarks can show
//! that no frame was held up (`ui_ms`: the UI thread's time in the frame, the 3D drawing included
//! when it waited for it; `draw_ms`: that drawing, a part of the full picture or a quick one).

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
    /// picture or the stand-in), none before the first; `keys`: the keys pressed in the frame.
    pub fn record(
        &mut self,
        frame_ms: f32,
        draw_ms: f32,
        ui_ms: f32,
        on_screen: Option<OnScreen>,
        state: &str,
        keys: &[String],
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
        let _ = writeln!(self.out, "{line}").and_then(|()| self.out.flush());
    }
}
