//! The GPU context: picking an adapter (`WGPU_BACKEND` and a name choice respected; on machines
//! without a GPU, Mesa's lavapipe), or wrapping the device the window toolkit already made.

use crate::RenderError;

/// Which adapter to use.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct AdapterRequest {
    /// Part of the adapter's name (case-insensitive), e.g. `llvmpipe` or `nvidia`.
    pub name: Option<String>,
    /// Prefer a software adapter (lavapipe): the same pictures on every machine, for tests.
    pub prefer_cpu: bool,
}

impl AdapterRequest {
    /// The request tests use: a CPU adapter (lavapipe), unless `VENA_ADAPTER` names another.
    pub fn for_tests() -> AdapterRequest {
        AdapterRequest { name: std::env::var("VENA_ADAPTER").ok(), prefer_cpu: true }
    }
}

/// A device and queue, and what they run on.
#[derive(Debug, Clone)]
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// The MSAA sample counts the adapter supports for both target formats (1 and 4 at least).
    pub sample_counts: Vec<u32>,
    /// Errors the device reported outside an error scope since they were last taken: a picture
    /// read back while there are any is refused, never written blank.
    errors: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    /// Whether [`GpuContext::take_errors`] fails on them (not on a window's device, see
    /// [`GpuContext::log_errors_only`]).
    strict: bool,
}

/// How many of the device's errors are kept until they are taken (the rest are only printed).
const KEPT_ERRORS: usize = 8;

/// The limits to open a device with: the adapter's own buffer and texture sizes (wgpu's
/// defaults cap buffers at 256 MiB, which a 15 M-triangle model already passes).
pub fn device_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    let real = adapter.limits();
    let base = if adapter.get_info().backend == wgpu::Backend::Gl {
        wgpu::Limits::downlevel_webgl2_defaults()
    } else {
        wgpu::Limits::downlevel_defaults()
    };
    wgpu::Limits {
        max_buffer_size: real.max_buffer_size,
        max_texture_dimension_2d: real.max_texture_dimension_2d,
        ..base.using_resolution(real)
    }
}

/// Sample counts usable for both the colour and the depth target on `adapter`.
fn sample_counts(adapter: &wgpu::Adapter) -> Vec<u32> {
    let colour = adapter.get_texture_format_features(crate::offscreen::COLOUR_FORMAT).flags;
    let depth = adapter.get_texture_format_features(crate::offscreen::DEPTH_FORMAT).flags;
    [1, 2, 4, 8, 16]
        .into_iter()
        .filter(|&n| n == 1 || (colour.sample_count_supported(n) && depth.sample_count_supported(n)))
        .collect()
}

