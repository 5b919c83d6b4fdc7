//! The 3D view: vena-render draws into an offscreen texture of exactly the view's physical pixel
//! size — the same code path as `vena render` — and a paint callback copies it into the window
//! texel for texel (a blit with no filtering or colour conversion, at a pixel-aligned place), so
//! row-interlaced stereo is pixel exact and the copy costs as little as possible.
//!
//! No frame waits long for the 3D draw: every picture — moving or at rest, mono or stereo, clipped,
//! transparent or with the wireframe — is drawn in parts of about [`PART_MS`] a frame into a
//! target that is not on screen, while the last finished picture stays there (only a full picture
//! measured quick, or a quick one whose like was, is drawn whole). A moving picture begun is
//! finished before the next is begun, so the view follows the hand at the pace the pictures can be
//! drawn while the window answers at once. When the model or the camera changed, a quick picture
//! (the coarse stand-in of a large model) comes first. The picture on screen changes only when a new one is finished.
//!
//! On a hardware GPU the UI thread queues a part and goes on; `gpu_watch` says when the
//! GPU has done it, and the next frame queues the next part or shows the picture. On a software
//! rasteriser each frame waits for its part (`View3d::step` says why).
//!
//! On a software rasteriser the picture at rest is smoothed over frames: it is drawn again
//! [`vena_render::accumulate::SAMPLES`] times with its pixels moved by fractions of a pixel, each
//! time costing about a moving picture, and the mean is shown as it grows (supersampling, where
//! FXAA or MSAA in one frame would cost that frame 1.3–3× a moving one).

use std::sync::Arc;

use eframe::egui_wgpu;
use egui::{Pos2, Rect};
use vena_render::accumulate::SAMPLES;
use vena_render::{
    Accumulation, AntiAliasing, Blit, DrawProgress, GpuContext, GpuMesh, OffscreenTarget, PartBudget, PartDrawn,
    RenderOptions, Renderer,
};

use crate::gpu_watch::{GpuWatch, Watched};
use crate::model::Model;
use crate::scene::Scene;

/// About how long one frame's part of a full picture may take to draw.
pub const PART_MS: f64 = 12.0;
/// What a pass over every pixel costs at first, in milliseconds a pixel: measured on lavapipe,
/// about 8 ms at 1280×760 (then as measured, [`Costs::measured`]).
const PASS_MS_PER_PIXEL: f64 = 8.0 / (1280.0 * 760.0);
/// A full picture whose whole draw took at most this long is drawn whole, in one frame: with the
/// rest of a frame (a millisecond or two) and a picture that costs 1.5× its like at times (the
/// machine is busy, the view came closer), well within 50 ms.
const WHOLE_MS: f64 = 30.0;
/// What a picture at rest costs over its moving picture, drawn whole: a finer level, and
/// anti-aliasing (measured on lavapipe at 1280×720, a frame of the 940 k and 3.8 M bunnies: one of
/// the jittered pictures 0.8–1.4×; with FXAA, 1.3–1.4× in mono, 1.7× in row-interlaced stereo).
const AT_REST_OVER_MOVING: f64 = 1.4;
/// Views of more pixels than this move at half resolution.
const MOVING_FULL_PIXELS: u64 = 1_500_000;
/// A moving picture of a large model expected to draw in at most this long is drawn at full
/// resolution; a slower one at half resolution.
const MOVING_FULL_MS: f64 = 40.0;

/// What parts of pictures cost, as measured.
#[derive(Debug, Clone, Copy)]
struct Costs {
    /// Triangles drawn per millisecond in parts of full pictures and of quick ones. Unmeasured,
    /// one kind goes by the other's.
    rate: [Option<f64>; 2],
    /// The last few parts' rates of each kind.
    recent: [Recent; 2],
    /// What a pass over every pixel of a target costs, in milliseconds a pixel: with the rate, how
    /// a part weighs its passes against its triangles.
    pass_ms_per_pixel: f64,
    recent_pass: Recent,
}

/// The last [`Recent::N`] measures of something.
#[derive(Debug, Clone, Copy, Default)]
struct Recent {
    values: [Option<f64>; Recent::N],
    next: usize,
}

impl Recent {
    const N: usize = 4;

    fn push(&mut self, value: f64) {
        self.values[self.next] = Some(value);
        self.next = (self.next + 1) % Self::N;
    }

    fn max(&self) -> Option<f64> {
        self.values.iter().flatten().copied().reduce(f64::max)
    }

    fn min(&self) -> Option<f64> {
        self.values.iter().flatten().copied().reduce(f64::min)
    }
}

impl Default for Costs {
    fn default() -> Costs {
        Costs {
            rate: [None; 2],
            recent: [Recent::default(); 2],
            pass_ms_per_pixel: PASS_MS_PER_PIXEL,
            recent_pass: Recent::default(),
        }
    }
}

impl Costs {
    /// What the next part of a quick picture (`true`) or of a full one may draw: about
    /// [`PART_MS`] of triangles and passes, as measured.
    fn part_budget(&self, quick: bool) -> PartBudget {
        let rate = self.rate(quick);
        PartBudget {
            triangles: ((rate * PART_MS) as u64).max(1),
            pass_triangles_per_pixel: self.pass_ms_per_pixel * rate,
        }
    }

