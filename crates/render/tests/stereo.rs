//! Stereo on lavapipe: every mode against the eyes' own renders, pixel for pixel, and golden
//! images of the real aneurysm model in each mode.

mod common;

use image::RgbaImage;
use vena_render::{AntiAliasing, RenderOptions, Stereo, StereoMode};

fn options(size: [u32; 2], mode: StereoMode, separation: Option<f32>) -> RenderOptions {
    RenderOptions {
        size,
        stereo: Stereo {
            mode,
            rig: vena_camera::RigParams { eye_separation: separation, convergence: None },
            ..Stereo::default()
        },
        aa: AntiAliasing::Msaa,
        ..RenderOptions::default()
    }
}

fn with(options: &RenderOptions, change: impl FnOnce(&mut Stereo)) -> RenderOptions {
    let mut o = options.clone();
    change(&mut o.stereo);
    o
}

/// A separation large enough that the eyes differ visibly at these sizes.
fn separation(mesh: &vena_mesh::Mesh) -> Option<f32> {
    Some(mesh.bounds().bounding_sphere().1 * 0.3)
}

fn differing_pixels(a: &RgbaImage, b: &RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
}

/// The left and right eye alone, at `size`, framed for `aspect`.
fn eye_pictures(mesh: &vena_mesh::Mesh, base: &RenderOptions, size: [u32; 2], aspect: f32) -> (RgbaImage, RgbaImage) {
    let eye = |mode| {
        let o = RenderOptions { size, ..with(base, |s| s.mode = mode) };
        common::render_stereo_with_aspect(mesh, &o, aspect)
    };
    (eye(StereoMode::Left), eye(StereoMode::Right))
}

#[test]
fn with_no_separation_both_eyes_are_the_mono_picture() {
    let mesh = common::aneurism();
    let size = [120, 90];
    let mono = common::render_stereo(&mesh, &options(size, StereoMode::Mono, None));
    for mode in StereoMode::ALL {
        let o = options(size, mode, Some(0.0));
        let picture = common::render_stereo(&mesh, &o);
        match mode {
            // Colours mixed by the matrices: not the mono picture, but the same shape.
            StereoMode::AnaglyphDubois => assert_dubois(&picture, &mono, &mono),
            StereoMode::SideBySide | StereoMode::SideBySideHalf => {
                let half = mode.eye_size(size)[0];
                let (l, r) = (
                    image::imageops::crop_imm(&picture, 0, 0, half, size[1]),
                    image::imageops::crop_imm(&picture, half, 0, half, size[1]),
                );
                assert_eq!(l.to_image(), r.to_image(), "{mode:?}: both halves the same picture");
            }
            StereoMode::TopBottom | StereoMode::TopBottomHalf => {
                let half = mode.eye_size(size)[1];
                let (t, b) = (
                    image::imageops::crop_imm(&picture, 0, 0, size[0], half),
                    image::imageops::crop_imm(&picture, 0, half, size[0], half),
                );
                assert_eq!(t.to_image(), b.to_image(), "{mode:?}: both halves the same picture");
            }
            _ => assert_eq!(differing_pixels(&picture, &mono), 0, "{mode:?} with separation 0 is the mono picture"),
        }
    }
}

/// Each pixel of a Dubois anaglyph is Dubois' matrices (2001, red–cyan; rows are the output's r,
/// g, b) applied to the two eyes' pixels in linear light, clamped and encoded as sRGB again.
fn assert_dubois(picture: &RgbaImage, left: &RgbaImage, right: &RgbaImage) {
    const ML: [[f32; 3]; 3] = [[0.456, 0.500, 0.176], [-0.040, -0.038, -0.016], [-0.015, -0.021, -0.005]];
    const MR: [[f32; 3]; 3] = [[-0.043, -0.088, -0.002], [0.378, 0.734, -0.018], [-0.072, -0.113, 1.226]];
    let linear = |c: u8| {
        let c = f32::from(c) / 255.0;
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    };
    let encode = |x: f32| {
        let x = x.clamp(0.0, 1.0);
        let s = if x <= 0.003_130_8 { x * 12.92 } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0).round()
    };
    let mut worst = 0.0f32;
    for ((p, l), r) in picture.pixels().zip(left.pixels()).zip(right.pixels()) {
        let (l, r) = ([0, 1, 2].map(|k| linear(l[k])), [0, 1, 2].map(|k| linear(r[k])));
        for row in 0..3 {
            let v: f32 = (0..3).map(|k| ML[row][k] * l[k] + MR[row][k] * r[k]).sum();
            worst = worst.max((encode(v) - f32::from(p[row])).abs());
        }
    }
    // One step of 8-bit rounding on each side of the sRGB encoding.
    assert!(worst <= 2.0, "a Dubois pixel is {worst}/255 off the matrices' value");
}

