//! The 3D view: vena-render draws into an offscreen texture of exactly the view's physical pixel
//! size — the same code path as `vena render` — and a paint callback copies it into the window
//! texel for texel (a blit with no filtering or colour conversion, at a pixel-aligned place), so
//! row-interlaced stereo is pixel exact and the copy costs as little as possible.

use std::sync::Arc;

use vena_render::GpuMesh;

use eframe::egui_wgpu;
use egui::{Pos2, Rect};
use vena_render::{Blit, GpuContext, OffscreenTarget, RenderOptions, Renderer};

use crate::loader::Model;
use crate::scene::Scene;

/// What was last drawn, to skip drawing an unchanged frame again.
#[derive(Debug, Clone, PartialEq)]
struct Drawn {
    /// The model's generation (unique per model made).
    model: u64,
    scene: Scene,
    options: RenderOptions,
    moving: bool,
}

/// An offscreen picture and the blit's binding of it.
struct Slot {
    target: OffscreenTarget,
    source: wgpu::BindGroup,
}

pub struct View3d {
    pub ctx: GpuContext,
    renderer: Renderer,
    blit: Arc<Blit>,
    /// Whether the window's format encodes sRGB (then the blit reads the sRGB view).
    srgb_window: bool,
    /// Pictures drawn while the view moves (one sample per pixel) and at rest (the chosen MSAA).
    moving_slot: Option<Slot>,
    still_slot: Option<Slot>,
    drawn: Option<Drawn>,
    /// Milliseconds the last draw took, waiting for the GPU.
    pub draw_ms: f32,
    /// Whether the last picture was the moving one (coarse model, no MSAA).
    pub drew_moving: bool,
    /// Why the last picture could not be drawn, if it could not.
    pub error: Option<String>,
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
    pub fn new(state: &egui_wgpu::RenderState) -> View3d {
        let ctx = GpuContext::from_device(state.device.clone(), state.queue.clone(), &state.adapter);
        let renderer = Renderer::new(&ctx);
        let blit = Arc::new(Blit::new(&ctx, state.target_format));
        View3d {
            ctx,
            renderer,
            blit,
            srgb_window: state.target_format.is_srgb(),
            moving_slot: None,
            still_slot: None,
            drawn: None,
            draw_ms: 0.0,
            drew_moving: false,
            error: None,
        }
    }

    fn slot(&mut self, moving: bool, size: [u32; 2], samples: u32) -> Result<(), String> {
        let current = if moving { &self.moving_slot } else { &self.still_slot };
        if current.as_ref().is_none_or(|s| s.target.size != size || s.target.samples != samples) {
            let target = OffscreenTarget::new(&self.ctx, size, samples).map_err(|e| e.to_string())?;
            let view = if self.srgb_window { &target.resolved_view } else { &target.display_view };
            let source = self.blit.bind(&self.ctx, view);
            let slot = Some(Slot { target, source });
            if moving {
                self.moving_slot = slot;
            } else {
                self.still_slot = slot;
            }
            self.drawn = None;
        }
        Ok(())
    }

