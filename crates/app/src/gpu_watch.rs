//! Knowing when the GPU has finished what the 3D view queued, without the UI thread waiting for
//! it. Each watched submission gets wgpu's finished-work callback, which notes the moment and asks
//! egui for a frame; a thread polls the device (without blocking) every millisecond while any is
//! on the GPU, so that the callback comes as soon as the work is done. The view shows a picture in
//! the first frame after it is finished and measures what a part cost from when the GPU began it
//! (when the work queued before it, the window's last frame often, was done) to when it was done;
//! the UI thread meanwhile only records commands and queues them (about a
//! millisecond a part on lavapipe, where waiting for the part itself took 10–70 ms of the frame).
//!
//! The thread never waits on the device: a wait holds a lock that the UI thread needs to free a
//! buffer or a texture for as long as it waits, and wgpu 30 asserts, wrongly, when two threads
//! poll at once and one of them waits for a given submission (`Device::maintain`'s "If the queue
//! is empty, the current submission index … should be at least the wait submission index").

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often the thread looks whether the GPU has finished.
const POLL_EVERY: Duration = Duration::from_millis(1);

/// Work being watched: when it was queued, when the work before it was finished, and when it was.
pub struct Watched {
    queued: Instant,
    before: Arc<OnceLock<Instant>>,
    finished: Arc<OnceLock<Instant>>,
}

/// A watch begun before the work was queued (see [`GpuWatch::begin`]).
pub struct Begun {
    queued: Instant,
    before: Arc<OnceLock<Instant>>,
}

#[derive(Default)]
struct Shared {
    /// Watched submissions not finished yet.
    pending: AtomicUsize,
    stop: AtomicBool,
}

pub struct GpuWatch {
    device: wgpu::Device,
    ctx: egui::Context,
    shared: Arc<Shared>,
    /// Joined when the view goes: a process that exits while a thread is inside the graphics
    /// driver can crash in the driver's teardown.
    thread: Option<JoinHandle<()>>,
}

impl GpuWatch {
    pub fn new(device: wgpu::Device, ctx: egui::Context) -> GpuWatch {
        let shared = Arc::new(Shared::default());
        let (poller, on) = (device.clone(), shared.clone());
        let thread = std::thread::Builder::new().name("vena gpu watch".to_owned()).spawn(move || poll(&poller, &on));
        GpuWatch { device, ctx, shared, thread: thread.ok() }
    }

    /// Begins watching work about to be queued: notes when the work queued before it is done.
    pub fn begin(&self, queue: &wgpu::Queue) -> Begun {
        Begun { queued: Instant::now(), before: self.when_done(queue, false) }
    }

    /// Watches the work queued since `begun`.
    pub fn watch(&self, queue: &wgpu::Queue, begun: Begun) -> Watched {
        Watched { queued: begun.queued, before: begun.before, finished: self.when_done(queue, true) }
    }

    /// When all the work queued so far is done; asks for a frame then if `repaint`.
    fn when_done(&self, queue: &wgpu::Queue, repaint: bool) -> Arc<OnceLock<Instant>> {
        let at = Arc::new(OnceLock::new());
        let (done, ctx, shared) = (at.clone(), self.ctx.clone(), self.shared.clone());
        self.shared.pending.fetch_add(1, Ordering::AcqRel);
        queue.on_submitted_work_done(move || {
            let _ = done.set(Instant::now());
            shared.pending.fetch_sub(1, Ordering::AcqRel);
            if repaint {
                ctx.request_repaint();
            }
        });
        if let Some(thread) = &self.thread {
            thread.thread().unpark();
        }
        at
    }

    /// How long `watched` took from being queued to being finished, in milliseconds, once it is.
    pub fn finished_ms(&self, watched: &Watched) -> Option<f64> {
        // Without the thread (it could not start), the UI thread looks for itself, each frame.
        if watched.finished.get().is_none() && self.thread.as_ref().is_none_or(JoinHandle::is_finished) {
            let _ = self.device.poll(wgpu::PollType::Poll);
        }
        let finished = *watched.finished.get()?;
        // Work queued onto an idle GPU has its "before" noted at the next poll, up to a
        // millisecond after it began, or with its own end: then it began when it was queued.
        let began =
            watched.before.get().copied().filter(|&b| b < finished).map_or(watched.queued, |b| b.max(watched.queued));
        Some(finished.saturating_duration_since(began).as_secs_f64() * 1e3)
    }
}

impl Drop for GpuWatch {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        if let Some(thread) = self.thread.take() {
            thread.thread().unpark();
            let _ = thread.join();
        }
    }
}

fn poll(device: &wgpu::Device, shared: &Shared) {
    while !shared.stop.load(Ordering::Acquire) {
        if shared.pending.load(Ordering::Acquire) == 0 {
            // Woken by the next watch (or a spurious wake-up, which only looks again).
            std::thread::park();
            continue;
        }
        let _ = device.poll(wgpu::PollType::Poll);
        std::thread::sleep(POLL_EVERY);
    }
}
