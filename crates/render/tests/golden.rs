//! Golden images: the real aneurysm model and a sphere in every shading mode, and the aneurysm
//! subdivided once by each scheme, 256 × 256 on lavapipe.

mod common;

use vena_render::{AntiAliasing, RenderOptions, ShadingMode};

#[test]
fn aneurysm_in_every_shading_mode() {
    let mesh = common::aneurism();
    for mode in ShadingMode::ALL {
        // The default background (a gradient) is part of these pictures.
        let options =
            RenderOptions { size: [256, 256], shading: mode, aa: AntiAliasing::Msaa, ..RenderOptions::default() };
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
    let mesh = vena_mesh::load(common::corpus_file("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl")).unwrap();
    let options =
        RenderOptions { size: [256, 256], wireframe: true, aa: AntiAliasing::Msaa, ..RenderOptions::default() };
    let image = common::render_oriented(&mesh, &options, vena_camera::StandardView::Iso.orientation(), true);
    common::check_golden("clip_wireframe_iso_ortho", &image);
}

/// How much the shading jumps between neighbouring pixels of the model: the mean absolute
/// difference of each pixel's luma from its four neighbours', over pixels whose neighbours are all
/// on the model (black is the background). Facets make it large; a smooth surface small.
fn shading_roughness(image: &image::RgbaImage) -> f64 {
    let (w, h) = image.dimensions();
    let on = |x: u32, y: u32| image.get_pixel(x, y).0[..3].iter().any(|&c| c > 0);
    let (mut sum, mut n) = (0.0f64, 0u32);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let around = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)];
            if !on(x, y) || !around.iter().all(|&(a, b)| on(a, b)) {
                continue;
            }
            let mean = around.iter().map(|&(a, b)| common::luma(image.get_pixel(a, b))).sum::<f32>() / 4.0;
            sum += f64::from((common::luma(image.get_pixel(x, y)) - mean).abs());
            n += 1;
        }
    }
    assert!(n > 1000, "the model covers too little of the picture ({n} pixels)");
    sum / f64::from(n)
}

#[test]
fn subdivided_aneurysm_looks_smoother() {
    use vena_mesh::subdivide::{Scheme, SubdivideOptions, subdivide};
    let mesh = common::aneurism();
    // Flat shading shows every facet, so it shows what subdivision smooths.
    let options = common::options(256, ShadingMode::Flat);
    let before = shading_roughness(&common::render(&mesh, &options));
    for scheme in [Scheme::Loop, Scheme::Original] {
        let smooth = subdivide(&mesh, &SubdivideOptions { scheme, levels: 1, ..Default::default() }).unwrap();
        let image = common::render(&smooth, &options);
        common::check_golden(&format!("aneurysm_{}1_flat", scheme.name()), &image);
        let after = shading_roughness(&image);
        assert!(after < before * 0.85, "{}: roughness {after:.3} is not well below {before:.3}", scheme.name());
        eprintln!("{}: shading roughness {before:.3} → {after:.3}", scheme.name());
    }
}

#[test]
fn aneurysm_coloured_cut_and_transparent() {
    let mesh = common::aneurism();
    let ctx = common::ctx();
    let base = RenderOptions { size: [256, 256], aa: AntiAliasing::Msaa, ..RenderOptions::default() };
    // Mean curvature in viridis, over the robust range.
    let curvature = vena_mesh::fields::curvatures(&mesh).0;
    let (colour_by, _) =
        vena_render::ColourBy::automatic(&curvature, false, Some(vena_render::ColourMap::Viridis)).unwrap();
    let mut gpu = vena_render::GpuMesh::upload(ctx, &mesh).unwrap();
    gpu.set_scalars(ctx, &curvature).unwrap();
    let options = RenderOptions { colour_by: Some(colour_by), ..base.clone() };
    common::check_golden("aneurysm_curvature_viridis", &common::render_uploaded(&mesh, &gpu, &options));
    // Cut across z a little past its centre, the lower part kept: the sac opens and the inside of
    // its wall shows.
    let b = mesh.bounds();
    let point = b.center() + glam::Vec3::Z * (0.15 * b.size().z);
    let clip = vena_render::ClipPlane { point: point.to_array(), normal: [0.0, 0.0, -1.0] };
    let clipped = common::render(&mesh, &RenderOptions { clip: Some(clip), ..base.clone() });
    common::check_golden("aneurysm_clipped", &clipped);
    // Half transparent: the far wall shows through the near one.
    let glass = common::render(&mesh, &RenderOptions { opacity: 0.5, ..base });
    common::check_golden("aneurysm_transparent", &glass);
}
