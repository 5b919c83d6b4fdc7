//! Work off the UI thread: loading a model (parsing, orienting, normals, statistics, the GPU
//! upload and the moving stand-in), subdividing it and making its wireframe, each a [`Job`] with
//! progress and cancellation, while the previous picture stays on screen.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Instant;
use vena_mesh::units::Units;

use vena_mesh::{ErrorKind, LoadOptions, Mesh, Topology};
use vena_render::{GpuContext, GpuMesh};

use crate::model::{Grouping, Model, display_name, next_generation};

/// Models larger than this get a coarse stand-in for moving the view (software rendering on two
/// cores draws about ten million triangles a second).
pub const PROXY_ABOVE: usize = 300_000;
/// The stand-in's size.
pub const PROXY_TRIANGLES: usize = 60_000;

/// Why a job gave no result.
#[derive(Debug, Clone, thiserror::Error)]
pub enum JobError {
    /// The user (or a newer job) cancelled it: nothing to report.
    #[error("cancelled")]
    Cancelled,
    /// What went wrong, still typed until it is shown.
    #[error("{0}")]
    Failed(Failure),
}

/// A job's failure: the reader's, renderer's or library's own error (its sources kept for
/// whoever shows it), with what the job was doing said around it; or a message of the job's own.
#[derive(Debug, Clone)]
pub struct Failure {
    /// Said before and after the error ("No centrelines: ", ".").
    around: (String, String),
    error: Option<Arc<dyn std::error::Error + Send + Sync>>,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.around.0)?;
        if let Some(e) = &self.error {
            write!(f, "{e}")?;
        }
        f.write_str(&self.around.1)
    }
}

impl std::error::Error for Failure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.error.as_deref().map(|e| e as &(dyn std::error::Error + 'static))
    }
}

impl JobError {
    /// A failure the job says in its own words.
    pub fn failed(message: impl Into<String>) -> JobError {
        JobError::Failed(Failure { around: (message.into(), String::new()), error: None })
    }

    /// `error`, said as it is.
    pub fn of(error: impl std::error::Error + Send + Sync + 'static) -> JobError {
        JobError::within(error, "", "")
    }

    /// `error`, with `before` and `after` said around it.
    pub fn within(
        error: impl std::error::Error + Send + Sync + 'static,
        before: impl Into<String>,
        after: impl Into<String>,
    ) -> JobError {
        JobError::Failed(Failure { around: (before.into(), after.into()), error: Some(Arc::new(error)) })
    }
}

/// Failures are the same when they say the same.
impl PartialEq for JobError {
    fn eq(&self, other: &JobError) -> bool {
        match (self, other) {
            (JobError::Cancelled, JobError::Cancelled) => true,
            (JobError::Failed(a), JobError::Failed(b)) => a.to_string() == b.to_string(),
            _ => false,
        }
    }
}

impl From<vena_mesh::LoadError> for JobError {
    fn from(e: vena_mesh::LoadError) -> Self {
        match e.kind {
            ErrorKind::Cancelled => JobError::Cancelled,
            _ => JobError::of(e),
        }
    }
}

impl From<vena_mesh::subdivide::SubdivideError> for JobError {
    fn from(e: vena_mesh::subdivide::SubdivideError) -> Self {
        match e {
            vena_mesh::subdivide::SubdivideError::Cancelled => JobError::Cancelled,
            e => JobError::of(e),
        }
    }
}

impl From<vena_open::OpenError> for JobError {
    fn from(e: vena_open::OpenError) -> Self {
        if e.is_cancelled() { JobError::Cancelled } else { JobError::of(e) }
    }
}

impl From<vena_volume::VolumeError> for JobError {
    fn from(e: vena_volume::VolumeError) -> Self {
        match e.kind {
            vena_volume::ErrorKind::Cancelled => JobError::Cancelled,
            _ => JobError::of(e),
        }
    }
}

impl From<vena_render::RenderError> for JobError {
    fn from(e: vena_render::RenderError) -> Self {
        JobError::of(e)
    }
}

/// What a background job last reported, for the status bar.
#[derive(Clone)]
struct Reported {
    fraction: Arc<AtomicU32>,
    stage: Arc<Mutex<String>>,
    repaint: egui::Context,
}

impl Reported {
    fn set(&self, stage: &str, fraction: f32) {
        self.fraction.store((fraction.clamp(0.0, 1.0) * 1000.0) as u32, Ordering::Relaxed);
        if let Ok(mut s) = self.stage.lock()
            && *s != stage
        {
            *s = stage.to_owned();
        }
        self.repaint.request_repaint();
    }
}