#[test]
fn dubois_anaglyph_mixes_the_eyes_with_dubois_matrices() {
    let mesh = common::aneurism();
    let size = [96, 72];
    let base = options(size, StereoMode::Mono, separation(&mesh));
    let (left, right) = eye_pictures(&mesh, &base, size, size[0] as f32 / size[1] as f32);
    assert!(differing_pixels(&left, &right) > 200, "the eyes must differ for this test to mean anything");
    let picture = common::render_stereo(&mesh, &with(&base, |s| s.mode = StereoMode::AnaglyphDubois));
    assert_dubois(&picture, &left, &right);
    // Known colours: the background's grey goes to a red–cyan pair, not to itself.
    let mono = common::render_stereo(&mesh, &base);
    assert!(differing_pixels(&picture, &mono) > 0);
}

#[test]
fn interlaced_modes_take_each_pixel_from_the_eye_its_screen_parity_names() {
    let mesh = common::aneurism();
    let size = [121, 91];
    let base = options(size, StereoMode::Mono, separation(&mesh));
    let (left, right) = eye_pictures(&mesh, &base, size, size[0] as f32 / size[1] as f32);
    assert!(differing_pixels(&left, &right) > 200, "the eyes must differ for this test to mean anything");
    type LeftAt = fn(i32, i32) -> bool;
    let parity_rules: [(StereoMode, LeftAt); 3] = [
        (StereoMode::RowInterlaced, |_, y| y % 2 == 0),
        (StereoMode::ColumnInterlaced, |x, _| x % 2 == 0),
        (StereoMode::Checkerboard, |x, y| (x + y) % 2 == 0),
    ];
    for (mode, left_at) in parity_rules {
        for offset in [[0, 0], [0, 1], [1, 0], [3, -5], [-1, -1]] {
            let o = with(&base, |s| {
                s.mode = mode;
                s.screen_offset = offset;
            });
            let picture = common::render_stereo(&mesh, &o);
            for (x, y, p) in picture.enumerate_pixels() {
                let (sx, sy) = (x as i32 + offset[0], y as i32 + offset[1]);
                let expected = if left_at(sx.rem_euclid(2), sy.rem_euclid(2)) {
                    left.get_pixel(x, y)
                } else {
                    right.get_pixel(x, y)
                };
                assert_eq!(p, expected, "{mode:?} offset {offset:?} at ({x}, {y})");
            }
            // Swapping the eyes and a negative separation both give each eye the other's pixels.
            let swapped = common::render_stereo(&mesh, &with(&o, |s| s.swap_eyes = true));
            let negative =
                common::render_stereo(&mesh, &with(&o, |s| s.rig.eye_separation = s.rig.eye_separation.map(|v| -v)));
            assert_eq!(swapped, negative, "{mode:?}: negative separation is swapped eyes");
            let shifted = common::render_stereo(
                &mesh,
                &with(&o, |s| match mode {
                    StereoMode::RowInterlaced => s.screen_offset[1] += 1,
                    _ => s.screen_offset[0] += 1,
                }),
            );
            assert_eq!(swapped, shifted, "{mode:?}: one pixel further on the screen swaps the eyes");
            assert!(differing_pixels(&picture, &swapped) > 100);
        }
    }
}

