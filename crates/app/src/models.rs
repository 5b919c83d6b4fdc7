//! The model on screen and everything made from it: the model as loaded, its subdivision levels
//! (kept, so going back and forth is instant), and the jobs that make them and their wireframes.
//! No UI: the app asks it to start work and polls it once a frame for what finished.
//!
//! The levels' GPU buffers stay within a memory budget: past it, the least recently shown levels
//! let theirs go (keeping their stand-in), and a level shown again is uploaded in a worker while
//! its stand-in is drawn.

use std::path::PathBuf;

use vena_mesh::LoadOptions;
use vena_render::GpuContext;

use crate::loader::{self, Job, JobError, LoadJob};
pub use crate::model::Event;
use crate::model::{Grouping, Model, display_name};
use crate::settings::SubdivisionSettings;

/// The GPU memory the models may hold together (wgpu cannot ask a device how much it has).
pub const GPU_BUDGET: u64 = 2 << 30;

/// The GPU memory budget, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GpuBudget(pub u64);

impl Default for GpuBudget {
    fn default() -> Self {
        GpuBudget(GPU_BUDGET)
    }
}

/// Lets `value` go in a worker: freeing a model's arrays and GPU buffers (hundreds of megabytes
/// for a subdivided level) held the UI thread for tens of milliseconds.
pub fn drop_in_worker<T: Send + 'static>(value: T) {
    // Should the thread not start, the closure, and the value with it, goes here.
    let _ = std::thread::Builder::new().name("vena drop".to_owned()).spawn(move || drop(value));
}

/// How long opening the last model took, from the start of reading.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoadTimes {
    /// Ready to show, with the file's own winding (a large model as its stand-in).
    pub shown: Option<std::time::Duration>,
    /// The whole model on the GPU.
    pub full: Option<std::time::Duration>,
    /// Oriented outward (and shown again, if anything flipped).
    pub oriented: Option<std::time::Duration>,
}

#[derive(Default)]
pub struct Models {
    /// The model as loaded (subdivision level 0).
    pub base: Option<Model>,
    /// Its subdivided levels, 1 onwards.
    pub levels: Vec<Model>,
    /// The level shown.
    pub level: usize,
    pub load: Option<LoadJob>,
    /// What `load` is opening (`None`: the sample).
    loading: Option<PathBuf>,
    pub subdivide: Option<LoadJob>,
    /// How `levels` were made; other settings make other levels.
    made_with: SubdivisionSettings,
    /// The wireframe being made, and for which model.
    wireframe: Option<(u64, Job<vena_render::Wireframe>)>,
    /// The shown model's buffers being uploaded again, and for which model.
    upload: Option<(u64, Job<vena_render::GpuMesh>)>,
    /// The shown model's levels of detail being made, and for which model.
    detail: Option<(u64, Job<loader::MadeLevels>)>,
    /// The model as loaded being oriented outward, and which one (by generation).
    orient: Option<(u64, Job<loader::Oriented>)>,
    /// A level was asked for while the model was being oriented: made once it is.
    subdivide_when_oriented: bool,
    /// The model as loaded being regrouped: its generation, the grouping asked for, the job.
    regroup: Option<(u64, Grouping, LoadJob)>,
    /// The level that was shown when the model was regrouped: its levels are made again up to it.
    rebuild_to: usize,
    /// How long the last model took: file → shown, and file → oriented.
    pub times: LoadTimes,
    pub gpu_budget: GpuBudget,
    /// When the model as loaded started loading.
    load_started: Option<std::time::Instant>,
    /// When each model (by generation) was last shown, in frames of `poll`.
    last_shown: std::collections::HashMap<u64, u64>,
    polls: u64,
}

impl Models {
    /// Starts loading `path` (or the sample); the current model stays until the new one is ready.
    pub fn open(&mut self, path: Option<PathBuf>, options: LoadOptions, gpu: Option<GpuContext>, ctx: &egui::Context) {
        if let Some(job) = &self.load {
            job.cancel();
        }
        self.loading = path.clone();
        self.load = Some(loader::load(path, options, gpu, ctx.clone()));
    }

    /// Shows the model `job` makes (a comparison, made from the model as loaded) in place of the
    /// model as loaded, as a load would; `path` is what a failure names.
    pub fn open_job(&mut self, job: LoadJob, path: Option<PathBuf>) {
        if let Some(old) = self.load.replace(job) {
            old.cancel();
        }
        self.loading = path;
    }

