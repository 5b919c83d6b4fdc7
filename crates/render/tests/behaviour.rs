//! What the shading modes must do, measured on the pictures rather than compared with goldens.

mod common;

use image::RgbaImage;
use vena_camera::StandardView;
use vena_mesh::Mesh;
use vena_render::{Background, RenderOptions, ShadingMode, Srgb};

fn sphere(level: u32) -> Mesh {
    vena_mesh::samples::icosphere(level)
}

fn brightest(image: &RgbaImage) -> (u32, u32, f32) {
    image.enumerate_pixels().map(|(x, y, p)| (x, y, common::luma(p))).max_by(|a, b| a.2.total_cmp(&b.2)).unwrap()
}

/// The whitest value any pixel reaches: a highlight adds white to the red surface.
fn highlight(image: &RgbaImage) -> u8 {
    image.pixels().map(|p| p[0].min(p[1]).min(p[2])).max().unwrap()
}

#[test]
fn headlight_makes_the_centre_brightest() {
    let mesh = sphere(4);
    for mode in &ShadingMode::NUMBERED[1..] {
        let image = common::render(&mesh, &common::options(256, *mode));
        let (x, y, _) = brightest(&image);
        let d = ((x as f32 - 127.5).powi(2) + (y as f32 - 127.5).powi(2)).sqrt();
        assert!(d < 20.0, "{mode:?}: brightest pixel at ({x}, {y}), {d:.0} px from the centre");
    }
}

#[test]
fn only_modes_with_specular_have_a_highlight() {
    let mesh = sphere(4);
    for mode in ShadingMode::NUMBERED {
        let h = highlight(&common::render(&mesh, &common::options(256, mode)));
        match mode {
            ShadingMode::Gouraud | ShadingMode::BlinnPhong | ShadingMode::Phong => {
                assert!(h > 90, "{mode:?} should show a white highlight (whitest {h})")
            }
            _ => assert!(h < 40, "{mode:?} has no specular term, yet reaches {h}"),
        }
    }
}

/// Mean brightness of the sphere's pixels in a ring near its outline, where light grazes.
fn silhouette_brightness(image: &RgbaImage) -> f32 {
    let lit: Vec<(u32, u32)> = image.enumerate_pixels().filter(|(_, _, p)| p[0] > 0).map(|(x, y, _)| (x, y)).collect();
    let r =
        lit.iter().map(|(x, y)| ((*x as f32 - 127.5).powi(2) + (*y as f32 - 127.5).powi(2)).sqrt()).fold(0.0, f32::max);
    let ring: Vec<f32> = image
        .enumerate_pixels()
        .filter(|(x, y, _)| {
            let d = ((*x as f32 - 127.5).powi(2) + (*y as f32 - 127.5).powi(2)).sqrt();
            d > r * 0.9 && d < r * 0.97
        })
        .map(|(_, _, p)| common::luma(p))
        .collect();
    ring.iter().sum::<f32>() / ring.len() as f32
}

#[test]
fn ambient_lifts_the_silhouette() {
    let mesh = sphere(4);
    let diffuse = silhouette_brightness(&common::render(&mesh, &common::options(256, ShadingMode::Diffuse)));
    let ambient = silhouette_brightness(&common::render(&mesh, &common::options(256, ShadingMode::Ambient)));
    assert!(ambient > diffuse + 2.0, "ambient {ambient} vs diffuse {diffuse} at the silhouette");
}

#[test]
fn per_vertex_and_per_fragment_diffuse_differ_on_coarse_meshes_only() {
    let difference = |level| {
        let mesh = sphere(level);
        let vertex = common::render(&mesh, &common::options(256, ShadingMode::DiffuseVertex));
        let fragment = common::render(&mesh, &common::options(256, ShadingMode::Diffuse));
        common::mean_difference(&vertex, &fragment)
    };
    let (coarse, fine) = (difference(1), difference(5));
    assert!(coarse > 0.3, "on 80 triangles interpolating colours or normals must show: {coarse}");
    assert!(fine < 0.1, "on 20,480 triangles the two agree: {fine}");
    assert!(coarse > 5.0 * fine, "coarse {coarse}, fine {fine}");
}

/// The pixels that are not background, as a bounding box and a count.
fn footprint(image: &RgbaImage) -> Option<(u32, u32, u32, u32, usize)> {
    let mut b: Option<(u32, u32, u32, u32, usize)> = None;
    for (x, y, p) in image.enumerate_pixels() {
        if p[0] > 0 || p[1] > 0 || p[2] > 0 {
            let e = b.get_or_insert((x, y, x, y, 0));
            *e = (e.0.min(x), e.1.min(y), e.2.max(x), e.3.max(y), e.4 + 1);
        }
    }
    b
}