    /// Draws the model (when anything changed) and paints it over `rect`, which must come from
    /// [`pixel_rect`] with `size` pixels. While `moving`, a large model is drawn as its coarse
    /// stand-in without MSAA (and without the wireframe, which is the full model's), so the view
    /// follows the hand; at rest, in full. Returns the draw's milliseconds (0: not drawn again).
    #[allow(clippy::too_many_arguments)]
    pub fn paint(
        &mut self,
        painter: &egui::Painter,
        rect: Rect,
        size: [u32; 2],
        model: &Model,
        scene: &Scene,
        options: &RenderOptions,
        moving: bool,
    ) -> f32 {
        let Some(full) = &model.gpu else { return 0.0 };
        let stand_in = if moving { model.proxy.as_ref() } else { None };
        let gpu = stand_in.unwrap_or(full);
        let samples = if moving { 1 } else { options.sample_count() };
        // Large views move at half resolution: a quarter of the pixels to shade. Never in stereo,
        // whose rows and columns must reach the screen exactly (they draw a cheaper preview).
        let big = model.proxy.is_some() || u64::from(size[0]) * u64::from(size[1]) > 1_000_000;
        let scale = if moving && big && !options.stereo.mode.is_stereo() { 2 } else { 1 };
        let drawn_size = [size[0].div_ceil(scale), size[1].div_ceil(scale)];
        // The wireframe is drawn once its edges are made (a worker makes them; the status bar
        // shows it), and never over the stand-in.
        let wireframe = options.wireframe && stand_in.is_none() && gpu.has_wireframe();
        let mut options = RenderOptions { size: drawn_size, msaa: samples, wireframe, ..options.clone() };
        // In stereo, moving draws each interlaced eye at half resolution across its rows instead.
        options.stereo.preview = moving && big;
        // A composed stereo picture is written single-sampled; the eyes have their own targets.
        let slot_samples = if options.stereo.mode.composites() { 1 } else { samples };
        if let Err(e) = self.slot(moving, drawn_size, slot_samples) {
            self.error = Some(e);
            return 0.0;
        }
        let slot = if moving { self.moving_slot.as_ref() } else { self.still_slot.as_ref() };
        let Some(slot) = slot else { return 0.0 };
        let now = Drawn { model: model.generation, scene: scene.clone(), options: options.clone(), moving };
        let mut draw_ms = 0.0;
        if self.drawn.as_ref() != Some(&now) {
            let start = std::time::Instant::now();
            // The scene's camera is for the view's own aspect, which the half-size picture keeps
            // (and for each eye's, in stereo).
            let aspect = options.stereo.mode.eye_aspect(size);
            let eyes = options.stereo.eye_frames(&scene.camera, scene.radius, aspect);
            if let Err(e) =
                self.renderer.draw_stereo(&self.ctx, &slot.target, gpu, scene.model_matrix(), &eyes, &options)
            {
                self.error = Some(e.to_string());
                return 0.0;
            }
            let _ = self.ctx.device.poll(wgpu::PollType::wait_indefinitely());
            self.draw_ms = start.elapsed().as_secs_f32() * 1e3;
            draw_ms = self.draw_ms;
            self.drawn = Some(now);
            self.drew_moving = moving;
        }
        let ppp = painter.pixels_per_point();
        let origin = [(rect.min.x * ppp).round() as u32, (rect.min.y * ppp).round() as u32];
        let callback = ViewCallback { blit: self.blit.clone(), source: slot.source.clone(), origin, scale };
        painter.add(egui_wgpu::Callback::new_paint_callback(rect, callback));
        draw_ms
    }

    /// Renders the current view again at `size` and reads it back (for saving images).
    pub fn capture(
        &mut self,
        model: &Model,
        scene: &Scene,
        options: &RenderOptions,
        size: [u32; 2],
    ) -> Result<image::RgbaImage, String> {
        let gpu: &GpuMesh = model.gpu.as_ref().ok_or("the model is not on the GPU")?;
        if options.wireframe && !gpu.has_wireframe() {
            return Err("the wireframe is still being made; save again in a moment".to_owned());
        }
        let options = RenderOptions { size, ..options.clone() };
        let eyes = options.stereo.eye_frames(&scene.camera, scene.radius, options.stereo.mode.eye_aspect(size));
        self.renderer
            .render_stereo_image(&self.ctx, gpu, scene.model_matrix(), &eyes, &options)
            .map_err(|e| e.to_string())
    }
}

/// Copies the view's picture into egui's render pass.
struct ViewCallback {
    blit: Arc<Blit>,
    source: wgpu::BindGroup,
    origin: [u32; 2],
    scale: u32,
}

impl egui_wgpu::CallbackTrait for ViewCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        _resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        self.blit.set_origin(queue, self.origin, self.scale);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        _resources: &egui_wgpu::CallbackResources,
    ) {
        self.blit.draw(pass, &self.source);
    }
}
