//! `vena --frame-log FILE`: one JSON object per frame, appended, so tests and benchmarks can show
//! that no frame was held up (`ui_ms`: the UI thread's time in the frame, the 3D draw included
//! when it waited for one; `draw_ms`: that draw).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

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
    pub fn record(&mut self, frame_ms: f32, draw_ms: f32, ui_ms: f32, triangles: usize, level: usize, state: &str) {
        let line = serde_json::json!({
            "t": self.start.elapsed().as_secs_f64(),
            "frame_ms": frame_ms,
            "draw_ms": draw_ms,
            "ui_ms": ui_ms,
            "triangles": triangles,
            "level": level,
            "state": state,
        });
        let _ = writeln!(self.out, "{line}").and_then(|()| self.out.flush());
    }
}