#[test]
fn anaglyph_takes_red_from_the_left_eye_and_green_and_blue_from_the_right() {
    let mesh = common::aneurism();
    let size = [100, 80];
    let base = options(size, StereoMode::Anaglyph, separation(&mesh));
    let (left, right) = eye_pictures(&mesh, &base, size, 1.25);
    let picture = common::render_stereo(&mesh, &base);
    for (x, y, p) in picture.enumerate_pixels() {
        let (l, r) = (left.get_pixel(x, y), right.get_pixel(x, y));
        assert_eq!(p.0, [l[0], r[1], r[2], 255], "at ({x}, {y})");
    }
    // Dubois: mostly red from the left eye, cyan from the right; a red model stays red in the
    // red channel and its colour shows in both lenses' channels where the eyes agree.
    let dubois = common::render_stereo(&mesh, &with(&base, |s| s.mode = StereoMode::AnaglyphDubois));
    let centre = dubois.get_pixel(50, 40);
    assert!(centre[0] > centre[1] && centre[0] > centre[2], "the red vessel stays red: {centre:?}");
    let background = dubois.get_pixel(2, 2);
    let (l, r) = (left.get_pixel(2, 2), right.get_pixel(2, 2));
    assert_eq!(l, r);
    assert!(background[1] > 0 && background[2] > 0, "grey background keeps green and blue: {background:?}");
}

#[test]
fn side_by_side_and_top_bottom_halves_are_the_eye_pictures() {
    let mesh = common::aneurism();
    let size = [161, 101];
    for mode in [StereoMode::SideBySide, StereoMode::SideBySideHalf, StereoMode::TopBottom, StereoMode::TopBottomHalf] {
        let base = options(size, mode, separation(&mesh));
        let eye = mode.eye_size(size);
        // Full modes keep each eye's own proportions; half modes squeeze the whole picture's.
        let aspect = mode.eye_aspect(size);
        let expected_aspect = match mode {
            StereoMode::SideBySideHalf | StereoMode::TopBottomHalf => 161.0 / 101.0,
            _ => eye[0] as f32 / eye[1] as f32,
        };
        assert_eq!(aspect, expected_aspect, "{mode:?}");
        let (left, right) = eye_pictures(&mesh, &base, eye, aspect);
        let picture = common::render_stereo(&mesh, &base);
        assert_eq!(picture.dimensions(), (161, 101), "{mode:?}: the picture keeps its size");
        let (rx, ry) = if eye[0] < size[0] { (eye[0], 0) } else { (0, eye[1]) };
        for (x, y, p) in picture.enumerate_pixels() {
            let expected =
                if x < rx || (rx == 0 && y < ry) { left.get_pixel(x, y) } else { right.get_pixel(x - rx, y - ry) };
            assert_eq!(p, expected, "{mode:?} at ({x}, {y})");
        }
        let swapped = common::render_stereo(&mesh, &with(&base, |s| s.swap_eyes = true));
        assert_eq!(swapped.get_pixel(rx / 2 + rx, ry / 2 + ry), left.get_pixel(rx / 2, ry / 2), "{mode:?}: swapped");
    }
}

#[test]
fn golden_aneurysm_in_every_stereo_mode() {
    let mesh = common::aneurism();
    for mode in StereoMode::ALL.into_iter().filter(|m| m.is_stereo()) {
        // The default rig: converging on the model's centre, a thirtieth of that apart.
        let picture = common::render_stereo(&mesh, &options([256, 256], mode, None));
        common::check_golden(&format!("stereo_{}", mode.name()), &picture);
    }
}