    /// Learns from a part that took `ms`: what its passes cost (from a part whose triangles
    /// should have taken little of its time, or one that took less than its passes were thought
    /// to cost), and its triangles the rest. Parts of the same size cost from one to ten times as
    /// much, as they fall on or off the screen or face away, and a triangle that covers the view
    /// costs a thousand small ones: slow down at once (at most by half a part, so that a part
    /// the passes took is not blamed on its few triangles), speed up by at most a fifth a part.
    ///
    /// `noisy`: the part was not timed alone but from being queued to its end being seen, while
    /// the window's frames (their presenting, which no submission tracks, included) share the
    /// GPU and the driver holds up the polls, so a measure is at times many times what the part
    /// cost. Then each goes by the quickest of the last few parts, so that one slow measure does
    /// not make the next parts tiny: slowing down takes a few slow parts in a row.
    fn measured(&mut self, quick: bool, drawn: PartDrawn, ms: f64, noisy: bool) {
        let slow_fast = |old: f64, new: f64, faster: bool| {
            if faster { new.min(1.2 * old) } else { new }
        };
        let rate = self.rate(quick);
        let px = drawn.pass_pixels as f64;
        let triangles_ms = drawn.triangles as f64 / rate;
        let mut pass_ms = px * self.pass_ms_per_pixel;
        if px > 0.0 && ms > 1.0 && (triangles_ms < 0.2 * ms || ms < pass_ms) {
            let mut k = (ms - triangles_ms.min(0.2 * ms)) / px;
            if noisy {
                self.recent_pass.push(k);
                k = self.recent_pass.min().unwrap_or(k);
            }
            self.pass_ms_per_pixel = slow_fast(self.pass_ms_per_pixel, k, k < self.pass_ms_per_pixel);
            pass_ms = px * self.pass_ms_per_pixel;
        }
        if drawn.triangles > 0 {
            let left = ms - pass_ms;
            let kind = usize::from(quick);
            let mut measured = if left > 1.0 { drawn.triangles as f64 / left } else { f64::INFINITY };
            if noisy {
                if measured.is_finite() {
                    self.recent[kind].push(measured);
                }
                measured = self.recent[kind].max().unwrap_or(measured).max(measured);
            }
            self.rate[kind] = Some(slow_fast(rate, measured.max(0.5 * rate), measured > rate));
        }
    }

    /// Triangles a millisecond in parts of quick pictures (`true`) or of full ones: as measured
    /// for that kind, else for the other, else a slow start.
    fn rate(&self, quick: bool) -> f64 {
        let [full, moving] = self.rate;
        let (own, other) = if quick { (moving, full) } else { (full, moving) };
        own.or(other).unwrap_or(3_000.0)
    }
}

/// What a picture shows, to tell whether it must be drawn again.
#[derive(Debug, Clone, PartialEq)]
struct Drawn {
    /// The model's generation (unique per model made).
    model: u64,
    scene: Scene,
    /// As drawn: the picture's size, samples and wireframe included.
    options: RenderOptions,
    /// The quick picture: the stand-in (if the model has one), one sample, maybe half size.
    preview: bool,
    /// The view's size in pixels (the picture may be half of it).
    view_size: [u32; 2],
}

/// What moving pictures of one model at one view size cost, in milliseconds.
#[derive(Debug, Clone, Copy, Default)]
struct MovingCost {
    model: u64,
    size: [u32; 2],
    /// The last one at half resolution.
    half: Option<f64>,
    /// The last one at full resolution, and the last at half before it.
    full: Option<(f64, Option<f64>)>,
}

impl MovingCost {
    /// What a full-resolution picture would cost now: the last one's cost, scaled as the
    /// half-resolution pictures' cost changed since (they follow the view as it turns and comes
    /// closer); before any, 2.5 times a half-resolution one (four times the pixels, but part
    /// of a picture's cost is its triangles; measured on lavapipe: 1.6–2×).
    fn full_expected(&self) -> Option<f64> {
        match (self.full, self.half) {
            (Some((full, Some(then))), Some(now)) if then > 0.0 => Some(full * now / then),
            (Some((full, _)), _) => Some(full),
            (None, Some(half)) => Some(2.5 * half),
            (None, None) => None,
        }
    }
}

/// How the view at rest is smoothed with `options` on an adapter that is (or is not) a software
/// rasteriser: automatic means jittered pictures averaged there, as one frame of FXAA or MSAA would
/// cost 1.3–3× a moving frame.
pub fn at_rest_anti_aliasing(options: &RenderOptions, software: bool) -> AntiAliasing {
    match options.aa {
        AntiAliasing::Auto if software => AntiAliasing::Accumulate,
        _ => options.anti_aliasing(software),
    }
}

/// How to draw a picture of the current state.
struct Plan {
    drawn: Drawn,
    /// The picture is the mean of [`SAMPLES`] jittered pictures, drawn one after the other.
    accumulate: bool,
    stand_in: bool,
    /// 2: drawn at half size and doubled by the blit.
    scale: u32,
    /// The target's samples (a composed stereo picture is written single-sampled).
    samples: u32,
}

/// A picture in a slot.
#[derive(Debug, Clone)]
struct Picture {
    slot: usize,
    drawn: Drawn,
    /// The pictures in its mean, and how many it will have when finished (1 and 1 unless it
    /// accumulates).
    samples: u32,
    wanted: u32,
    scale: u32,
    triangles: usize,
    level: u32,
}

/// A full picture being drawn in parts.
struct Build {
    picture: Picture,
    /// Which of the mean's pictures it is (its jitter), from 0.
    sample: u32,
    progress: DrawProgress,
    /// Milliseconds spent drawing it so far.
    spent: f64,
    /// It draws the model's stand-in.
    stand_in: bool,
    /// It is drawn all in one frame.
    whole: bool,
    look: Look,
    /// Which picture it is, to tell the GPU's finished work for it from a given-up one's.
    id: u64,
    /// Parts queued so far.
    parts: u32,
    /// Finished, but its place in the mean is still to be added (when the frame waits for the
    /// GPU: in a frame of its own when the last part took a frame's time).
    add_pending: bool,
}