/// Work running in a worker thread, giving a `T` or a [`JobError`].
pub struct Job<T> {
    pub started: Instant,
    what: String,
    cancel: vena_mesh::Cancel,
    progress: Reported,
    result: mpsc::Receiver<Result<T, JobError>>,
}

/// The job that loads or subdivides a model.
pub type LoadJob = Job<Model>;

const STOPPED: &str = "the worker thread stopped unexpectedly";

impl<T: Send + 'static> Job<T> {
    /// Runs `work` in a worker thread; it gets the job's cancel flag and progress, the shapes
    /// every crate's long work takes. A panic in the worker comes back as an error, not as a
    /// lost thread.
    pub fn spawn(
        what: impl Into<String>,
        stage: &str,
        repaint: egui::Context,
        work: impl FnOnce(vena_mesh::Cancel, vena_mesh::Progress) -> Result<T, JobError> + Send + 'static,
    ) -> Job<T> {
        let cancel = vena_mesh::Cancel::new();
        let reported = Reported {
            fraction: Arc::new(AtomicU32::new(0)),
            stage: Arc::new(Mutex::new(stage.to_owned())),
            repaint: repaint.clone(),
        };
        let to_ui = reported.clone();
        let progress = vena_mesh::Progress::new(move |stage, f| to_ui.set(stage, f));
        let (tx, result) = mpsc::channel();
        let job =
            Job { started: Instant::now(), what: what.into(), cancel: cancel.clone(), progress: reported, result };
        let worker = move || {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(cancel, progress)))
                .unwrap_or_else(|panic| {
                    let why = panic
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                        .unwrap_or_default();
                    Err(JobError::failed(format!("{STOPPED} ({why})")))
                });
            let _ = tx.send(outcome);
            repaint.request_repaint();
        };
        // Without a thread the receiver reports a disconnect, which `poll` turns into an error.
        let _ = std::thread::Builder::new().name("vena worker".to_owned()).spawn(worker);
        job
    }

    /// The result, once there is one.
    pub fn poll(&self) -> Option<Result<T, JobError>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(Err(JobError::failed(STOPPED))),
        }
    }

    /// Waits for the result (tests and the command line).
    pub fn wait(&self) -> Result<T, JobError> {
        self.result.recv().unwrap_or_else(|_| Err(JobError::failed(STOPPED)))
    }
}

/// Cancels the job kept in `slot` beside what it is for; whether there was one.
pub fn cancel_kept<K, T>(slot: &mut Option<(K, Job<T>)>) -> bool {
    slot.take().map(|(_, job)| job.cancel()).is_some()
}

impl<T> Job<T> {
    pub fn cancel(&self) {
        self.cancel.cancel();
    }

    pub fn progress(&self) -> (String, f32) {
        let stage = self.progress.stage.lock().map(|s| s.clone()).unwrap_or_default();
        (stage, self.progress.fraction.load(Ordering::Relaxed) as f32 / 1000.0)
    }

    pub fn label(&self) -> &str {
        &self.what
    }
}

/// Starts loading `path` (the sample when `None`); `gpu` uploads it in the worker too. A file to
/// be oriented outward is turned by its volume, to be shown at once, and checked afterwards by
/// [`orient`]: the edge check costs about half as much as reading.
pub fn load(path: Option<PathBuf>, options: LoadOptions, gpu: Option<GpuContext>, repaint: egui::Context) -> LoadJob {
    let what = path.as_deref().map_or_else(|| "the sample".to_owned(), display_name);
    Job::spawn(what, "Reading", repaint, move |cancel, progress| {
        let mut options = options;
        options.cancel = cancel;
        let report = progress.clone();
        options.progress = report;
        let (path, units, mesh, closed, oriented, wound, volume) = match path {
            // The sample is made in millimetres.
            None => (None, Units::Millimetres, vena_mesh::samples::neck_veins(), true, true, None, None),
            Some(p) => {
                let open = vena_open::OpenOptions { mesh: options, ..Default::default() };
                let (loaded, volume) = vena_open::open_keeping_volume(&p, &open)?;
                let closed = loaded.closed_outward();
                (Some(p), loaded.units, loaded.mesh, closed, loaded.unchecked.is_none(), loaded.unchecked, volume)
            }
        };
        progress.report("Preparing the picture", 0.97);
        let mut model = finish(path, units, mesh, gpu.as_ref(), closed, 0)?;
        model.oriented = oriented;
        model.unchecked = wound;
        model.volume = volume;
        Ok(model)
    })
}

/// What checking a model's orientation found.
pub enum Oriented {
    /// Every patch was consistent and outward already; whether it is closed (can be culled).
    Already { closed: bool },
    /// Some triangles flipped: the model to show instead, uploaded.
    Changed(Box<Model>),
}

