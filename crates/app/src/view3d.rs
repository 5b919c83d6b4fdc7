//! The 3D view: vena-render draws into an offscreen texture of exactly the view's physical pixel
//! size, which egui shows 1:1 (nearest sampling, pixel-aligned rectangle, no dithering) — the same
//! code path as `vena render`, and no resampling, so row-interlaced stereo can be pixel exact.

use std::sync::Arc;

use egui::{Color32, Pos2, Rect, TextureId};
use vena_render::{GpuContext, OffscreenTarget, RenderOptions, Renderer};

use crate::loader::Model;
use crate::scene::Scene;

/// What was last drawn, to skip drawing an unchanged frame again.
#[derive(Debug, Clone, PartialEq)]
struct Drawn {
    model: usize,
    scene: Scene,
    options: RenderOptions,
}

pub struct View3d {
    pub ctx: GpuContext,
    renderer: Renderer,
    egui_renderer: Arc<egui::mutex::RwLock<eframe::egui_wgpu::Renderer>>,
    target: Option<OffscreenTarget>,
    texture: Option<TextureId>,
    drawn: Option<Drawn>,
    /// Milliseconds the last draw took, waiting for the GPU.
    pub draw_ms: f32,
}

/// A rectangle snapped to whole physical pixels, and its size in pixels.
pub fn pixel_rect(rect: Rect, pixels_per_point: f32) -> (Rect, [u32; 2]) {
    let min = (rect.min.to_vec2() * pixels_per_point).round();
    let max = (rect.max.to_vec2() * pixels_per_point).round();
    let size = [(max.x - min.x).max(1.0) as u32, (max.y - min.y).max(1.0) as u32];
    let snapped = Rect::from_min_size(
        Pos2::new(min.x / pixels_per_point, min.y / pixels_per_point),
        egui::vec2(size[0] as f32 / pixels_per_point, size[1] as f32 / pixels_per_point),
    );
    (snapped, size)
}

impl View3d {
    pub fn new(state: &eframe::egui_wgpu::RenderState) -> View3d {
        let ctx = GpuContext::from_device(state.device.clone(), state.queue.clone(), state.adapter.get_info());
        let renderer = Renderer::new(&ctx);
        View3d {
            ctx,
            renderer,
            egui_renderer: state.renderer.clone(),
            target: None,
            texture: None,
            drawn: None,
            draw_ms: 0.0,
        }
    }

    /// Draws the model (when anything changed) and paints it over `rect`, which must come from
    /// [`pixel_rect`] with `size` pixels.
    pub fn paint(
        &mut self,
        painter: &egui::Painter,
        rect: Rect,
        size: [u32; 2],
        model: &Model,
        scene: &Scene,
        options: &RenderOptions,
    ) {
        let Some(gpu) = &model.gpu else { return };
        let options = RenderOptions { size, ..options.clone() };
        let resized = self.target.as_ref().is_none_or(|t| t.size != size || t.samples != options.sample_count());
        if resized {
            match OffscreenTarget::new(&self.ctx, size, options.sample_count()) {
                Ok(target) => {
                    let mut egui_renderer = self.egui_renderer.write();
                    match self.texture {
                        Some(id) => egui_renderer.update_egui_texture_from_wgpu_texture(
                            &self.ctx.device,
                            &target.display_view,
                            wgpu::FilterMode::Nearest,
                            id,
                        ),
                        None => {
                            self.texture = Some(egui_renderer.register_native_texture(
                                &self.ctx.device,
                                &target.display_view,
                                wgpu::FilterMode::Nearest,
                            ))
                        }
                    }
                    self.target = Some(target);
                    self.drawn = None;
                }
                Err(_) => return,
            }
        }
        let now = Drawn { model: Arc::as_ptr(&model.mesh) as usize, scene: scene.clone(), options: options.clone() };
        if let Some(target) = &self.target
            && self.drawn.as_ref() != Some(&now)
        {
            let start = std::time::Instant::now();
            let aspect = size[0] as f32 / size[1] as f32;
            self.renderer.draw(&self.ctx, target, gpu, scene.model_matrix(), &scene.frame(aspect), &options);
            let _ = self.ctx.device.poll(wgpu::PollType::wait_indefinitely());
            self.draw_ms = start.elapsed().as_secs_f32() * 1e3;
            self.drawn = Some(now);
        }
        if let Some(id) = self.texture {
            let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
            painter.image(id, rect, uv, Color32::WHITE);
        }
    }

    /// Renders the current view again at `size` and reads it back (for saving images).
    pub fn capture(
        &mut self,
        model: &Model,
        scene: &Scene,
        options: &RenderOptions,
        size: [u32; 2],
    ) -> Result<image::RgbaImage, String> {
        let gpu = model.gpu.as_ref().ok_or("the model is not on the GPU")?;
        let options = RenderOptions { size, ..options.clone() };
        let aspect = size[0] as f32 / size[1] as f32;
        self.renderer
            .render_image(&self.ctx, gpu, scene.model_matrix(), &scene.frame(aspect), &options)
            .map_err(|e| e.to_string())
    }
}