impl Build {
    /// What a frame that drew `triangles` of it drew, for the frame log.
    fn drew(&self, whole: bool, triangles: u64) -> Drew {
        let o = &self.picture.drawn.options;
        Drew {
            quick: self.picture.drawn.preview,
            whole,
            triangles,
            stereo: o.stereo.mode,
            clipped: self.look.clipped,
            transparent: self.look.transparent,
            wireframe: o.wireframe,
        }
    }
}

/// What the view queued last, on the GPU until `watched` says it is finished.
struct InFlight {
    /// Not when the frame waits for it.
    watched: Option<Watched>,
    /// The [`Build`] it is for.
    build: u64,
    /// A part of the picture (or all of it) with, after its last part, its place in the mean.
    drawn: PartDrawn,
}

/// What a picture's cost depends on besides its camera and triangles: pictures of one look cost
/// alike (a stereo picture draws two eyes and composes them, a clipped one fills the cut, a
/// transparent one draws its layers, and each costs more than a picture of the same triangles
/// without).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Look {
    model: u64,
    size: [u32; 2],
    samples: u32,
    stereo: vena_render::StereoMode,
    wireframe: bool,
    clipped: bool,
    transparent: bool,
}

impl Look {
    fn of(d: &Drawn, samples: u32) -> Look {
        let o = &d.options;
        Look {
            model: d.model,
            size: o.size,
            samples,
            stereo: o.stereo.mode,
            wireframe: o.wireframe,
            clipped: o.clip.is_some(),
            transparent: o.opacity < 1.0 || o.groups.iter().any(|g| g.visible && g.opacity < 1.0),
        }
    }
}

/// What a frame drew, for the frame log: enough to tell why a slow one was slow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drew {
    /// A quick (moving) picture, or a part of the full one.
    pub quick: bool,
    /// The whole picture in this frame, not a part of it.
    pub whole: bool,
    /// Triangles and wireframe lines drawn in this frame.
    pub triangles: u64,
    pub stereo: vena_render::StereoMode,
    pub clipped: bool,
    pub transparent: bool,
    pub wireframe: bool,
}

/// An offscreen picture and the blit's binding of it.
struct Slot {
    target: OffscreenTarget,
    source: wgpu::BindGroup,
}

/// The first of the two slots that quick pictures (moving, and the stand-in shown while a full one
/// is drawn) alternate between, so that one is on screen while the next is drawn; the full
/// pictures alternate between the two from [`FULL`].
const QUICK: usize = 0;
const FULL: usize = 2;

pub struct View3d {
    pub ctx: GpuContext,
    /// Made with its pipelines in a worker (compiling shaders takes a while on a software
    /// rasteriser), which sends it here.
    renderer: Option<Renderer>,
    making_renderer: Option<std::sync::mpsc::Receiver<Renderer>>,
    /// That worker, joined when the view goes: a process that exits while a thread is inside the
    /// graphics driver can crash in the driver's teardown.
    renderer_worker: Option<std::thread::JoinHandle<()>>,
    blit: Arc<Blit>,
    /// Whether the window's format encodes sRGB (then the blit reads the sRGB view).
    srgb_window: bool,
    slots: [Option<Slot>; 4],
    /// The picture on screen.
    shown: Option<Picture>,
    build: Option<Build>,
    /// The running mean of the picture at rest, when it accumulates.
    accumulation: Option<Accumulation>,
    /// The model's full buffers are still on their way (its stand-in shows meanwhile).
    waiting: bool,
    /// What parts cost: how large the next may be.
    costs: Costs,
    /// What this frame drew, if anything.
    pub drew: Option<Drew>,
    /// Whether the view moved in the last frame drawn.
    moving: bool,
    /// The last full picture finished: which model, how many triangles, and the milliseconds its
    /// parts took in all (pixels and anti-aliasing included, which the rate leaves out).
    last_full: Option<(Look, usize, f64)>,
    /// The same for the last full picture drawn whole in one frame (drawn in parts, a picture
    /// costs more: every part loads and stores the whole target).
    last_whole: Option<(Look, usize, f64)>,
    moving_cost: Option<MovingCost>,
    /// The last quick picture drawn at full resolution: model, triangles, milliseconds.
    last_moving: Option<(Look, usize, f64)>,
    /// Tells when what the view queued is finished.
    watch: GpuWatch,
    /// Parts are waited for in the frame that draws them (see [`View3d::step`]).
    waits: bool,
    in_flight: Option<InFlight>,
    /// Pictures begun, to number them.
    builds: u64,
    /// Pictures finished and shown.
    pictures: u64,
    /// Milliseconds the GPU took for the last part it finished (or quick picture): timed alone
    /// when the frame waits for it, else from when the work queued before it was done to when
    /// it was seen done; set in the frame that learnt it, taken by the frame log.
    pub gpu_ms: Option<f32>,
    /// The same, kept for the status bar.
    pub draw_ms: f32,
    /// Why the last picture could not be drawn, if it could not.
    pub error: Option<String>,
}

/// What is on screen, for the status bar and the frame log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OnScreen {
    pub triangles: usize,
    pub level: u32,
    /// The full picture (not the stand-in or a quick one).
    pub full: bool,
    /// A full picture is being drawn in parts, or waits for the model's buffers.
    pub drawing: bool,
    /// 2: drawn at half resolution (a moving picture of a large view).
    pub scale: u32,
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