/// Checks `model`'s orientation (as loading turned it) edge by edge, in a worker: builds its edge
/// topology and flips what must flip, exactly as loading with [`vena_mesh::Orientation::Checked`] would have.
pub fn orient(model: &Model, gpu: Option<GpuContext>, repaint: egui::Context) -> Job<Oriented> {
    let mesh = model.mesh.clone();
    let (path, units, shape, unchecked) = (model.path.clone(), model.units, model.shape, model.unchecked);
    Job::spawn("the faces' orientation", "Checking", repaint, move |cancel, progress| {
        let mut topology = Topology::build(mesh.positions.len(), &mesh.triangles);
        if cancel.is_cancelled() {
            return Err(JobError::Cancelled);
        }
        progress.report("Orienting", 0.6);
        let (report, oriented) = vena_mesh::orient::orient_loaded_with(&mesh, &mut topology, unchecked.as_ref());
        let closed = vena_mesh::orient::closed_outward(&report, &topology);
        drop(topology);
        let Some(oriented) = oriented else { return Ok(Oriented::Already { closed }) };
        if cancel.is_cancelled() {
            return Err(JobError::Cancelled);
        }
        progress.report("Preparing the picture", 0.8);
        let mut model = finish(path, units, oriented, gpu.as_ref(), closed, 0)?;
        model.oriented = true;
        model.shape = shape;
        Ok(Oriented::Changed(Box::new(model)))
    })
}

/// Subdivides `base` once more (giving `level`), in a worker.
pub fn subdivide(
    base: &Model,
    level: u32,
    options: vena_mesh::subdivide::SubdivideOptions,
    gpu: Option<GpuContext>,
    repaint: egui::Context,
) -> LoadJob {
    let mesh = base.mesh.clone();
    let (path, units, closed, grouping) = (base.path.clone(), base.units, base.closed, base.grouping);
    Job::spawn(format!("level {level}"), "Subdividing", repaint, move |cancel, progress| {
        let report = progress.clone();
        let options =
            vena_mesh::subdivide::SubdivideOptions { levels: 1, cancel, progress: report.part(0.0, 0.9), ..options };
        let next = vena_mesh::subdivide::subdivide(&mesh, &options)?;
        progress.report("Preparing the picture", 0.9);
        let mut model = finish(path, units, next, gpu.as_ref(), closed, level)?;
        // Its triangles inherit their groups from the level they were made from.
        model.grouping = grouping;
        Ok(model)
    })
}

/// `model` with its groups taken from `to`, in a worker: its triangles sorted into the new
/// groups (or back into the file's order), uploaded again. Branches need the centrelines.
pub fn regroup(
    model: &Model,
    to: Grouping,
    centrelines: Option<Arc<vena_anatomy::Centrelines>>,
    gpu: Option<GpuContext>,
    repaint: egui::Context,
) -> LoadJob {
    let mesh = model.mesh.clone();
    let (path, units, closed, oriented, level, shape) =
        (model.path.clone(), model.units, model.closed, model.oriented, model.level, model.shape);
    let file_order = model.file_order.clone();
    Job::spawn("the groups", "Grouping", repaint, move |cancel, progress| {
        use vena_mesh::regroup;
        let (mesh, file_order) = match (to, file_order) {
            // In the file's order already ([`crate::models::Models::regroup`] does not ask).
            (Grouping::File, None) => ((*mesh).clone(), None),
            (Grouping::File, Some(f)) => (regroup::restore(&mesh, &f.0, f.1.clone()), None),
            (to, before) => {
                let labels = match to {
                    Grouping::Branches => {
                        let c = centrelines.ok_or_else(|| JobError::failed("No centrelines to group by."))?;
                        progress.report("Finding each triangle's branch", 0.1);
                        vena_anatomy::branch_labels(&c.triangle_branches(&mesh))
                    }
                    _ => {
                        progress.report("Finding the connected parts", 0.1);
                        regroup::Labels::parts(&mesh)
                    }
                };
                if cancel.is_cancelled() {
                    return Err(JobError::Cancelled);
                }
                progress.report("Sorting the triangles", 0.5);
                let (regrouped, order) = regroup::apply(&mesh, &labels);
                let original = match before {
                    Some(f) => (order.iter().map(|&t| f.0[t as usize]).collect(), f.1.clone()),
                    None => (order, mesh.groups.clone()),
                };
                (regrouped, Some(Arc::new(original)))
            }
        };
        if cancel.is_cancelled() {
            return Err(JobError::Cancelled);
        }
        progress.report("Preparing the picture", 0.8);
        let mut model = finish(path, units, mesh, gpu.as_ref(), closed, level)?;
        model.oriented = oriented;
        model.shape = shape;
        model.grouping = to;
        model.file_order = file_order;
        Ok(model)
    })
}

