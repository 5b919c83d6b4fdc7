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

/// `big` (a picture `factor` times the size across) averaged over each block of `factor`² pixels,
/// in linear light: the supersampled picture every anti-aliasing mode approximates.
fn box_down(big: &image::RgbaImage, factor: u32) -> Vec<[f32; 3]> {
    let to_linear = |c: u8| {
        let c = f32::from(c) / 255.0;
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    };
    let (w, h) = (big.width() / factor, big.height() / factor);
    let mut out = vec![[0.0f32; 3]; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0.0f32; 3];
            for dy in 0..factor {
                for dx in 0..factor {
                    let p = big.get_pixel(x * factor + dx, y * factor + dy);
                    for (s, &c) in sum.iter_mut().zip(&p.0[..3]) {
                        *s += to_linear(c);
                    }
                }
            }
            out[(y * w + x) as usize] = sum.map(|s| s / (factor * factor) as f32);
        }
    }
    out
}

#[test]
fn jittered_pictures_averaged_come_closer_to_supersampling_than_fxaa() {
    let size = 200;
    let render = |aa, size| {
        let options = RenderOptions {
            size: [size, size],
            shading: ShadingMode::BlinnPhong,
            background: Background::Solid(Srgb([0, 0, 0])),
            aa,
            // One level at every size, so that only the sampling differs.
            lod: false,
            ..RenderOptions::default()
        };
        common::render(&common::aneurism(), &options)
    };
    let reference = box_down(&render(AntiAliasing::Off, size * 6), 6);
    // The mean difference from the supersampled picture, in 1/255 of linear light, over the
    // pixels where the three pictures are not all alike (the edges).
    let pictures =
        [AntiAliasing::Off, AntiAliasing::Fxaa, AntiAliasing::Accumulate].map(|aa| box_down(&render(aa, size), 1));
    let edge = |i: usize| pictures.iter().any(|p| (0..3).any(|c| (p[i][c] - reference[i][c]).abs() > 2.0 / 255.0));
    let edges: Vec<usize> = (0..reference.len()).filter(|&i| edge(i)).collect();
    assert!(edges.len() > 500, "the aneurysm has edges: {}", edges.len());
    let error = |p: &Vec<[f32; 3]>| {
        edges.iter().map(|&i| (0..3).map(|c| (p[i][c] - reference[i][c]).abs()).sum::<f32>()).sum::<f32>() * 255.0
            / (3 * edges.len()) as f32
    };
    let [off, fxaa, accumulated] = [error(&pictures[0]), error(&pictures[1]), error(&pictures[2])];
    eprintln!(
        "mean difference from 36× supersampling at edges: none {off:.2}, FXAA {fxaa:.2}, accumulated {accumulated:.2}"
    );
    // FXAA is further from it than no anti-aliasing (it blurs along the edges it finds).
    assert!(accumulated < 0.6 * off.min(fxaa), "none {off:.2}, FXAA {fxaa:.2}, accumulated {accumulated:.2}");
    // Hard steps between neighbouring pixels (the staircase of a silhouette): as few as the
    // supersampled picture has, or fewer than no anti-aliasing; FXAA has fewer than either, as it
    // blurs edges that are sharp in the supersampled picture too.
    let to_srgb = |c: f32| if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 } * 255.0;
    let steps = |p: &Vec<[f32; 3]>| {
        let l = |i: usize| 0.299 * to_srgb(p[i][0]) + 0.587 * to_srgb(p[i][1]) + 0.114 * to_srgb(p[i][2]);
        let s = size as usize;
        (0..s)
            .flat_map(|y| (1..s).map(move |x| (y, x)))
            .filter(|&(y, x)| (l(y * s + x) - l(y * s + x - 1)).abs() > 24.0)
            .count()
    };
    let [none, post, mean] = [steps(&pictures[0]), steps(&pictures[1]), steps(&pictures[2])];
    let exact = steps(&reference);
    eprintln!("hard steps: supersampled {exact}, none {none}, FXAA {post}, accumulated {mean}");
    assert!(
        mean <= exact + exact / 5 && mean < none,
        "hard steps: supersampled {exact}, none {none}, accumulated {mean}"
    );
}

#[test]
fn a_jitter_of_one_pixel_moves_the_picture_by_one_pixel() {
    // So the fractions of a pixel that accumulation moves each picture by are what they say.
    let options = |jitter| RenderOptions {
        size: [96, 96],
        background: Background::Solid(Srgb([0, 0, 0])),
        aa: AntiAliasing::Off,
        jitter,
        ..RenderOptions::default()
    };
    let mesh = common::aneurism();
    let still = common::render(&mesh, &options([0.0, 0.0]));
    for (jitter, (dx, dy)) in [([1.0, 0.0], (1, 0)), ([0.0, 1.0], (0, 1))] {
        let moved = common::render(&mesh, &options(jitter));
        assert!(moved != still, "{jitter:?} moves the picture");
        let mut differ = 0;
        for y in 0..95 {
            for x in 0..95 {
                let a = still.get_pixel(x, y);
                let b = moved.get_pixel(x + dx, y + dy);
                differ += usize::from(a.0.iter().zip(&b.0).any(|(p, q)| p.abs_diff(*q) > 2));
            }
        }
        assert!(differ < 30, "{jitter:?}: {differ} pixels are not the picture moved by ({dx}, {dy})");
    }
}