/// The error, in pixels of the view, that a moving model's level of detail may show.
const MOVING_PIXELS: f32 = 2.0;

/// The triangles a picture of `gpu` draws: the model's, or its level of detail's at that camera
/// (the renderer's own choice).
fn drawn_triangles(gpu: &GpuMesh, d: &Drawn) -> u32 {
    let aspect = d.options.stereo.mode.eye_aspect(d.view_size);
    let eyes = d.options.stereo.eye_frames(&d.scene.camera, d.scene.radius, aspect);
    gpu.triangles_at(vena_render::picture_level(gpu, d.scene.model_matrix(), &eyes, &d.options, d.options.size))
}

/// The picture of `model` to draw: quick (`preview`) or in full.
/// `software`: whether the adapter is a software rasteriser (what automatic anti-aliasing means).
/// `half`: whether a quick picture of a large view is drawn at half resolution.
fn plan(
    model: &Model,
    scene: &Scene,
    options: &RenderOptions,
    size: [u32; 2],
    preview: bool,
    software: bool,
    half: bool,
) -> Plan {
    // Once a model has levels of detail, it moves as its own coarser levels (up to MOVING_PIXELS
    // of error), so moving never turns it into a different-looking model; until then, and
    // under the wireframe, as its clustered stand-in.
    let by_levels = options.lod && !options.wireframe && model.gpu.as_ref().is_some_and(|g| g.level_count() > 0);
    let stand_in = model.proxy.is_some() && ((preview && !by_levels) || model.gpu.is_none());
    // The quick picture is not smoothed: it is replaced as soon as the view rests.
    let aa = if preview { AntiAliasing::Off } else { at_rest_anti_aliasing(options, software) };
    // Large views move at full resolution while that is quick enough (the picture does not
    // blur as the hand moves it), else at half: a quarter of the pixels to shade. Never in
    // stereo, whose rows and columns must reach the screen exactly (they draw a cheaper preview).
    let big = is_big(model, size);
    let scale = if preview && big && half && !options.stereo.mode.is_stereo() { 2 } else { 1 };
    let drawn_size = [size[0].div_ceil(scale), size[1].div_ceil(scale)];
    // The wireframe is drawn once its edges are made (a worker makes them; the status bar shows
    // it), and never over the stand-in.
    let wireframe = options.wireframe && !stand_in && model.gpu.as_ref().is_some_and(GpuMesh::has_wireframe);
    let mut options = RenderOptions { size: drawn_size, aa, wireframe, ..options.clone() };
    if preview {
        options.lod_pixels = MOVING_PIXELS / scale as f32;
    }
    let samples = options.sample_count(software);
    // In stereo, the quick picture draws each interlaced eye at half resolution across its rows.
    options.stereo.preview = preview && big;
    let samples = if options.stereo.mode.composites() { 1 } else { samples };
    let accumulate = aa == AntiAliasing::Accumulate;
    Plan {
        drawn: Drawn { model: model.generation, scene: scene.clone(), options, preview, view_size: size },
        accumulate,
        stand_in,
        scale,
        samples,
    }
}

/// Views whose moving pictures may need fewer pixels: a large model's, or a large view's.
fn is_big(model: &Model, size: [u32; 2]) -> bool {
    model.proxy.is_some() || pixels(size) > 1_000_000
}

fn pixels(size: [u32; 2]) -> u64 {
    u64::from(size[0]) * u64::from(size[1])
}

/// See [`View3d::moving_half`]: `cost` is what moving pictures have cost, for `model` at `size`.
fn half_while_moving(cost: Option<MovingCost>, model: u64, size: [u32; 2]) -> bool {
    let expected = cost.filter(|c| c.model == model && c.size == size).and_then(|c| c.full_expected());
    pixels(size) > MOVING_FULL_PIXELS || expected.is_none_or(|ms| ms > MOVING_FULL_MS)
}

impl View3d {
    /// `size`: the view's likely size in pixels, to prepare the renderer for (in a worker).
    pub fn new(state: &egui_wgpu::RenderState, size: [u32; 2], egui_ctx: &egui::Context) -> View3d {
        let ctx = GpuContext::from_device(state.device.clone(), state.queue.clone(), &state.adapter).log_errors_only();
        let (send, making_renderer) = std::sync::mpsc::channel();
        let worker_ctx = ctx.clone();
        let renderer_worker = std::thread::Builder::new().name("vena pipelines".to_owned()).spawn(move || {
            let mut renderer = Renderer::new(&worker_ctx);
            // The moving pictures' single sample, and every MSAA count the settings may ask for.
            for &samples in &worker_ctx.sample_counts {
                if let Err(e) = renderer.warm_up(&worker_ctx, samples, size) {
                    eprintln!("vena: could not prepare the {samples}-sample pipelines: {e}");
                }
            }
            let _ = send.send(renderer);
        });
        let blit = Arc::new(Blit::new(&ctx, state.target_format));
        let waits = ctx.is_software() && std::env::var_os("VENA_ASYNC_DRAW").is_none();
        View3d {
            ctx,
            renderer: None,
            making_renderer: Some(making_renderer),
            renderer_worker: renderer_worker.ok(),
            blit,
            srgb_window: state.target_format.is_srgb(),
            slots: [None, None, None, None],
            shown: None,
            build: None,
            accumulation: None,
            waiting: false,
            costs: Costs::default(),
            drew: None,
            moving: false,
            last_full: None,
            last_whole: None,
            moving_cost: None,
            last_moving: None,
            watch: GpuWatch::new(state.device.clone(), egui_ctx.clone()),
            waits,
            in_flight: None,
            builds: 0,
            pictures: 0,
            gpu_ms: None,
            draw_ms: 0.0,
            error: None,
        }
    }