/// Makes the wireframe's edges of `mesh` on the GPU, in a worker.
pub fn wireframe(mesh: Arc<Mesh>, gpu: GpuContext, repaint: egui::Context) -> Job<vena_render::Wireframe> {
    Job::spawn("the wireframe", "Making", repaint, move |_, _| Ok(vena_render::Wireframe::make(&gpu, &mesh)?))
}

/// A model's levels of detail: kept on the CPU (to upload again) and on the GPU.
pub type MadeLevels = (Arc<Vec<vena_mesh::lod::Level>>, vena_render::Levels);

/// Makes the levels of detail of `mesh` and puts them on the GPU, in a worker.
pub fn levels(mesh: Arc<Mesh>, gpu: GpuContext, repaint: egui::Context) -> Job<MadeLevels> {
    Job::spawn("levels of detail", "Simplifying", repaint, move |cancel, progress| {
        let levels = vena_mesh::lod::chain(&mesh, &cancel, &progress.part(0.0, 0.95)).ok_or(JobError::Cancelled)?;
        let buffers = vena_render::Levels::make(&gpu, &mesh, &levels)?;
        let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
        Ok((Arc::new(levels), buffers))
    })
}

/// Puts `mesh` (and its levels of detail, if made) on the GPU again (after it was let go to stay
/// within the memory budget), in a worker.
pub fn upload(
    mesh: Arc<Mesh>,
    levels: Option<Arc<Vec<vena_mesh::lod::Level>>>,
    closed: bool,
    gpu: GpuContext,
    repaint: egui::Context,
) -> Job<GpuMesh> {
    Job::spawn("the model", "Uploading", repaint, move |_, _| {
        let mut g = GpuMesh::upload(&gpu, &mesh)?;
        g.closed = closed;
        if let Some(levels) = levels {
            g.set_levels(vena_render::Levels::make(&gpu, &mesh, &levels)?);
        }
        let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
        Ok(g)
    })
}

/// The GPU upload and, for large models, the moving stand-in. A large model is ready to show
/// with only its stand-in on the GPU: the first picture comes sooner, and the models' upload job
/// ([`upload`]) brings the full model while the stand-in is drawn.
pub(crate) fn finish(
    path: Option<PathBuf>,
    units: Units,
    mesh: Mesh,
    gpu: Option<&GpuContext>,
    closed: bool,
    level: u32,
) -> Result<Model, JobError> {
    let upload = |m: &Mesh| -> Result<Option<GpuMesh>, JobError> {
        gpu.map(|ctx| {
            let mut g = GpuMesh::upload(ctx, m)?;
            g.closed = closed;
            Ok(g)
        })
        .transpose()
    };
    let (full, proxy, proxy_triangles) = if mesh.triangle_count() > PROXY_ABOVE {
        let coarse = vena_mesh::simplify::cluster(&mesh, PROXY_TRIANGLES);
        // Refused before the first picture, not after it, when the full model cannot fit.
        if let Some(ctx) = gpu {
            GpuMesh::check_fits(ctx, &mesh)?;
        }
        let mut proxy = upload(&coarse)?;
        if let Some(p) = &mut proxy {
            p.set_group_runs(vena_mesh::simplify::group_runs(&coarse, &mesh));
        }
        (None, proxy, coarse.triangle_count())
    } else {
        (upload(&mesh)?, None, 0)
    };
    // Wait here, in the worker, until the uploads are on the device, so the first frame that
    // shows the model does not wait for them.
    if let Some(ctx) = gpu {
        let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
    }
    let bounds = mesh.bounds();
    let generation = next_generation();
    Ok(Model {
        path,
        units,
        mesh: Arc::new(mesh),
        gpu: full,
        proxy,
        proxy_triangles,
        closed,
        oriented: true,
        unchecked: None,
        bounds,
        levels: None,
        level,
        generation,
        shape: generation,
        grouping: Grouping::File,
        file_order: None,
        compared: None,
        volume: None,
    })
}

#[cfg(test)]
mod job_error_tests {
    use super::JobError;

    #[test]
    fn a_failure_keeps_its_error_typed_and_says_it_as_before() {
        let e = JobError::within(std::io::Error::other("the disk is gone"), "Could not save x.png: ", "");
        assert_eq!(e.to_string(), "Could not save x.png: the disk is gone");
        let JobError::Failed(failure) = &e else { panic!("{e:?}") };
        let source = std::error::Error::source(failure).expect("the error is kept");
        assert!(source.downcast_ref::<std::io::Error>().is_some(), "typed: {source:?}");
        assert_eq!(JobError::failed("No centrelines to group by.").to_string(), "No centrelines to group by.");
        assert_ne!(e, JobError::Cancelled);
    }
}
