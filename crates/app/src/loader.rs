//! Work off the UI thread: loading a model (parsing, orienting, normals, the GPU upload) and
//! subdividing it, with progress and cancellation, while the previous picture stays on screen.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use vena_mesh::{LoadOptions, Mesh, MeshStats, Stage, Topology};
use vena_render::{GpuContext, GpuMesh};

/// Models larger than this get a coarse stand-in for moving the view (software rendering on two
/// cores draws about ten million triangles a second).
pub const PROXY_ABOVE: usize = 300_000;
/// The stand-in's size.
pub const PROXY_TRIANGLES: usize = 60_000;

/// A model ready to show.
pub struct Model {
    /// `None` for the built-in sample.
    pub path: Option<PathBuf>,
    pub mesh: Arc<Mesh>,
    pub gpu: Option<GpuMesh>,
    /// A coarse stand-in drawn while the view moves, for models too large to move smoothly.
    pub proxy: Option<GpuMesh>,
    pub proxy_triangles: usize,
    pub stats: MeshStats,
    pub load_time: Duration,
    /// Subdivision level (0: as loaded).
    pub level: u32,
}

impl Model {
    pub fn name(&self) -> String {
        let name = self.path.as_deref().map_or_else(|| "built-in sample: neck veins".to_owned(), display_name);
        if self.level > 0 { format!("{name}, subdivided ×{}", self.level) } else { name }
    }
}

/// Reports a background job's progress to the UI.
#[derive(Clone)]
pub struct Progress {
    fraction: Arc<AtomicU32>,
    stage: Arc<Mutex<String>>,
    repaint: egui::Context,
}

impl Progress {
    pub fn set(&self, stage: &str, fraction: f32) {
        self.fraction.store((fraction.clamp(0.0, 1.0) * 1000.0) as u32, Ordering::Relaxed);
        if let Ok(mut s) = self.stage.lock()
            && *s != stage
        {
            *s = stage.to_owned();
        }
        self.repaint.request_repaint();
    }
}

/// A load (or subdivision) running in a worker thread.
pub struct LoadJob {
    pub path: Option<PathBuf>,
    pub started: Instant,
    what: String,
    cancel: Arc<AtomicBool>,
    progress: Progress,
    result: mpsc::Receiver<Result<Model, String>>,
}

impl LoadJob {
    /// Starts loading `path` (or generating the sample); `gpu` uploads the mesh in the worker too.
    pub fn start(
        path: Option<PathBuf>,
        options: LoadOptions,
        gpu: Option<GpuContext>,
        repaint: egui::Context,
    ) -> LoadJob {
        let what = path.as_deref().map_or_else(|| "the sample".to_owned(), display_name);
        LoadJob::spawn(what, path.clone(), repaint, move |cancel, progress| {
            let started = Instant::now();
            let mut options = options;
            options.cancel = Some(cancel);
            let report = progress.clone();
            options.progress = Some(Arc::new(move |s: Stage, f: f32| report.set(s.label(), f)));
            load(path, &options, gpu.as_ref(), started)
        })
    }

    /// Runs `work` in a worker thread; it gets the cancel flag and a progress handle.
    pub fn spawn(
        what: String,
        path: Option<PathBuf>,
        repaint: egui::Context,
        work: impl FnOnce(Arc<AtomicBool>, Progress) -> Result<Model, String> + Send + 'static,
    ) -> LoadJob {
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Progress {
            fraction: Arc::new(AtomicU32::new(0)),
            stage: Arc::new(Mutex::new("Reading".to_owned())),
            repaint: repaint.clone(),
        };
        let (tx, result) = mpsc::channel();
        let job =
            LoadJob { path, started: Instant::now(), what, cancel: cancel.clone(), progress: progress.clone(), result };
        let worker = move || {
            let outcome = work(cancel, progress);
            let _ = tx.send(outcome);
            repaint.request_repaint();
        };
        // Without a thread the receiver reports a disconnect, which `poll` turns into an error.
        let _ = std::thread::Builder::new().name("vena worker".to_owned()).spawn(worker);
        job
    }

    /// The finished model or error, once there is one.
    pub fn poll(&self) -> Option<Result<Model, String>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(Err("the worker thread stopped unexpectedly".to_owned())),
        }
    }

    /// Waits for the result (tests and the command line).
    pub fn wait(&self) -> Result<Model, String> {
        self.result.recv().unwrap_or_else(|_| Err("the worker thread stopped unexpectedly".to_owned()))
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn progress(&self) -> (String, f32) {
        let stage = self.progress.stage.lock().map(|s| s.clone()).unwrap_or_default();
        (stage, self.progress.fraction.load(Ordering::Relaxed) as f32 / 1000.0)
    }

    pub fn label(&self) -> String {
        self.what.clone()
    }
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
    let (path, closed) = (base.path.clone(), base.gpu.as_ref().is_some_and(|g| g.closed));
    LoadJob::spawn(format!("level {level}"), path.clone(), repaint, move |cancel, progress| {
        let started = Instant::now();
        let report = progress.clone();
        let options = vena_mesh::subdivide::SubdivideOptions {
            levels: 1,
            cancel: Some(cancel),
            progress: Some(Arc::new(move |f: f32| report.set("Subdividing", f))),
            ..options
        };
        let next = vena_mesh::subdivide::subdivide(&mesh, &options).map_err(|e| e.to_string())?;
        let model = finish(path, next, gpu.as_ref(), closed, None, started, level);
        Ok(model)
    })
}

fn load(
    path: Option<PathBuf>,
    options: &LoadOptions,
    gpu: Option<&GpuContext>,
    started: Instant,
) -> Result<Model, String> {
    let (mesh, topology, closed) = match &path {
        Some(p) => {
            let loaded = vena_mesh::load_with(p, options).map_err(|e| e.to_string())?;
            let closed = loaded.closed_outward();
            (loaded.mesh, loaded.topology, closed)
        }
        None => (vena_mesh::samples::neck_veins(), None, true),
    };
    Ok(finish(path, mesh, gpu, closed, topology, started, 0))
}

/// Statistics, the GPU upload and, for large models, the moving stand-in.
fn finish(
    path: Option<PathBuf>,
    mesh: Mesh,
    gpu: Option<&GpuContext>,
    closed: bool,
    topology: Option<Topology>,
    started: Instant,
    level: u32,
) -> Model {
    let topology = topology.unwrap_or_else(|| Topology::build(mesh.positions.len(), &mesh.triangles));
    let stats = MeshStats::compute(&mesh, &topology);
    drop(topology);
    let upload = |m: &Mesh| {
        gpu.map(|ctx| {
            let mut g = GpuMesh::upload(ctx, m);
            g.closed = closed;
            g
        })
    };
    let full = upload(&mesh);
    let (proxy, proxy_triangles) = if mesh.triangle_count() > PROXY_ABOVE {
        let coarse = vena_mesh::simplify::cluster(&mesh, PROXY_TRIANGLES);
        (upload(&coarse), coarse.triangle_count())
    } else {
        (None, 0)
    };
    Model { path, mesh: Arc::new(mesh), gpu: full, proxy, proxy_triangles, stats, load_time: started.elapsed(), level }
}

/// A file name for messages.
pub fn display_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}