    /// The model on screen: the loaded one or one of its subdivided levels.
    pub fn shown(&self) -> Option<&Model> {
        match self.level {
            0 => self.base.as_ref(),
            l => self.levels.get(l - 1),
        }
    }

    pub fn shown_mut(&mut self) -> Option<&mut Model> {
        match self.level {
            0 => self.base.as_mut(),
            l => self.levels.get_mut(l - 1),
        }
    }

    /// Jobs still running, for the status bar and for repainting while they run.
    pub fn jobs(&self) -> impl Iterator<Item = (&str, (String, f32))> {
        let regroup = self.regroup.as_ref().map(|(_, _, j)| j);
        let models = [self.load.as_ref(), self.subdivide.as_ref(), regroup]
            .into_iter()
            .flatten()
            .map(|j| (j.label(), j.progress()));
        let upload = self.upload.as_ref().map(|(_, j)| (j.label(), j.progress()));
        let orient = self.orient.as_ref().map(|(_, j)| (j.label(), j.progress()));
        let levels = self.detail.as_ref().map(|(_, j)| (j.label(), j.progress()));
        let wireframe = self.wireframe.as_ref().map(|(_, j)| (j.label(), j.progress()));
        models.chain(orient).chain(upload).chain(wireframe).chain(levels)
    }

    pub fn busy(&self) -> bool {
        self.load.is_some()
            || self.subdivide.is_some()
            || self.regroup.is_some()
            || self.wireframe.is_some()
            || self.upload.is_some()
            || self.orient.is_some()
            || self.detail.is_some()
            // The check edge by edge starts in the poll after the load's: busy in between too.
            || self.base.as_ref().is_some_and(|b| !b.oriented)
    }

