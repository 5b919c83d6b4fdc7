//! `vena --frames N`: once the model is shown, turn it a little each frame and time the frames,
//! first as the view moves (a large model drawn as its stand-in), then in full detail (turning it
//! each time its full picture is finished, which may take several frames); print both and quit. A model that cannot be shown ends the benchmark with its error (app.rs).

use std::time::Instant;

use crate::app::VenaApp;
use crate::frame_log::Benchmark;

impl VenaApp {
    pub(crate) fn benchmark_step(&mut self, ctx: &egui::Context) {
        let Some(b) = self.benchmark else { return };
        if b.moving() {
            self.moving_until = Some(Instant::now() + std::time::Duration::from_millis(250));
        } else {
            self.moving_until = None;
        }
        let (Some(scene), Some(model)) = (&mut self.state.scene, self.state.models.shown()) else { return };
        ctx.request_repaint();
        let Some(b) = &mut self.benchmark else { return };
        if b.started.is_none() {
            // Frames are timed once the viewer is quiet: the orientation check and the wireframe
            // would share the cores with drawing.
            if self.state.models.busy() {
                return;
            }
            if b.phase == 0 {
                let ms = |d: Option<std::time::Duration>| d.map_or(f32::NAN, |d| d.as_secs_f32() * 1e3);
                let times = self.state.models.times;
                println!(
                    "viewer load: file → first picture {:.0} ms, → whole model on the GPU {:.0} ms, → oriented outward {:.0} ms",
                    ms(times.shown),
                    ms(times.full),
                    ms(times.oriented)
                );
            }
            b.started = Some(Instant::now());
            return;
        }
        b.frames_drawn += 1;
        b.draw_ms += self.frame_draw_ms;
        // At rest, the next turn waits for the full picture of the last one.
        let finished =
            self.view.as_ref().and_then(crate::view3d::View3d::on_screen).is_some_and(|s| s.full && !s.drawing);
        if !b.moving() && !finished {
            return;
        }
        scene.model_rotation = glam::Quat::from_rotation_y(0.01) * scene.model_rotation;
        b.done += 1;
        if b.done < b.frames {
            return;
        }
        let elapsed = b.started.map_or(0.0, |s| s.elapsed().as_secs_f32() * 1e3);
        let per = elapsed / b.done as f32;
        let [w, h] = self.view_size;
        let levels = model.gpu.as_ref().map_or(0, vena_render::GpuMesh::level_count);
        let on_screen = self.view.as_ref().and_then(crate::view3d::View3d::on_screen);
        let resolution = if on_screen.is_some_and(|s| s.scale > 1) { "half" } else { "full" };
        let what = match (b.phase, model.proxy.is_some()) {
            (0, _) if levels > 0 && self.state.settings.render.lod => {
                format!(
                    "moving (its levels of detail, up to 2 px of error, 1 sample, {resolution} resolution, of {levels})"
                )
            }
            (0, true) => {
                format!("moving (stand-in of {} triangles, 1 sample, {resolution} resolution)", model.proxy_triangles)
            }
            (0, false) => "moving".to_owned(),
            _ => {
                let software = self.gpu.as_ref().is_some_and(vena_render::GpuContext::is_software);
                let render = &self.state.settings.render;
                let lod = if levels > 0 && render.lod { ", levels of detail under half a pixel" } else { "" };
                format!(
                    "full detail ({}{lod})",
                    crate::view3d::at_rest_anti_aliasing(render, software).label(render.msaa)
                )
            }
        };
        let frames = if b.moving() {
            String::new()
        } else {
            format!(
                ", {:.1} frames each ({:.1} ms a frame)",
                b.frames_drawn as f32 / b.done as f32,
                elapsed / b.frames_drawn as f32
            )
        };
        println!(
            "viewer frame time, {what}: {per:.1} ms ({:.1} pictures/s; 3D draw {:.1} ms{frames}) over {} pictures, {w}×{h} view, {} triangles",
            1e3 / per,
            b.draw_ms / b.done as f32,
            b.done,
            model.mesh.triangle_count()
        );
        if b.phase == 0 {
            *b = Benchmark { phase: 1, done: 0, frames_drawn: 0, started: None, draw_ms: 0.0, ..*b };
            return;
        }
        self.benchmark = None;
        self.quit = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}