    /// Makes slot `i` fit a picture of `size` and `samples`.
    fn slot(&mut self, i: usize, size: [u32; 2], samples: u32) -> Result<(), String> {
        if self.slots[i].as_ref().is_none_or(|s| s.target.size != size || s.target.samples != samples) {
            let target = OffscreenTarget::new(&self.ctx, size, samples).map_err(|e| e.to_string())?;
            let view = if self.srgb_window { &target.resolved_view } else { &target.display_view };
            let source = self.blit.bind(&self.ctx, view);
            self.slots[i] = Some(Slot { target, source });
        }
        Ok(())
    }

    /// What is on screen now.
    pub fn on_screen(&self) -> Option<OnScreen> {
        self.shown.as_ref().map(|p| OnScreen {
            triangles: p.triangles,
            level: p.level,
            full: !p.drawn.preview,
            drawing: self.build.is_some() || self.waiting || self.refining(),
            scale: p.scale,
        })
    }

    /// Whether the picture on screen is a mean still growing.
    /// Whether the picture on screen has more to come: the rest of its mean, or (at rest) the
    /// full picture after a quick one.
    fn refining(&self) -> bool {
        self.shown.as_ref().is_some_and(|p| p.samples < p.wanted || (p.drawn.preview && !self.moving))
    }