#[test]
fn framed_models_fit_every_standard_view() {
    let models = [("sample", vena_mesh::samples::neck_veins_with_voxel(3.0)), ("aneurysm", common::aneurism())];
    for (name, mesh) in &models {
        let mut best = 0.0f32;
        for view in StandardView::ALL {
            for ortho in [false, true] {
                for size in [[240u32, 160u32], [160, 240]] {
                    let options = RenderOptions { size, ..common::options(200, ShadingMode::Ambient) };
                    let image = common::render_oriented(mesh, &options, view.orientation(), ortho);
                    let (x0, y0, x1, y1, count) = footprint(&image).expect("the model is visible");
                    let what = format!("{name}, {view:?}, ortho {ortho}, {size:?}: box ({x0},{y0})–({x1},{y1})");
                    assert!(x0 > 0 && y0 > 0 && x1 < size[0] - 1 && y1 < size[1] - 1, "{what} touches the border");
                    // The bounding sphere fills the smaller side; a model seen along its longest axis
                    // covers less of it, but never little.
                    let extent = (x1 - x0 + 1).max(y1 - y0 + 1) as f32 / size[0].min(size[1]) as f32;
                    assert!(extent > 0.35, "{what}: the model fills too little of the view ({extent:.2})");
                    best = best.max(extent);
                    assert!(count > 200, "{what}: only {count} pixels");
                }
            }
        }
        assert!(best > 0.6, "{name}: no standard view shows the model large ({best:.2} of the view at best)");
    }
}

#[test]
fn reversed_winding_renders_like_the_original() {
    let dir = tempfile::tempdir().unwrap();
    let source = std::fs::read_to_string(common::corpus_file("vascular/aneurisk_C0015_ica_vampy.obj")).unwrap();
    let reversed: String = source
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(rest) => {
                let mut c: Vec<&str> = rest.split_whitespace().collect();
                c[1..].reverse();
                format!("f {}\n", c.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect();
    let path = dir.path().join("reversed.obj");
    std::fs::write(&path, reversed).unwrap();
    let original = vena_mesh::load(common::corpus_file("vascular/aneurisk_C0015_ica_vampy.obj")).unwrap();
    let fixed = vena_mesh::load(&path).unwrap();
    for mode in [ShadingMode::Gouraud, ShadingMode::Phong] {
        let a = common::render(&original, &common::options(256, mode));
        let b = common::render(&fixed, &common::options(256, mode));
        let d = common::mean_difference(&a, &b);
        assert!(d < 0.02, "{mode:?}: the fixed file renders differently ({d})");
    }
}

#[test]
fn readback_of_odd_sizes_is_exact() {
    let mesh = sphere(3);
    let top = Srgb([0, 40, 200]);
    let bottom = Srgb([200, 40, 0]);
    let options = RenderOptions {
        size: [301, 199],
        background: Background::Gradient { top, bottom },
        ..RenderOptions::default()
    };
    let image = common::render(&mesh, &options);
    assert_eq!(image.dimensions(), (301, 199));
    // Rows are not sheared by the 256-byte row padding: both ends of every row are the same
    // background colour, the gradient runs from top to bottom, and the sphere sits in the middle.
    for y in 0..199 {
        assert_eq!(image.get_pixel(0, y), image.get_pixel(300, y), "row {y}");
    }
    assert!(image.get_pixel(0, 0)[2] > 150 && image.get_pixel(0, 198)[0] > 150);
    let (x0, y0, x1, y1, _) = {
        let bg = |x: u32, y: u32| image.get_pixel(x, y) == image.get_pixel(0, y);
        let mut b = (u32::MAX, u32::MAX, 0, 0, 0);
        for y in 0..199 {
            for x in 0..301 {
                if !bg(x, y) {
                    b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y), 0);
                }
            }
        }
        b
    };
    let (cx, cy) = ((x0 + x1) as f32 / 2.0, (y0 + y1) as f32 / 2.0);
    assert!((cx - 150.0).abs() < 2.0 && (cy - 99.0).abs() < 2.0, "sphere centred at ({cx}, {cy})");
}

#[test]
fn blit_copies_pixels_exactly_at_an_offset_and_scales_by_two() {
    let ctx = common::ctx();
    let mesh = sphere(3);
    let options = RenderOptions { size: [97, 61], ..common::options(97, ShadingMode::Phong) };
    let picture = common::render(&mesh, &options);
    // Upload the picture as the source, copy it into a larger target at (13, 7).
    let source = vena_render::OffscreenTarget::new(ctx, [97, 61], 1).unwrap();
    ctx.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &source.resolved,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        picture.as_raw(),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(97 * 4), rows_per_image: Some(61) },
        wgpu::Extent3d { width: 97, height: 61, depth_or_array_layers: 1 },
    );
    for scale in [1u32, 2] {
        let target = vena_render::OffscreenTarget::new(ctx, [256, 160], 1).unwrap();
        let blit = vena_render::Blit::new(ctx, wgpu::TextureFormat::Rgba8Unorm);
        let bind = blit.bind(ctx, &source.display_view);
        blit.set_origin(&ctx.queue, [13, 7], scale);
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.display_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_viewport(13.0, 7.0, 97.0 * scale as f32, 61.0 * scale as f32, 0.0, 1.0);
            blit.draw(&mut pass, &bind);
        }
        ctx.queue.submit([encoder.finish()]);
        let out = target.read(ctx).unwrap();
        for y in 0..61 * scale {
            for x in 0..97 * scale {
                assert_eq!(
                    out.get_pixel(13 + x, 7 + y),
                    picture.get_pixel(x / scale, y / scale),
                    "scale {scale}, pixel ({x}, {y})"
                );
            }
        }
        assert_eq!(out.get_pixel(12, 7)[0], 255, "nothing is drawn outside the viewport");
    }
}
