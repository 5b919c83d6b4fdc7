//! Loading a model off the UI thread: parsing, orienting, normals and the GPU upload all happen in a
//! worker, with progress and cancellation, while the previous model stays on screen.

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
}

impl Model {
    pub fn name(&self) -> String {
        self.path.as_deref().map_or_else(|| "built-in sample: neck veins".to_owned(), display_name)
    }
}

/// A load in progress.
pub struct LoadJob {
    pub path: Option<PathBuf>,
    pub started: Instant,
    cancel: Arc<AtomicBool>,
    /// Progress in thousandths and the stage, updated by the worker.
    progress: Arc<AtomicU32>,
    stage: Arc<Mutex<Stage>>,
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
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(AtomicU32::new(0));
        let stage = Arc::new(Mutex::new(Stage::Reading));
        let (tx, result) = mpsc::channel();
        let job = LoadJob {
            path: path.clone(),
            started: Instant::now(),
            cancel: cancel.clone(),
            progress: progress.clone(),
            stage: stage.clone(),
            result,
        };
        let worker = move || {
            let started = Instant::now();
            let mut options = options;
            options.cancel = Some(cancel);
            let report = repaint.clone();
            options.progress = Some(Arc::new(move |s: Stage, f: f32| {
                progress.store((f.clamp(0.0, 1.0) * 1000.0) as u32, Ordering::Relaxed);
                if let Ok(mut st) = stage.lock() {
                    *st = s;
                }
                report.request_repaint();
            }));
            let outcome = load(path, &options, gpu.as_ref(), started);
            let _ = tx.send(outcome);
            repaint.request_repaint();
        };
        if std::thread::Builder::new().name("vena loader".to_owned()).spawn(worker).is_err() {
            // Without a thread the receiver reports a disconnect, which `poll` turns into an error.
        }
        job
    }

    /// The finished model or error, once there is one.
    pub fn poll(&self) -> Option<Result<Model, String>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(Err("the loading thread stopped unexpectedly".to_owned())),
        }
    }

    /// Waits for the result (tests and the command line).
    pub fn wait(&self) -> Result<Model, String> {
        self.result.recv().unwrap_or_else(|_| Err("the loading thread stopped unexpectedly".to_owned()))
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn progress(&self) -> (Stage, f32) {
        let stage = self.stage.lock().map(|s| *s).unwrap_or(Stage::Reading);
        (stage, self.progress.load(Ordering::Relaxed) as f32 / 1000.0)
    }

    pub fn label(&self) -> String {
        self.path.as_deref().map_or_else(|| "the sample".to_owned(), display_name)
    }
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
    let topology = topology.unwrap_or_else(|| Topology::build(mesh.positions.len(), &mesh.triangles));
    let stats = MeshStats::compute(&mesh, &topology);
    drop(topology);
    let upload = |m: &Mesh, closed: bool| {
        gpu.map(|ctx| {
            let mut g = GpuMesh::upload(ctx, m);
            g.closed = closed;
            g
        })
    };
    let full = upload(&mesh, closed);
    let (proxy, proxy_triangles) = if mesh.triangle_count() > PROXY_ABOVE {
        let coarse = vena_mesh::simplify::cluster(&mesh, PROXY_TRIANGLES);
        (upload(&coarse, closed), coarse.triangle_count())
    } else {
        (None, 0)
    };
    Ok(Model { path, mesh: Arc::new(mesh), gpu: full, proxy, proxy_triangles, stats, load_time: started.elapsed() })
}

/// A file name for messages.
pub fn display_name(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}