    /// Draws whatever the view needs this frame (a quick picture at once, or the next part of the
    /// full one) and paints the newest finished picture over `rect`, which must come from
    /// [`pixel_rect`] with `size` pixels. While `moving`, a large model is drawn as its coarse
    /// stand-in without MSAA (and without the wireframe, which is the full model's), so the view
    /// follows the hand; at rest, in full. Returns the milliseconds spent drawing.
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
        let start = std::time::Instant::now();
        self.drew = None;
        if let Some(making) = &self.making_renderer {
            match making.try_recv() {
                Ok(renderer) => self.renderer = Some(renderer),
                Err(std::sync::mpsc::TryRecvError::Empty) => {}
                // The worker could not start or stopped: make it here instead.
                Err(std::sync::mpsc::TryRecvError::Disconnected) => self.renderer = Some(Renderer::new(&self.ctx)),
            }
            if self.renderer.is_some() {
                self.making_renderer = None;
            } else {
                painter.ctx().request_repaint_after(std::time::Duration::from_millis(10));
            }
        }
        self.moving = moving;
        if self.renderer.is_some() {
            let shown = self.pictures;
            let mut result = self.update(model, scene, options, size, moving);
            // A picture finished: the next (the rest of the mean, or the full picture after a
            // quick one) is queued in the same frame, not a frame later.
            if result.is_ok() && self.pictures != shown && !self.waits && self.in_flight.is_none() {
                result = self.update(model, scene, options, size, moving);
            }
            if let Err(e) = result {
                self.error = Some(e);
            }
        }
        // While the GPU has a part, the watch asks for the frame that carries on once it is done.
        if self.in_flight.is_none() && (self.build.is_some() || self.refining()) {
            painter.ctx().request_repaint();
        }
        let draw_ms = start.elapsed().as_secs_f32() * 1e3;
        if let Some(ms) = self.gpu_ms {
            self.draw_ms = ms;
        }
        if let Some(picture) = &self.shown
            && let Some(slot) = &self.slots[picture.slot]
        {
            let ppp = painter.pixels_per_point();
            let origin = [(rect.min.x * ppp).round() as u32, (rect.min.y * ppp).round() as u32];
            let callback =
                ViewCallback { blit: self.blit.clone(), source: slot.source.clone(), origin, scale: picture.scale };
            painter.add(egui_wgpu::Callback::new_paint_callback(rect, callback));
        }
        draw_ms
    }

    fn update(
        &mut self,
        model: &Model,
        scene: &Scene,
        options: &RenderOptions,
        size: [u32; 2],
        moving: bool,
    ) -> Result<(), String> {
        self.waiting = model.gpu.is_none();
        if model.gpu.is_none() && model.proxy.is_none() {
            return Ok(());
        }
        let shows = |p: &Plan| self.shown.as_ref().is_some_and(|s| s.drawn == p.drawn);
        let software = self.ctx.is_software();
        if moving || model.gpu.is_none() {
            // A moving picture being drawn is finished first, though the view has moved on since:
            // one begun again at every frame of a motion would never be shown.
            if self.build.as_ref().is_some_and(|b| {
                b.picture.drawn.preview
                    && b.picture.drawn.model == model.generation
                    && b.picture.drawn.view_size == size
            }) {
                return self.step(model);
            }
            let quick = plan(model, scene, options, size, true, software, self.moving_half(model, size));
            if shows(&quick) {
                self.build = None;
                return Ok(());
            }
            self.begin(model, quick, false, 0)?;
            return self.step(model);
        }
        let full = plan(model, scene, options, size, false, software, false);
        // The next of the mean's pictures, if the one on screen is of this state but unfinished.
        let mut sample = 0;
        if let Some(s) = self.shown.as_ref().filter(|s| s.drawn == full.drawn) {
            if s.samples >= s.wanted {
                self.build = None;
                return Ok(());
            }
            sample = s.samples;
        }
        // A picture of another model, camera or size is wrong, not just coarse: show a quick
        // picture first (the stand-in, or a model without one drawn with one sample if that
        // takes no longer than two parts and the full picture more than one), then the full one.
        let stale = self.shown.as_ref().is_none_or(|s| {
            s.drawn.model != full.drawn.model || s.drawn.scene != full.drawn.scene || s.drawn.view_size != size
        });
        // What the full picture draws: the model, or its level of detail at this camera.
        let triangles = f64::from(
            model.gpu.as_ref().map_or(model.mesh.triangle_count() as u32, |g| drawn_triangles(g, &full.drawn)),
        );
        // A picture whose like (same model, same triangles: a level of detail, often) took at
        // most WHOLE_MS drawn whole is drawn whole in this frame, its anti-aliasing too: a quick
        // picture first would only add frames. Failing such a like, so is one of at most twice the
        // triangles of a full-resolution moving picture that took at most WHOLE_MS /
        // AT_REST_OVER_MOVING: it costs mostly its pixels, which every part would load and store
        // again.
        // Measured, not estimated from the rate: a busy machine makes a picture cost more.
        let full_look = Look::of(&full.drawn, full.samples);
        let like = |r: Option<(Look, usize, f64)>| {
            r.filter(|&(look, n, _)| look == full_look && n == triangles as usize).map(|r| r.2)
        };
        let like_moving = self.last_moving.is_some_and(|(look, n, ms)| {
            look == full_look && triangles <= 2.0 * n as f64 && ms * AT_REST_OVER_MOVING <= WHOLE_MS
        });
        // What its like took at rest goes first: its anti-aliasing costs too.
        let whole = match (like(self.last_whole), like(self.last_full)) {
            (Some(ms), _) => ms <= WHOLE_MS,
            (None, Some(ms)) => ms <= 1.5 * WHOLE_MS,
            (None, None) => like_moving,
        };
        let quick_pays = !whole && (model.proxy.is_some() || triangles <= 2.0 * self.costs.rate(true) * PART_MS);
        let quick = plan(model, scene, options, size, true, software, self.moving_half(model, size));
        if stale && quick_pays && !shows(&quick) {
            self.begin(model, quick, false, 0)?;
        } else {
            self.begin(model, full, whole, sample)?;
        }
        self.step(model)
    }

    /// Whether a moving picture of `model` at `size` is drawn at half resolution: in a view of
    /// more than [`MOVING_FULL_PIXELS`], the first one, and any one expected to take longer than
    /// [`MOVING_FULL_MS`] at full resolution ([`MovingCost::full_expected`]).
    fn moving_half(&self, model: &Model, size: [u32; 2]) -> bool {
        half_while_moving(self.moving_cost, model.generation, size)
    }

    /// Keeps what a moving picture of a large view cost, for [`View3d::moving_half`].
    fn note_moving(&mut self, generation: u64, size: [u32; 2], scale: u32, ms: f64) {
        let mut c = self.moving_cost.filter(|c| c.model == generation && c.size == size).unwrap_or(MovingCost {
            model: generation,
            size,
            ..MovingCost::default()
        });
        if scale == 1 {
            c.full = Some((ms, c.half));
        } else {
            c.half = Some(ms);
        }
        self.moving_cost = Some(c);
    }

    /// Makes `plan` the picture being drawn, unless it is already (a picture in progress of
    /// anything else is given up). It is drawn into the slot of its kind that is not on screen,
    /// so the last finished picture stays there until it is done; in parts of about
    /// [`PART_MS`], or all in one frame when `whole`. `sample`: which of the mean's pictures,
    /// when it accumulates.
    fn begin(&mut self, model: &Model, plan: Plan, whole: bool, mut sample: u32) -> Result<(), String> {
        if self.build.as_ref().is_some_and(|b| b.picture.drawn == plan.drawn && b.sample == sample) {
            return Ok(());
        }
        let gpu = if plan.stand_in { model.proxy.as_ref() } else { model.gpu.as_ref() };
        let Some(gpu) = gpu else {
            self.build = None;
            return Ok(());
        };
        let pair = if plan.drawn.preview { QUICK } else { FULL };
        let slot = if self.shown.as_ref().is_some_and(|s| s.slot == pair) { pair + 1 } else { pair };
        let size = plan.drawn.options.size;
        self.slot(slot, size, plan.samples)?;
        if plan.accumulate {
            if self.accumulation.as_ref().is_none_or(|a| a.size() != size) {
                self.accumulation = Some(Accumulation::new(&self.ctx, size).map_err(|e| e.to_string())?);
            }
            // A mean that is not the one on screen's starts again.
            if self.accumulation.as_ref().is_some_and(|a| a.count() != sample) {
                sample = 0;
            }
        }
        self.builds += 1;
        let triangles = if plan.stand_in { model.proxy_triangles } else { drawn_triangles(gpu, &plan.drawn) as usize };
        let wanted = if plan.accumulate { SAMPLES } else { 1 };
        // A quick picture whose like took at most WHOLE_MS is drawn whole: it is what answers a
        // key, and in parts it would come frames later. Measured, not estimated: triangles that
        // each cover the view, or a stereo picture of a box, cost many times the rate's guess.
        let quick_look = Look::of(&plan.drawn, 1);
        let whole = whole
            || (plan.drawn.preview
                && self
                    .last_moving
                    .is_some_and(|(look, n, ms)| look == quick_look && n == triangles && ms <= WHOLE_MS));
        // The quick picture is single-sampled: as the full one would be, for the look they share.
        let look = Look::of(&plan.drawn, if plan.drawn.preview { 1 } else { plan.samples });
        let picture = Picture {
            slot,
            drawn: plan.drawn,
            samples: sample + 1,
            wanted,
            scale: plan.scale,
            triangles,
            level: model.level,
        };
        self.build = Some(Build {
            look,
            id: self.builds,
            parts: 0,
            add_pending: false,
            picture,
            sample,
            progress: DrawProgress::default(),
            spent: 0.0,
            stand_in: plan.stand_in,
            whole,
        });
        Ok(())
    }

    /// Carries the picture being drawn on: once the GPU has finished what was queued last, learns
    /// what it cost and queues the next part (all of it when it is drawn whole), or shows it.
    /// Nothing more is queued while a part is on the GPU, so the window's own frame never waits
    /// behind more than one part; the UI thread waits for none.
    ///
    /// On a software rasteriser (unless `VENA_ASYNC_DRAW` is set) the part is drawn and waited
    /// for in this frame instead, one a frame: the "GPU" is these cores, and its driver makes the
    /// window's own next submission wait for the part anyway, so not waiting here would only move
    /// the wait out of sight (into egui's paint) and time the parts worse (see
    /// [`Costs::measured`]).
    fn step(&mut self, model: &Model) -> Result<(), String> {
        if self.waits {
            if self.build.as_ref().is_some_and(|b| b.add_pending) {
                return self.add_to_mean(model, true);
            }
            let start = self.drained();
            self.queue_part(model)?;
            let Some(flight) = self.in_flight.take() else { return Ok(()) };
            self.idle();
            return self.carry_on(model, flight, start.elapsed().as_secs_f64() * 1e3, false);
        }
        if let Some(flight) = &self.in_flight {
            let Some(ms) = flight.watched.as_ref().and_then(|w| self.watch.finished_ms(w)) else { return Ok(()) };
            let Some(flight) = self.in_flight.take() else { return Ok(()) };
            return self.carry_on(model, flight, ms, true);
        }
        self.queue_part(model)
    }

    /// Goes on from `flight`, which the GPU finished in `ms`: the next part (not when waiting:
    /// in the next frame), or the finished picture shown.
    fn carry_on(&mut self, model: &Model, flight: InFlight, ms: f64, noisy: bool) -> Result<(), String> {
        self.gpu_ms = Some(ms as f32);
        // A picture given up meanwhile: nothing to carry on.
        let Some(build) = self.build.as_mut().filter(|b| b.id == flight.build) else {
            return if noisy { self.queue_part(model) } else { Ok(()) };
        };
        build.spent += ms;
        self.costs.measured(build.picture.drawn.preview, flight.drawn, ms, noisy);
        if !build.progress.is_done() {
            return if noisy { self.queue_part(model) } else { Ok(()) };
        }
        if !noisy && build.picture.wanted > 1 {
            // Adding it to the mean is a pass over every pixel: in the next frame, if this one
            // has had its time.
            build.add_pending = true;
            if !build.whole && ms > PART_MS {
                return Ok(());
            }
            return self.add_to_mean(model, false);
        }
        self.finish(model);
        Ok(())
    }

    /// When the frame waits for the GPU: adds the finished picture to the mean, and shows it.
    /// Its time counts in the picture's either way, so that a picture whose like took long with
    /// its mean is not drawn whole (`alone`: it has a frame of its own).
    fn add_to_mean(&mut self, model: &Model, alone: bool) -> Result<(), String> {
        let Some(build) = self.build.as_mut() else { return Ok(()) };
        if let (Some(a), Some(slot)) = (self.accumulation.as_mut(), &self.slots[build.picture.slot]) {
            let start = std::time::Instant::now();
            if build.sample == 0 {
                a.restart();
            }
            a.add(&self.ctx, &slot.target);
            let _ = self.ctx.device.poll(wgpu::PollType::wait_indefinitely());
            build.spent += start.elapsed().as_secs_f64() * 1e3;
            if alone {
                self.drew = self.drew.or(Some(build.drew(build.whole, 0)));
            }
        }
        self.finish(model);
        Ok(())
    }

    /// Queues the next part of the picture being drawn (all of it when it is drawn whole).
    fn queue_part(&mut self, model: &Model) -> Result<(), String> {
        let budgets = [self.costs.part_budget(false), self.costs.part_budget(true)];
        let Some(build) = &mut self.build else { return Ok(()) };
        let gpu = if build.stand_in { model.proxy.as_ref() } else { model.gpu.as_ref() };
        let (Some(gpu), Some(slot)) = (gpu, &self.slots[build.picture.slot]) else {
            self.build = None;
            return Ok(());
        };
        let quick = build.picture.drawn.preview;
        let accumulates = build.picture.wanted > 1;
        let d = &build.picture.drawn;
        let aspect = d.options.stereo.mode.eye_aspect(d.view_size);
        let eyes = d.options.stereo.eye_frames(&d.scene.camera, d.scene.radius, aspect);
        let budget = if build.whole { PartBudget::WHOLE } else { budgets[usize::from(quick)] };
        let Some(renderer) = &mut self.renderer else { return Ok(()) };
        let jittered;
        let (target, options) = match self.accumulation.as_ref().filter(|_| accumulates) {
            Some(a) => {
                jittered = RenderOptions {
                    jitter: vena_render::accumulate::JITTER[build.sample as usize],
                    ..d.options.clone()
                };
                (&a.picture, &jittered)
            }
            None => (&slot.target, &d.options),
        };
        let first = build.parts == 0;
        build.parts += 1;
        let begun = (!self.waits).then(|| self.watch.begin(&self.ctx.queue));
        let drawn = renderer.draw_stereo_part(
            &self.ctx,
            target,
            gpu,
            d.scene.model_matrix(),
            &eyes,
            options,
            &mut build.progress,
            budget,
        );
        let drawn = match drawn {
            Ok(n) => n,
            Err(e) => {
                self.build = None;
                return Err(e.to_string());
            }
        };
        // The last part of one of the mean's pictures is followed by its place in the mean, a
        // pass over every pixel (the GPU does them in order; when the frame waits, it is added
        // apart, see `add_to_mean`).
        let mut queued = drawn;
        if build.progress.is_done()
            && accumulates
            && !self.waits
            && let Some(a) = self.accumulation.as_mut()
        {
            if build.sample == 0 {
                a.restart();
            }
            a.add(&self.ctx, &slot.target);
            queued.pass_pixels += pixels(build.picture.drawn.options.size);
        }
        let watched = begun.map(|b| self.watch.watch(&self.ctx.queue, b));
        self.in_flight = Some(InFlight { watched, build: build.id, drawn: queued });
        self.drew = Some(build.drew(build.whole || (first && build.progress.is_done()), drawn.triangles));
        Ok(())
    }

    /// Shows the picture being drawn, which the GPU has finished, and keeps what it cost.
    fn finish(&mut self, model: &Model) {
        let Some(build) = self.build.take() else { return };
        let p = &build.picture;
        if p.drawn.preview {
            if is_big(model, p.drawn.view_size) {
                self.note_moving(model.generation, p.drawn.view_size, p.scale, build.spent);
            }
            if p.scale == 1 && !build.stand_in {
                self.last_moving = Some((build.look, p.triangles, build.spent));
            }
        } else {
            let record = Some((build.look, p.triangles, build.spent));
            self.last_full = record;
            if build.whole {
                self.last_whole = record;
            }
        }
        self.pictures += 1;
        self.shown = Some(build.picture);
    }

    /// Waits for the work already queued (the window's last frame, on a software rasteriser that
    /// shares the cores) and returns the time, so that a draw is timed alone.
    fn drained(&self) -> std::time::Instant {
        self.idle();
        std::time::Instant::now()
    }

    fn idle(&self) {
        let _ = self.ctx.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// The finished full picture of this state, read back, once it is on screen (`None` until
    /// then; saving waits for it rather than drawing it again on the UI thread).
    pub fn read_full(
        &self,
        model: &Model,
        scene: &Scene,
        options: &RenderOptions,
        size: [u32; 2],
    ) -> Option<Result<image::RgbaImage, String>> {
        let full = plan(model, scene, options, size, false, self.ctx.is_software(), false);
        let picture = self.shown.as_ref().filter(|s| {
            s.drawn == full.drawn && s.samples >= s.wanted && full.drawn.options.wireframe == options.wireframe
        })?;
        let slot = self.slots[picture.slot].as_ref()?;
        Some(slot.target.read(&self.ctx).map_err(|e| e.to_string()))
    }
}

