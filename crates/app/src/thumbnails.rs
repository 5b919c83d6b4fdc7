//! Thumbnails of saved views and cases: small PNGs of pictures, and the textures made of them
//! once each.

use std::collections::HashMap;

/// Thumbnails are this wide.
const THUMBNAIL_WIDTH: u32 = 160;

/// Thumbnails as textures, by a hash of their PNG bytes (made once each).
#[derive(Default)]
pub struct Thumbnails {
    textures: HashMap<u64, egui::TextureHandle>,
}

impl Thumbnails {
    pub fn texture(&mut self, ctx: &egui::Context, png: &[u8]) -> Option<egui::TextureHandle> {
        use std::hash::{Hash, Hasher};
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        png.hash(&mut hasher);
        let k = hasher.finish();
        if let Some(t) = self.textures.get(&k) {
            return Some(t.clone());
        }
        let image = image::load_from_memory(png).ok()?.to_rgba8();
        let size = [image.width() as usize, image.height() as usize];
        let colour = egui::ColorImage::from_rgba_unmultiplied(size, image.as_raw());
        let t = ctx.load_texture(format!("thumbnail {k:x}"), colour, egui::TextureOptions::LINEAR);
        self.textures.insert(k, t.clone());
        Some(t)
    }
}

/// A small PNG of a picture.
pub fn thumbnail(picture: &image::RgbaImage) -> Option<Vec<u8>> {
    let h = (picture.height() * THUMBNAIL_WIDTH / picture.width().max(1)).max(1);
    let small = image::imageops::thumbnail(picture, THUMBNAIL_WIDTH, h);
    let mut png = Vec::new();
    small.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).ok()?;
    Some(png)
}
