//! The legend of `vena render --colour-by`, drawn onto the picture after it is read back: a colour
//! bar with the field's name, the map's range and the values' true range (for labels, a key of
//! their colours; for groups, their colours and names), at the top left as the viewer draws it. Text is set in the viewer's own font
//! (Ubuntu Light, from epaint_default_fonts) and rasterised with ab_glyph.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use image::{Rgba, RgbaImage};
use vena_render::ColourBy;

pub struct Legend<'a> {
    pub title: &'a str,
    pub colour_by: ColourBy,
    /// The values' least and greatest.
    pub full: [f32; 2],
}

/// Draws `legend` over `img`, sized to the picture.
pub fn draw(img: &mut RgbaImage, legend: &Legend<'_>) {
    let Ok(font) = FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT) else { return };
    let (w, h) = img.dimensions();
    let text_px = (h as f32 / 40.0).clamp(11.0, 28.0);
    let bar_w = (w as f32 * 0.25).clamp(120.0, 480.0).min(w as f32 - 2.0 * text_px);
    let bar_h = text_px;
    let (x0, y0) = (text_px * 1.5, text_px * 1.2 + text_px);
    let frame = (
        (x0 - text_px * 0.6) as i64,
        (y0 - text_px * 1.6) as i64,
        (bar_w + text_px * 1.2) as i64,
        (bar_h + text_px * 4.2) as i64,
    );
    shade(img, frame, [0, 0, 0], 0.66);
    let white = [255, 255, 255];
    let said = vena_render::legend::Legend::of(legend.title, legend.colour_by, legend.full);
    text(img, &font, text_px, x0, y0 - text_px * 1.35, &said.title, white, Align::Left);
    let below = y0 + bar_h + text_px * 0.2;
    match &said.bar {
        vena_render::legend::Bar::Key(entries) => {
            let step = bar_w / entries.len().max(1) as f32;
            for (k, (label, colour)) in entries.iter().enumerate() {
                let x = x0 + k as f32 * step;
                fill(img, (x as i64, y0 as i64, (step - 2.0).max(1.0) as i64, bar_h as i64), *colour);
                text(img, &font, text_px, x + step / 2.0, below, label, white, Align::Centre);
            }
        }
        vena_render::legend::Bar::Ramp { map, low, high } => {
            for i in 0..bar_w as i64 {
                let [r, g, b] = map.at((i as f32 + 0.5) / bar_w);
                fill(img, ((x0 as i64) + i, y0 as i64, 1, bar_h as i64), [r, g, b]);
            }
            text(img, &font, text_px, x0, below, low, white, Align::Left);
            text(img, &font, text_px, x0 + bar_w, below, high, white, Align::Right);
        }
    }
    if let Some(note) = &said.note {
        text(img, &font, text_px * 0.9, x0 + bar_w / 2.0, below + text_px * 1.2, note, [200, 200, 200], Align::Centre);
    }
}

/// The key of `--colour-by group`: a swatch and the name of each group (the first 16), at the top
/// left, as the viewer draws it.
pub fn draw_key(img: &mut RgbaImage, entries: &[(String, vena_render::Srgb)]) {
    const MAX: usize = 16;
    let Ok(font) = FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT) else { return };
    let (_, h) = img.dimensions();
    let px = (h as f32 / 48.0).clamp(11.0, 24.0);
    let line = px * 1.35;
    let (x0, y0) = (px, px);
    let scaled = font.as_scaled(PxScale::from(px));
    let widest = entries
        .iter()
        .take(MAX)
        .map(|(n, _)| n.chars().map(|c| scaled.h_advance(font.glyph_id(c))).sum::<f32>())
        .fold(0.0f32, f32::max);
    let rows = entries.len().min(MAX) + usize::from(entries.len() > MAX);
    let frame = (
        (x0 - px * 0.5) as i64,
        (y0 - px * 0.5) as i64,
        (widest + px * 3.0) as i64,
        (rows as f32 * line + px * 0.8) as i64,
    );
    shade(img, frame, [0, 0, 0], 0.66);
    for (i, (name, colour)) in entries.iter().take(MAX).enumerate() {
        let y = y0 + i as f32 * line;
        fill(img, (x0 as i64, (y + px * 0.2) as i64, (px * 1.3) as i64, (px * 0.8) as i64), colour.0);
        text(img, &font, px, x0 + px * 1.8, y, name, [255, 255, 255], Align::Left);
    }
    if entries.len() > MAX {
        let more = format!("… and {} more", entries.len() - MAX);
        text(img, &font, px, x0, y0 + MAX as f32 * line, &more, [200, 200, 200], Align::Left);
    }
}

#[derive(Clone, Copy)]
enum Align {
    Left,
    Centre,
    Right,
}

/// Sets `s` with its top at `y`, its left, centre or right at `x`.
#[allow(clippy::too_many_arguments)]
fn text(img: &mut RgbaImage, font: &FontRef<'_>, px: f32, x: f32, y: f32, s: &str, colour: [u8; 3], align: Align) {
    let scaled = font.as_scaled(PxScale::from(px));
    let width: f32 = s.chars().map(|c| scaled.h_advance(font.glyph_id(c))).sum();
    let mut pen = match align {
        Align::Left => x,
        Align::Centre => x - width / 2.0,
        Align::Right => x - width,
    };
    let baseline = y + scaled.ascent();
    for c in s.chars() {
        let id = font.glyph_id(c);
        let glyph = id.with_scale_and_position(px, ab_glyph::point(pen, baseline));
        pen += scaled.h_advance(id);
        let Some(outline) = font.outline_glyph(glyph) else { continue };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px, py) = (b.min.x as i64 + i64::from(gx), b.min.y as i64 + i64::from(gy));
            blend(img, px, py, colour, coverage);
        });
    }
}

fn fill(img: &mut RgbaImage, (x, y, w, h): (i64, i64, i64, i64), colour: [u8; 3]) {
    shade(img, (x, y, w, h), colour, 1.0);
}

fn shade(img: &mut RgbaImage, (x, y, w, h): (i64, i64, i64, i64), colour: [u8; 3], alpha: f32) {
    for py in y..y + h {
        for px in x..x + w {
            blend(img, px, py, colour, alpha);
        }
    }
}

fn blend(img: &mut RgbaImage, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
    let (w, h) = img.dimensions();
    if x < 0 || y < 0 || x >= i64::from(w) || y >= i64::from(h) {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    let a = alpha.clamp(0.0, 1.0);
    for k in 0..3 {
        p[k] = (f32::from(p[k]) * (1.0 - a) + f32::from(colour[k]) * a).round() as u8;
    }
    *p = Rgba([p[0], p[1], p[2], 255]);
}