impl Drop for View3d {
    fn drop(&mut self) {
        if let Some(worker) = self.renderer_worker.take() {
            let _ = worker.join();
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_slow_measure_shrinks_parts_only_when_parts_are_timed_alone() {
        let part = |triangles| PartDrawn { triangles, pass_pixels: 0 };
        let mut alone = Costs::default();
        let mut noisy = Costs::default();
        for _ in 0..20 {
            alone.measured(false, part(40_000), 10.0, false);
            noisy.measured(false, part(40_000), 10.0, true);
        }
        let steady = alone.rate(false);
        assert!((steady - 4_000.0).abs() < 1.0, "{steady}");
        assert!((noisy.rate(false) - steady).abs() < 1.0);
        // A part seen finished 20 times later than it took (the window's frame before it, a
        // held-up poll): timed alone, the next part is half as large at once; timed from being
        // queued, it stays as it was.
        alone.measured(false, part(40_000), 200.0, false);
        noisy.measured(false, part(40_000), 200.0, true);
        assert!((alone.rate(false) - 0.5 * steady).abs() < 1.0);
        assert!((noisy.rate(false) - steady).abs() < 1.0);
        // Parts slow four times in a row are slow: the rate follows, by half a part at most.
        for _ in 0..4 {
            noisy.measured(false, part(40_000), 40.0, true);
        }
        assert!(noisy.rate(false) < 0.6 * steady, "{}", noisy.rate(false));
    }

    #[test]
    fn moving_pictures_go_to_full_resolution_when_expected_to_be_quick() {
        let size = [1280, 750];
        let cost = |half, full| Some(MovingCost { model: 7, size, half, full });
        // The first picture is drawn at half resolution, to measure.
        assert!(half_while_moving(None, 7, size));
        // 2.5 times a quick half-resolution picture is quick: full resolution.
        assert!(!half_while_moving(cost(Some(15.0), None), 7, size));
        assert!(half_while_moving(cost(Some(17.0), None), 7, size));
        // A full-resolution picture measured quick, or slow.
        assert!(!half_while_moving(cost(Some(8.0), Some((25.0, Some(8.0)))), 7, size));
        assert!(half_while_moving(cost(Some(8.0), Some((50.0, Some(8.0)))), 7, size));
        // Slow, until the half-resolution pictures say the view became cheaper (or dearer).
        assert!(!half_while_moving(cost(Some(5.0), Some((50.0, Some(8.0)))), 7, size));
        assert!(half_while_moving(cost(Some(12.0), Some((30.0, Some(8.0)))), 7, size));
        // What another model or another view size cost says nothing.
        assert!(half_while_moving(
            cost(Some(8.0), Some((25.0, Some(8.0)))).map(|c| MovingCost { model: 8, ..c }),
            7,
            size
        ));
        // A view of more than 1.5 million pixels always moves at half resolution.
        assert!(half_while_moving(
            cost(Some(1.0), Some((2.0, Some(1.0)))).map(|c| MovingCost { size: [1920, 1080], ..c }),
            7,
            [1920, 1080]
        ));
    }
}
