//! Golden images: the real aneurysm model and a sphere in every shading mode, 256 × 256 on lavapipe.

mod common;

use vena_render::{RenderOptions, ShadingMode};

#[test]
fn aneurysm_in_every_shading_mode() {
    let mesh = common::aneurism();
    for mode in ShadingMode::ALL {
        // The default background (a gradient) is part of these pictures.
        let options = RenderOptions { size: [256, 256], shading: mode, ..RenderOptions::default() };
        common::check_golden(&format!("aneurysm_{}", mode.name()), &common::render(&mesh, &options));
    }
}

#[test]
fn sphere_in_every_shading_mode() {
    let mesh = vena_mesh::samples::icosphere(2);
    for mode in ShadingMode::ALL {
        common::check_golden(&format!("sphere_{}", mode.name()), &common::render(&mesh, &common::options(256, mode)));
    }
}

#[test]
fn wireframe_over_the_clipped_artery() {
    let mesh = vena_mesh::load(common::shared_file("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl")).unwrap();
    let options = RenderOptions { size: [256, 256], wireframe: true, ..RenderOptions::default() };
    let image = common::render_oriented(&mesh, &options, vena_camera::StandardView::Iso.orientation(), true);
    common::check_golden("clip_wireframe_iso_ortho", &image);
}