impl GpuContext {
    /// Opens an adapter as requested; fails with advice when there is none.
    pub fn new(request: &AdapterRequest) -> Result<GpuContext, RenderError> {
        // Native APIs first; OpenGL only when there is nothing else. An instance that includes
        // OpenGL opens EGL as it is made (probing displays, printing their noise), so that
        // instance is made only when it is needed.
        let instance_for = |backends: wgpu::Backends| {
            let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            descriptor.backends = backends;
            wgpu::Instance::new(descriptor)
        };
        let adapters = match wgpu::Backends::from_env() {
            Some(backends) => pollster::block_on(instance_for(backends).enumerate_adapters(backends)),
            None => {
                let primary = pollster::block_on(
                    instance_for(wgpu::Backends::PRIMARY).enumerate_adapters(wgpu::Backends::PRIMARY),
                );
                if primary.is_empty() {
                    pollster::block_on(instance_for(wgpu::Backends::all()).enumerate_adapters(wgpu::Backends::all()))
                } else {
                    primary
                }
            }
        };
        let names: Vec<String> = adapters.iter().map(|a| describe(&a.get_info())).collect();
        let adapter = match &request.name {
            Some(name) => {
                let wanted = name.to_ascii_lowercase();
                let mut matching: Vec<wgpu::Adapter> =
                    adapters.into_iter().filter(|a| a.get_info().name.to_ascii_lowercase().contains(&wanted)).collect();
                matching.sort_by_key(|a| rank(&a.get_info(), false));
                matching
                    .into_iter()
                    .next()
                    .ok_or_else(|| RenderError::AdapterNotFound { name: name.clone(), available: names })?
            }
            None => {
                let mut all = adapters;
                all.sort_by_key(|a| rank(&a.get_info(), request.prefer_cpu));
                all.into_iter().next().ok_or(RenderError::NoAdapter)?
            }
        };
        let limits = device_limits(&adapter);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("vena device"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(GpuContext::from_device(device, queue, &adapter))
    }

    /// Wraps a device made elsewhere (the window's), so the viewer and the command line share one renderer.
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, adapter: &wgpu::Adapter) -> GpuContext {
        // wgpu's default handler panics on any error; ours are checked where they can happen
        // (sizes before creating, error scopes around uploads), so the rest is logged, never fatal.
        let errors = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let kept = errors.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            eprintln!("vena: graphics error: {e}");
            if let Ok(mut kept) = kept.lock()
                && kept.len() < KEPT_ERRORS
            {
                kept.push(first_line(&e.to_string()));
            }
        }));
        GpuContext {
            device,
            queue,
            info: adapter.get_info(),
            sample_counts: sample_counts(adapter),
            errors,
            strict: true,
        }
    }

    /// For a device the window toolkit shares: it also carries the toolkit's own work (a surface
    /// reconfigured while the machine is loaded fails its idle wait, say), whose errors say
    /// nothing of the picture, so they are printed but fail no read-back.
    pub fn log_errors_only(mut self) -> GpuContext {
        self.strict = false;
        self
    }

    /// Fails with what the device reported since the last call, if it reported anything: the
    /// work submitted meanwhile cannot be trusted.
    pub fn take_errors(&self) -> Result<(), RenderError> {
        let taken = self.errors.lock().map(|mut e| std::mem::take(&mut *e)).unwrap_or_default();
        if taken.is_empty() || !self.strict { Ok(()) } else { Err(RenderError::Failed(taken.join("; "))) }
    }

    /// Refuses a sample count the adapter cannot draw with, naming the ones it can.
    pub fn check_samples(&self, samples: u32) -> Result<(), RenderError> {
        if self.sample_counts.contains(&samples) {
            Ok(())
        } else {
            Err(RenderError::Msaa { samples, allowed: self.sample_counts.clone(), adapter: self.info.name.clone() })
        }
    }

    /// Refuses a buffer larger than the device allows, before wgpu would fail on it.
    pub fn check_buffer(&self, what: &'static str, bytes: u64) -> Result<(), RenderError> {
        let max = self.device.limits().max_buffer_size;
        if bytes > max { Err(RenderError::TooLarge { what, bytes, max }) } else { Ok(()) }
    }

    /// Whether the adapter rasterises on the CPU (lavapipe, llvmpipe, WARP), where every sample
    /// and every triangle costs CPU time.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    pub fn describe(&self) -> String {
        describe(&self.info)
    }
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// Lower is better: real GPUs first (or CPU first for tests), native APIs before OpenGL.
fn rank(info: &wgpu::AdapterInfo, prefer_cpu: bool) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    let kind = if prefer_cpu && info.device_type == wgpu::DeviceType::Cpu { 0 } else { kind + u8::from(prefer_cpu) };
    let api = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    };
    (kind, api)
}

/// wgpu's errors run over several lines ("Validation Error\n\nCaused by: …"): the cause, on one.
fn first_line(message: &str) -> String {
    let lines: Vec<&str> = message.lines().map(str::trim).filter(|l| !l.is_empty() && *l != "Caused by:").collect();
    lines.iter().take(3).copied().collect::<Vec<_>>().join(": ")
}
