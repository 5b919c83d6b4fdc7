//! Levels of detail on lavapipe: drawn at the level whose error is under half a pixel, a large
//! vessel looks the same as drawn in full; the level follows the camera's distance.

mod common;

use glam::{Mat4, Vec3};
use vena_camera::{DEFAULT_FOV_Y_DEGREES, FrameCamera, Projection, StandardView};
use vena_mesh::Mesh;
use vena_mesh::subdivide::{Scheme, SubdivideOptions, subdivide};
use vena_render::{GpuMesh, LOD_PIXELS, RenderOptions};

fn fine(mesh: &Mesh, levels: u32) -> Mesh {
    subdivide(mesh, &SubdivideOptions { scheme: Scheme::Loop, levels, ..Default::default() }).unwrap()
}

/// The picture of `mesh` framed from `view` at 1280×720, at the level of detail chosen (or in
/// full), and the level drawn.
fn picture(mesh: &Mesh, gpu: &GpuMesh, view: StandardView, lod: bool) -> (image::RgbaImage, usize) {
    let options = RenderOptions { size: [1280, 720], lod, ..RenderOptions::default() };
    common::render_from(mesh, gpu, view, &options)
}

/// The share of pixels that differ by more than 32 (of 255) in any channel.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let off = a.pixels().zip(b.pixels()).filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 32)).count();
    off as f64 / f64::from(a.width() * a.height())
}

#[test]
fn large_vessels_drawn_at_their_level_of_detail_look_as_in_full() {
    let ctx = common::ctx();
    // The aneurysm (479 k triangles once subdivided) and the sample's neck veins (775 k, in groups).
    for (name, mesh) in
        [("aneurysm", fine(&common::aneurism(), 3)), ("neck veins", fine(&vena_mesh::samples::neck_veins(), 1))]
    {
        let levels = vena_mesh::lod::chain(&mesh, &vena_mesh::Cancel::never(), &vena_mesh::Progress::none()).unwrap();
        let mut gpu = GpuMesh::upload(ctx, &mesh).unwrap();
        gpu.set_levels(vena_render::Levels::make(ctx, &mesh, &levels).unwrap());
        assert_eq!(gpu.level_count(), levels.len());
        for view in [StandardView::Front, StandardView::Iso] {
            let (full, none) = picture(&mesh, &gpu, view, false);
            let (simpler, level) = picture(&mesh, &gpu, view, true);
            assert_eq!(none, 0, "lod off draws the model itself");
            assert!(level > 0, "{name}: a level of detail is drawn ({} levels)", levels.len());
            let share = differing(&full, &simpler);
            eprintln!(
                "{name} {view:?}: level {level} of {} ({} of {} triangles), {:.3} % of pixels differ by > 32",
                levels.len(),
                gpu.triangles_at(level),
                mesh.triangle_count(),
                share * 100.0
            );
            assert!(share <= 0.005, "{name} {view:?}: {:.3} % of pixels differ", share * 100.0);
        }
    }
}

#[test]
fn the_level_grows_coarser_as_the_camera_moves_away_and_finer_as_it_comes_close() {
    let ctx = common::ctx();
    let mesh = fine(&common::aneurism(), 3);
    let mut gpu = GpuMesh::upload(ctx, &mesh).unwrap();
    let levels = vena_mesh::lod::chain(&mesh, &vena_mesh::Cancel::never(), &vena_mesh::Progress::none()).unwrap();
    gpu.set_levels(vena_render::Levels::make(ctx, &mesh, &levels).unwrap());
    let b = mesh.bounds();
    let radius = b.size().length() * 0.5;
    let model = Mat4::from_translation(-b.center());
    let at = |distance: f32, orthographic: bool| {
        let projection = if orthographic {
            Projection::Orthographic { half_height: 0.5 * distance }
        } else {
            Projection::Perspective { fov_y: DEFAULT_FOV_Y_DEGREES.to_radians() }
        };
        let back = if orthographic { 3.0 * radius } else { distance };
        let camera = FrameCamera {
            view: Mat4::from_translation(Vec3::new(0.0, 0.0, -back)),
            projection: projection.matrix(16.0 / 9.0, 0.01 * radius, back + 10.0 * radius),
            orthographic,
        };
        gpu.level_for(model, &camera, 720, LOD_PIXELS)
    };
    // Perspective: the camera's distance from the centre; orthographic: the view's height (the
    // camera stays outside the model), both in radii.
    for (orthographic, steps) in [(false, [1.01, 1.1, 2.0, 8.0, 100.0]), (true, [0.01, 0.1, 1.0, 4.0, 100.0])] {
        let levels: Vec<usize> = steps.iter().map(|k| at(k * radius, orthographic)).collect();
        eprintln!("orthographic {orthographic}: levels {levels:?} at {steps:?} radii");
        assert!(levels.windows(2).all(|w| w[0] <= w[1]), "ortho {orthographic}: {levels:?}");
        assert!(levels[0] < levels[4], "ortho {orthographic}: close is finer than far: {levels:?}");
        assert_eq!(levels[4], gpu.level_count(), "far away, the coarsest");
    }
    assert_eq!(at(0.5 * radius, false), 0, "inside the model's sphere: in full");
}
