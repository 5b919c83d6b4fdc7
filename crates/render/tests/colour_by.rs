//! Colouring by a value per vertex on lavapipe: a sphere whose value is its height, in viridis,
//! is purple at the bottom and yellow at the top; integer labels in the categorical map each get
//! their own colour; NaN is grey; and a mesh without values ignores the setting.

mod common;

use vena_mesh::Mesh;
use vena_render::{ColourBy, ColourMap, GpuMesh, RenderOptions, ShadingMode};

fn picture(mesh: &Mesh, gpu: &GpuMesh, options: &RenderOptions) -> image::RgbaImage {
    common::render_uploaded(mesh, gpu, options)
}

/// Hue in degrees of an sRGB pixel.
fn hue(p: &image::Rgba<u8>) -> f32 {
    let [r, g, b] = [p[0], p[1], p[2]].map(|c| f32::from(c) / 255.0);
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let d = max - min;
    if d < 1e-3 {
        return 0.0;
    }
    let h = if max == r {
        ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        (b - r) / d + 2.0
    } else {
        (r - g) / d + 4.0
    };
    h * 60.0
}

fn options(map: ColourMap, range: [f32; 2]) -> RenderOptions {
    RenderOptions {
        size: [320, 320],
        // Ambient and diffuse only: no white highlight over the colours.
        shading: ShadingMode::Ambient,
        colour_by: Some(ColourBy { map, range }),
        background: vena_render::Background::Solid(vena_render::Srgb([0, 0, 0])),
        ..RenderOptions::default()
    }
}

#[test]
fn height_in_viridis_is_purple_at_the_bottom_and_yellow_at_the_top() {
    let ctx = common::ctx();
    let sphere = vena_mesh::samples::icosphere(4);
    let mut gpu = GpuMesh::upload(ctx, &sphere).unwrap();
    let heights: Vec<f32> = sphere.positions.iter().map(|p| p[1]).collect();
    gpu.set_scalars(ctx, &heights).unwrap();
    let img = picture(&sphere, &gpu, &options(ColourMap::Viridis, [-1.0, 1.0]));
    let (w, h) = img.dimensions();
    // Near the bottom and the top of the sphere, on its middle column.
    let column: Vec<(u32, &image::Rgba<u8>)> = (0..h).map(|y| (y, img.get_pixel(w / 2, y))).collect();
    let lit: Vec<&(u32, &image::Rgba<u8>)> = column.iter().filter(|(_, p)| p[0].max(p[1]).max(p[2]) > 60).collect();
    let (top, bottom) = (lit[lit.len() / 30].1, lit[lit.len() - 1 - lit.len() / 30].1);
    assert!((40.0..80.0).contains(&hue(top)), "top {top:?} (hue {}) is not yellow", hue(top));
    assert!((250.0..320.0).contains(&hue(bottom)), "bottom {bottom:?} (hue {}) is not purple", hue(bottom));
    // The same mesh without values, or with colouring off, is the material's red.
    let plain = picture(&sphere, &gpu, &RenderOptions { colour_by: None, ..options(ColourMap::Viridis, [-1.0, 1.0]) });
    let red = plain.get_pixel(w / 2, h / 2);
    assert!(red[0] > 2 * red[1].max(red[2]), "uncoloured {red:?}");
    let bare = GpuMesh::upload(ctx, &sphere).unwrap();
    assert_eq!(
        picture(&sphere, &bare, &options(ColourMap::Viridis, [-1.0, 1.0])),
        plain,
        "no values: the setting does nothing"
    );
}

#[test]
fn five_labels_give_five_colours_and_no_value_is_grey() {
    let ctx = common::ctx();
    let sphere = vena_mesh::samples::icosphere(4);
    let mut gpu = GpuMesh::upload(ctx, &sphere).unwrap();
    // Five bands by height, labels 0..4; the top cap has no value.
    let labels: Vec<f32> = sphere
        .positions
        .iter()
        .map(|p| if p[1] > 0.92 { f32::NAN } else { ((p[1] + 1.0) / 2.0 * 5.0).floor().min(4.0) })
        .collect();
    gpu.set_scalars(ctx, &labels).unwrap();
    let img = picture(&sphere, &gpu, &options(ColourMap::Categorical, [-0.5, 255.5]));
    let (w, h) = img.dimensions();
    let mut hues: Vec<i32> = Vec::new();
    for y in 0..h {
        let p = img.get_pixel(w / 2, y);
        if p[0].max(p[1]).max(p[2]) < 60 {
            continue;
        }
        let hue = hue(p).round() as i32;
        if hues.last().is_none_or(|&last| (last - hue).abs() > 12) {
            hues.push(hue);
        }
    }
    // Grey (no value) counts as hue 0 once, then the five labels, each a distinct colour.
    let distinct: std::collections::BTreeSet<i32> = hues.iter().map(|h| h / 10).collect();
    assert!(distinct.len() >= 5, "hues down the middle: {hues:?}");
    let top = (0..h).map(|y| img.get_pixel(w / 2, y)).find(|p| p[0].max(p[1]).max(p[2]) > 20).unwrap();
    assert!(top[0].abs_diff(top[1]) < 8 && top[1].abs_diff(top[2]) < 8, "no value is grey, not {top:?}");
}
