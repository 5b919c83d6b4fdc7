//! Each anti-aliasing mode on lavapipe: a golden image each, FXAA measured against no
//! anti-aliasing and 4× MSAA, and what automatic means on a software rasteriser.

mod common;

use vena_render::{AntiAliasing, Background, RenderOptions, ShadingMode, Srgb};

fn aneurysm(aa: AntiAliasing, size: u32) -> image::RgbaImage {
    let options = RenderOptions {
        size: [size, size],
        shading: ShadingMode::BlinnPhong,
        background: Background::Solid(Srgb([0, 0, 0])),
        aa,
        ..RenderOptions::default()
    };
    common::render(&common::aneurism(), &options)
}

fn luma(p: &image::Rgba<u8>) -> f32 {
    0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])
}

#[test]
fn golden_aneurysm_in_every_anti_aliasing_mode() {
    for aa in [AntiAliasing::Msaa, AntiAliasing::Fxaa, AntiAliasing::Off] {
        common::check_golden(&format!("aneurysm_aa_{}", aa.name()), &aneurysm(aa, 256));
    }
}

#[test]
fn fxaa_smooths_the_steps_of_edges_and_leaves_flat_areas_alone() {
    let size = 320;
    let (off, fxaa, msaa) =
        (aneurysm(AntiAliasing::Off, size), aneurysm(AntiAliasing::Fxaa, size), aneurysm(AntiAliasing::Msaa, size));
    // Fewer hard steps between neighbouring pixels (the staircase of a silhouette).
    let steps = |a: &image::RgbaImage| {
        let mut n = 0;
        for y in 0..size {
            for x in 1..size {
                n += usize::from((luma(a.get_pixel(x, y)) - luma(a.get_pixel(x - 1, y))).abs() > 24.0);
            }
        }
        n
    };
    let (none, post, multi) = (steps(&off), steps(&fxaa), steps(&msaa));
    eprintln!("hard steps: none {none}, FXAA {post}, MSAA {multi}");
    assert!(post * 10 < none * 8 && multi * 10 < none * 8, "hard steps: none {none}, FXAA {post}, MSAA {multi}");
    // Where the neighbourhood is flat there is no edge to smooth: those pixels are copied exactly.
    let (mut flat, mut kept) = (0, 0);
    for y in 1..size - 1 {
        for x in 1..size - 1 {
            let around: Vec<f32> = [(0, 0), (-1, -1), (1, -1), (-1, 1), (1, 1)]
                .iter()
                .map(|(dx, dy)| luma(off.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32)) / 255.0)
                .collect();
            let (lo, hi) = around.iter().fold((f32::MAX, f32::MIN), |(l, h), &v| (l.min(v), h.max(v)));
            if hi - lo < 0.02 {
                flat += 1;
                kept += usize::from(off.get_pixel(x, y) == fxaa.get_pixel(x, y));
            }
        }
    }
    assert!(flat > 50_000, "most of the picture is flat: {flat}");
    assert_eq!(kept, flat, "flat pixels are left as drawn");
}

#[test]
fn automatic_is_fxaa_on_a_software_rasteriser_and_msaa_on_a_gpu() {
    let auto = RenderOptions::default();
    assert_eq!(auto.aa, AntiAliasing::Auto, "the default");
    assert_eq!((auto.anti_aliasing(true), auto.sample_count(true)), (AntiAliasing::Fxaa, 1));
    assert_eq!((auto.anti_aliasing(false), auto.sample_count(false)), (AntiAliasing::Msaa, 4));
    let one = RenderOptions { aa: AntiAliasing::Msaa, msaa: 1, ..RenderOptions::default() };
    assert_eq!(one.anti_aliasing(false), AntiAliasing::Off, "one sample is no anti-aliasing");
    assert!(common::ctx().is_software(), "the tests run on lavapipe");
    assert!(aneurysm(AntiAliasing::Auto, 128) == aneurysm(AntiAliasing::Fxaa, 128), "automatic draws FXAA here");
}
