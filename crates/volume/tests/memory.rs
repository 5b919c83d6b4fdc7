//! Memory per voxel, counted by this binary's allocator: a volume's samples stay in their own
//! type (1 byte a voxel for 8-bit, 2 for 16-bit, scaled or not), rows of one value are kept as
//! one, and the surface step's grids take only the box that holds the surfaces. Before, every volume took 4 bytes a voxel for its
//! values and 2 for a grid of the whole volume.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use vena_volume::{SurfaceOptions, read_bytes, surface};

/// Counts what is held now and the most held at once; otherwise the system's allocator.
struct Counting;

static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// The only way to count a test's allocations; each method forwards to the system allocator.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = NOW.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        NOW.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now = NOW.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                NOW.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// A gzipped NRRD of `n`³ samples of `ty` (little-endian bytes from `sample`): `value` inside a
/// ball of radius `n / 10` at the centre, `background` elsewhere.
fn nrrd(n: usize, ty: &str, sample: impl Fn(bool) -> Vec<u8>) -> Vec<u8> {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    let (inside, outside) = (sample(true), sample(false));
    let c = n as f64 / 2.0;
    let r2 = (n as f64 / 10.0).powi(2);
    let mut row = Vec::with_capacity(n * inside.len());
    for k in 0..n {
        for j in 0..n {
            row.clear();
            let d2 = (j as f64 - c).powi(2) + (k as f64 - c).powi(2);
            for i in 0..n {
                row.extend_from_slice(if d2 + (i as f64 - c).powi(2) <= r2 { &inside } else { &outside });
            }
            gz.write_all(&row).unwrap();
        }
    }
    let mut out = format!(
        "NRRD0004\ntype: {ty}\ndimension: 3\nsizes: {n} {n} {n}\nspacings: 0.5 0.5 0.5\nencoding: gzip\nendian: little\n\n"
    )
    .into_bytes();
    out.extend(gz.finish().unwrap());
    out
}

/// The most bytes held at once (beyond what was held before) while `f` runs.
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = NOW.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed).saturating_sub(before))
}

/// What any read holds besides its samples: the 16 MiB block of file bytes being decoded, the
/// gzip stream's buffers, the ball's surfaces.
const FIXED: usize = 28 << 20;

#[test]
fn a_volume_takes_its_own_sample_size_a_voxel_and_the_surfaces_only_their_box() {
    // One test, so that no other test's allocations are counted.
    let n = 320;
    let voxels = n * n * n;
    let cases: [(&str, &str, Box<dyn Fn(bool) -> Vec<u8>>, usize); 3] = [
        ("unsigned 8-bit labels", "uchar", Box::new(|inside| vec![u8::from(inside)]), 1),
        (
            "signed 16-bit image",
            "short",
            Box::new(|inside| (if inside { 300i16 } else { -1000 }).to_le_bytes().to_vec()),
            2,
        ),
        ("float32 image", "float", Box::new(|inside| (if inside { 1.0f32 } else { 0.0 }).to_le_bytes().to_vec()), 4),
    ];
    for (what, ty, sample, bytes) in cases {
        let file = nrrd(n, ty, sample);
        let ((volume, made), peak) = peak_of(|| {
            let volume = read_bytes(&file, Path::new("ball.nrrd")).unwrap();
            let made = surface(&volume, &SurfaceOptions { smooth: 2, ..Default::default() }).unwrap();
            (volume, made)
        });
        assert_eq!(volume.values.bytes_per_voxel(), bytes, "{what}");
        // The rows outside the ball hold one value each: kept as one.
        assert!(volume.values.bytes() < voxels * bytes / 8, "{what}: {} bytes", volume.values.bytes());
        assert_eq!(made.labels.len(), 1, "{what}: one surface");
        assert!(made.mesh.triangle_count() > 10_000, "{what}: the ball's surface");
        let budget = bytes * voxels + FIXED;
        assert!(
            peak <= budget,
            "{what}: {:.1} MB at the peak, more than {bytes} byte(s) a voxel and {} MiB ({:.1} MB)",
            peak as f64 / 1e6,
            FIXED >> 20,
            budget as f64 / 1e6
        );
        // Every value reads back as the file has it.
        let centre = n / 2 + n * (n / 2 + n * (n / 2));
        let want = match ty {
            "short" => [300.0, -1000.0],
            _ => [1.0, 0.0],
        };
        assert_eq!([volume.values.get(centre), volume.values.get(0)], want, "{what}");
    }
}