    /// A short word for what is going on (the frame log's `state`).
    pub fn state(&self) -> &'static str {
        if self.load.is_some() {
            "loading"
        } else if self.subdivide.is_some() {
            "subdividing"
        } else if self.regroup.is_some() {
            "grouping"
        } else if self.orient.is_some() || self.base.as_ref().is_some_and(|b| !b.oriented) {
            "orienting"
        } else if self.upload.is_some() {
            "uploading"
        } else if self.wireframe.is_some() {
            "wireframe"
        } else if self.detail.is_some() {
            "simplifying"
        } else {
            "idle"
        }
    }

    /// Cancels whatever runs: the load and the subdivision (a wireframe is quick, and wanted; the
    /// orientation is part of the model).
    pub fn cancel(&mut self) {
        if let Some(job) = &self.load {
            job.cancel();
        }
        if let Some(job) = self.subdivide.take() {
            job.cancel();
        }
        if let Some((_, _, job)) = self.regroup.take() {
            job.cancel();
        }
        self.subdivide_when_oriented = false;
        self.rebuild_to = 0;
    }

    /// Forgets the subdivided levels (a new model, or other subdivision settings).
    fn drop_levels(&mut self) {
        if let Some(job) = self.subdivide.take() {
            job.cancel();
        }
        self.subdivide_when_oriented = false;
        self.rebuild_to = 0;
        drop_in_worker(std::mem::take(&mut self.levels));
        self.level = 0;
    }

    /// Takes the groups of the model as loaded from `to` (branches need `centrelines`), in a
    /// worker; its subdivided levels are made again from it, up to the one shown.
    pub fn regroup(
        &mut self,
        to: Grouping,
        centrelines: Option<std::sync::Arc<vena_anatomy::Centrelines>>,
        gpu: Option<&GpuContext>,
        ctx: &egui::Context,
    ) {
        let Some(base) = self.base.as_ref() else { return };
        if base.grouping == to {
            // Back to what it has: only the job on its way elsewhere goes.
            if let Some((_, _, old)) = self.regroup.take() {
                old.cancel();
            }
            return;
        }
        let job = loader::regroup(base, to, centrelines, gpu.cloned(), ctx.clone());
        if let Some((_, _, old)) = self.regroup.replace((base.generation, to, job)) {
            old.cancel();
        }
    }

    pub fn regrouping(&self) -> bool {
        self.regroup.is_some()
    }

    /// The grouping the model as loaded has, or is being given.
    pub fn grouping(&self) -> Option<Grouping> {
        self.regroup.as_ref().map(|r| r.1).or(self.base.as_ref().map(|b| b.grouping))
    }

    /// Levels made another way are no longer what the menu says: drop them when the settings change.
    pub fn follow_settings(&mut self, subdivision: SubdivisionSettings) {
        if subdivision != self.made_with {
            self.made_with = subdivision;
            self.drop_levels();
        }
    }

    /// Collects what finished; keeps the wireframe ready on the shown model when it is wanted, and
    /// its levels of detail when `lod` is.
    pub fn poll(&mut self, wireframe: bool, lod: bool, gpu: Option<&GpuContext>, ctx: &egui::Context) -> Vec<Event> {
        let mut events = Vec::new();
        if let Some(result) = self.load.as_ref().and_then(Job::poll) {
            let started = self.load.take().map(|j| j.started);
            match result {
                Ok(model) => {
                    self.drop_levels();
                    for w in model.mesh.warnings.iter().take(3) {
                        events.push(Event::Notice(format!("{}: {w}", model.name())));
                    }
                    if let Some((_, job)) = self.orient.take() {
                        job.cancel();
                    }
                    if let Some((_, job)) = self.detail.take() {
                        job.cancel();
                    }
                    if let Some((_, _, job)) = self.regroup.take() {
                        job.cancel();
                    }
                    let shown = started.map(|s| s.elapsed());
                    self.times = LoadTimes {
                        shown,
                        full: shown.filter(|_| model.gpu.is_some()),
                        oriented: shown.filter(|_| model.oriented),
                    };
                    self.load_started = started;
                    drop_in_worker(self.base.replace(model));
                    events.push(Event::Opened);
                }
                Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => {
                    let what = self.loading.as_deref().map_or_else(|| "the sample".to_owned(), display_name);
                    events.push(Event::Error(format!("Could not open {what}.\n\n{e}")));
                }
            }
        }
        if let Some(result) = self.subdivide.as_ref().and_then(Job::poll) {
            self.subdivide = None;
            match result {
                Ok(model) if model.level as usize == self.levels.len() + 1 => {
                    self.levels.push(model);
                    self.level = self.levels.len();
                }
                Ok(_) | Err(JobError::Cancelled) => self.rebuild_to = 0,
                Err(JobError::Failed(e)) => {
                    self.rebuild_to = 0;
                    events.push(Event::Error(format!("Could not subdivide.\n\n{e}")));
                }
            }
        }
        self.take_regrouped(&mut events, gpu, ctx);
        self.orient_base(&mut events, gpu, ctx);
        if let Some((generation, result)) = finished(&mut self.wireframe) {
            match result {
                Ok(edges) => {
                    if let Some(gpu) = self.find_mut(generation).and_then(|m| m.gpu.as_mut()) {
                        gpu.set_wireframe(edges);
                    }
                }
                Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => events.push(Event::Error(format!("Could not show the wireframe.\n\n{e}"))),
            }
        }
        if let Some((generation, result)) = finished(&mut self.upload) {
            match result {
                Ok(uploaded) => {
                    if self.base.as_ref().is_some_and(|b| b.generation == generation) && self.times.full.is_none() {
                        self.times.full = self.load_started.map(|s| s.elapsed());
                    }
                    if let Some(model) = self.find_mut(generation) {
                        model.gpu = Some(uploaded);
                    }
                }
                Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => events.push(Event::Error(format!("Could not show the level.\n\n{e}"))),
            }
        }
        if let Some((generation, result)) = finished(&mut self.detail) {
            match result {
                Ok((levels, buffers)) => {
                    if let Some(model) = self.find_mut(generation) {
                        model.levels = Some(levels);
                        if let Some(g) = model.gpu.as_mut() {
                            g.set_levels(buffers);
                        }
                    }
                }
                Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => events.push(Event::Notice(format!("No levels of detail: {e}"))),
            }
        }
        self.keep_within_budget(gpu, ctx);
        if wireframe {
            self.prepare_wireframe(gpu, ctx);
        }
        if lod {
            self.prepare_levels(gpu, ctx);
        }
        events
    }

    /// Takes the regrouped model as loaded in place of the old one, and makes its levels again
    /// one by one up to the level that was shown.
    fn take_regrouped(&mut self, events: &mut Vec<Event>, gpu: Option<&GpuContext>, ctx: &egui::Context) {
        if let Some((generation, _, job)) = &self.regroup
            && let Some(result) = job.poll()
        {
            let generation = *generation;
            self.regroup = None;
            match result {
                Ok(model) if self.base.as_ref().is_some_and(|b| b.generation == generation) => {
                    let level = self.level;
                    self.drop_levels();
                    self.rebuild_to = level;
                    drop_in_worker(self.base.replace(model));
                }
                Ok(_) | Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => events.push(Event::Error(format!("Could not regroup.\n\n{e}"))),
            }
        }
        if self.rebuild_to > self.level
            && self.subdivide.is_none()
            && self.regroup.is_none()
            && let Err(e) = self.subdivide_more(gpu, ctx)
        {
            self.rebuild_to = 0;
            events.push(Event::Error(e));
        }
    }

    /// Orients the model as loaded in a worker if it is not yet, and takes the result: the same
    /// model, now known closed or not, or the oriented one in its place. A level asked for
    /// meanwhile is made from the oriented model.
    fn orient_base(&mut self, events: &mut Vec<Event>, gpu: Option<&GpuContext>, ctx: &egui::Context) {
        if let Some((generation, result)) = finished(&mut self.orient)
            && let Some(base) = self.base.as_mut().filter(|b| b.generation == generation)
        {
            match result {
                Ok(loader::Oriented::Already { closed }) => {
                    base.oriented = true;
                    base.closed = closed;
                    base.gpu.iter_mut().chain(&mut base.proxy).for_each(|g| g.closed = closed);
                }
                Ok(loader::Oriented::Changed(model)) => {
                    let known = &base.mesh.warnings;
                    for w in model.mesh.warnings.iter().filter(|w| !known.contains(w)) {
                        events.push(Event::Notice(format!("{}: {w}", model.name())));
                    }
                    drop_in_worker(self.base.replace(*model));
                }
                Err(JobError::Cancelled) => {}
                Err(JobError::Failed(e)) => {
                    events.push(Event::Error(format!("Could not orient the faces outward.\n\n{e}")));
                    base.oriented = true;
                }
            }
            self.times.oriented = self.load_started.map(|s| s.elapsed());
            if std::mem::take(&mut self.subdivide_when_oriented)
                && let Err(e) = self.subdivide_more(gpu, ctx)
            {
                events.push(Event::Error(e));
            }
        }
        if self.orient.is_none()
            && let Some(base) = self.base.as_ref().filter(|b| !b.oriented)
        {
            self.orient = Some((base.generation, loader::orient(base, gpu.cloned(), ctx.clone())));
        }
    }

    /// Lets the least recently shown models' buffers go while they are over the budget, and
    /// uploads the shown model's again if it had let them go.
    fn keep_within_budget(&mut self, gpu: Option<&GpuContext>, ctx: &egui::Context) {
        self.polls += 1;
        let Some(shown) = self.shown().map(|m| m.generation) else { return };
        self.last_shown.insert(shown, self.polls);
        let models: Vec<u64> = self.base.iter().chain(&self.levels).map(|m| m.generation).collect();
        self.last_shown.retain(|g, _| models.contains(g));
        let mut total: u64 = self.base.iter().chain(&self.levels).map(Model::gpu_bytes).sum();
        while total > self.gpu_budget.0 {
            let used = |m: &&Model| self.last_shown.get(&m.generation).copied().unwrap_or(0);
            let victim = self
                .base
                .iter()
                .chain(&self.levels)
                .filter(|m| m.generation != shown && m.gpu.is_some())
                .min_by_key(used)
                .map(|m| m.generation);
            let Some(victim) = victim else { break };
            if let Some(model) = self.find_mut(victim)
                && let Some(gone) = model.gpu.take()
            {
                total -= gone.gpu_bytes();
            }
        }
        if let (Some(gpu), None) = (gpu, &self.upload)
            && let Some(model) = self.shown()
            && model.gpu.is_none()
        {
            let job = loader::upload(model.mesh.clone(), model.levels.clone(), model.closed, gpu.clone(), ctx.clone());
            self.upload = Some((model.generation, job));
        }
    }

    fn find_mut(&mut self, generation: u64) -> Option<&mut Model> {
        self.base.iter_mut().chain(self.levels.iter_mut()).find(|m| m.generation == generation)
    }

    /// Starts making the shown model's wireframe in a worker, unless it has one or one is coming.
    fn prepare_wireframe(&mut self, gpu: Option<&GpuContext>, ctx: &egui::Context) {
        let (Some(gpu), None) = (gpu, &self.wireframe) else { return };
        let Some(model) = self.shown_mut() else { return };
        if model.gpu.as_ref().is_none_or(|g| g.has_wireframe()) {
            return;
        }
        let job = loader::wireframe(model.mesh.clone(), gpu.clone(), ctx.clone());
        self.wireframe = Some((model.generation, job));
    }

    /// Starts making the shown model's levels of detail in a worker once it is oriented and on the
    /// GPU, unless it has them, is too small for any, or they are coming.
    fn prepare_levels(&mut self, gpu: Option<&GpuContext>, ctx: &egui::Context) {
        let (Some(gpu), None) = (gpu, &self.detail) else { return };
        let Some(model) = self.shown() else { return };
        if model.levels.is_some() || !model.oriented || model.gpu.is_none() {
            return;
        }
        if model.mesh.triangle_count() < 2 * vena_mesh::lod::SMALLEST {
            if let Some(m) = self.shown_mut() {
                m.levels = Some(std::sync::Arc::new(Vec::new()));
            }
            return;
        }
        let job = loader::levels(model.mesh.clone(), gpu.clone(), ctx.clone());
        self.detail = Some((model.generation, job));
    }

    /// One level more: a level already made comes back at once, the next is made in a worker.
    /// Refuses, before any work, a level that would not fit in memory or on the GPU.
    pub fn subdivide_more(&mut self, gpu: Option<&GpuContext>, ctx: &egui::Context) -> Result<(), String> {
        if self.level < self.levels.len() {
            self.level += 1;
            return Ok(());
        }
        if self.subdivide.is_some() {
            return Ok(());
        }
        let Some(base) = self.shown() else { return Ok(()) };
        if !base.oriented {
            // Subdividing the file's winding would make levels of what is about to change.
            self.subdivide_when_oriented = true;
            return Ok(());
        }
        let options = self.made_with.options();
        let next = self.level as u32 + 1;
        let est = vena_mesh::subdivide::estimate(&base.mesh, options.scheme, 1);
        let available = vena_mesh::subdivide::available_memory().unwrap_or(u64::MAX);
        if est.peak_bytes > available / 2 {
            return Err(format!(
                "Level {next} would have {} triangles and need about {} MB while it is made, more than the {} MB \
                 this viewer can spare now.",
                vena_mesh::stats::thousands(est.triangles),
                est.peak_bytes >> 20,
                (available / 2) >> 20
            ));
        }
        if est.triangles > vena_mesh::Mesh::MAX_TRIANGLES as u64 {
            return Err(format!(
                "Level {next} would have {} triangles, more than Vena can index ({}).",
                vena_mesh::stats::thousands(est.triangles),
                vena_mesh::stats::thousands(vena_mesh::Mesh::MAX_TRIANGLES as u64)
            ));
        }
        self.subdivide = Some(loader::subdivide(base, next, options, gpu.cloned(), ctx.clone()));
        Ok(())
    }

    /// One level back, or stops the level being made.
    pub fn subdivide_less(&mut self) {
        self.rebuild_to = 0;
        let waiting = std::mem::take(&mut self.subdivide_when_oriented);
        if let Some(job) = self.subdivide.take() {
            job.cancel();
        } else if self.level > 0 && !waiting {
            self.level -= 1;
        }
    }

    /// Back to the model as loaded (the levels stay made).
    pub fn show_base(&mut self) {
        self.rebuild_to = 0;
        if let Some(job) = self.subdivide.take() {
            job.cancel();
        }
        self.subdivide_when_oriented = false;
        self.level = 0;
    }
}

/// The result of a job made for one model (by generation), once it finished; the job is gone then.
fn finished<T: Send + 'static>(job: &mut Option<(u64, Job<T>)>) -> Option<(u64, Result<T, JobError>)> {
    let result = job.as_ref()?.1.poll()?;
    job.take().map(|(generation, _)| (generation, result))
}