#[test]
fn the_moving_preview_draws_interlaced_eyes_at_half_resolution_across_the_interlacing() {
    let mesh = common::aneurism();
    let size = [121, 91];
    let aspect = size[0] as f32 / size[1] as f32;
    for (mode, eye_size) in [
        (StereoMode::RowInterlaced, [121, 46]),
        (StereoMode::ColumnInterlaced, [61, 91]),
        (StereoMode::Checkerboard, [61, 91]),
    ] {
        let o = with(&options(size, mode, separation(&mesh)), |s| {
            s.preview = true;
            s.screen_offset = [0, 1];
        });
        assert_eq!(o.stereo.eye_size(size), eye_size, "{mode:?}");
        // Each eye squeezed into its half, with the whole picture's proportions.
        let (left, right) = eye_pictures(&mesh, &o, eye_size, aspect);
        let picture = common::render_stereo(&mesh, &o);
        assert_eq!(picture.dimensions(), (121, 91));
        let [sx, sy] = o.stereo.eye_scale();
        for (x, y, p) in picture.enumerate_pixels() {
            let (cx, cy) = (x as i32, y as i32 + 1);
            let left_here = match mode {
                StereoMode::RowInterlaced => cy % 2 == 0,
                StereoMode::ColumnInterlaced => cx % 2 == 0,
                _ => (cx + cy) % 2 == 0,
            };
            let (ex, ey) = (x / sx, y / sy);
            let expected = if left_here { left.get_pixel(ex, ey) } else { right.get_pixel(ex, ey) };
            assert_eq!(p, expected, "{mode:?} at ({x}, {y})");
        }
    }
    // Modes that do not interlace ignore it.
    let o = with(&options(size, StereoMode::Anaglyph, None), |s| s.preview = true);
    assert_eq!(o.stereo.eye_size(size), size);
}

/// Issue 26 (9): lines and dots over the picture (the viewer's centrelines and marks) are drawn
/// in each eye with that eye's camera before the eyes are composed, so that in stereo they stand
/// at their depth: every interlaced pixel is its eye's, overlay included, and both halves of a
/// side-by-side pair show them.
#[test]
fn the_overlay_is_drawn_in_each_eye() {
    let mesh = common::aneurism();
    let b = mesh.bounds();
    let (c, size3) = ((b.min + b.max) * 0.5, b.max - b.min);
    let green = [0, 255, 0, 255];
    let overlay: std::sync::Arc<[vena_render::OverlaySegment]> = vec![
        vena_render::OverlaySegment::line(
            c - glam::Vec3::X * 0.4 * size3.x,
            c + glam::Vec3::X * 0.4 * size3.x,
            green,
            5.0,
        ),
        vena_render::OverlaySegment::line(
            c - glam::Vec3::Y * 0.4 * size3.y,
            c + glam::Vec3::Y * 0.4 * size3.y,
            green,
            5.0,
        ),
        // In front of the model: the eyes see it apart.
        vena_render::OverlaySegment::dot(c + glam::Vec3::Z * size3.z, green, 9.0),
    ]
    .into();
    let is_green = |p: &image::Rgba<u8>| p[1] > 200 && p[0] < 80 && p[2] < 80;
    let size = [121, 91];
    let base = RenderOptions { overlay: overlay.clone(), ..options(size, StereoMode::Mono, separation(&mesh)) };
    let plain = common::render_stereo(&mesh, &RenderOptions { overlay: Default::default(), ..base.clone() });
    let mono = common::render_stereo(&mesh, &base);
    assert_eq!(plain.pixels().filter(|p| is_green(p)).count(), 0, "the model has no pure green");
    assert!(mono.pixels().filter(|p| is_green(p)).count() > 150, "the lines are drawn");
    let (left, right) = eye_pictures(&mesh, &base, size, size[0] as f32 / size[1] as f32);
    let green_columns =
        |image: &RgbaImage| image.enumerate_pixels().filter(|(_, _, p)| is_green(p)).map(|(x, _, _)| x).sum::<u32>();
    assert_ne!(green_columns(&left), green_columns(&right), "each eye sees the overlay from its own place");
    let rows = common::render_stereo(&mesh, &with(&base, |s| s.mode = StereoMode::RowInterlaced));
    for (x, y, p) in rows.enumerate_pixels() {
        let expected = if y % 2 == 0 { left.get_pixel(x, y) } else { right.get_pixel(x, y) };
        assert_eq!(p, expected, "row-interlaced at ({x}, {y})");
    }
    assert!(rows.enumerate_pixels().any(|(_, y, p)| y % 2 == 1 && is_green(p)), "the right eye's rows show it");
    let pair = common::render_stereo(&mesh, &with(&base, |s| s.mode = StereoMode::SideBySide));
    let half = pair.width() / 2;
    for side in [0..half, half..pair.width()] {
        let n = pair.enumerate_pixels().filter(|(x, _, p)| side.contains(x) && is_green(p)).count();
        assert!(n > 60, "{n} green pixels in the half {side:?}");
    }
}
