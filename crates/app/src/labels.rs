//! What the viewer calls the renderer's modes, in menus, the status bar and the help (the
//! renderer itself knows them only by their command-line names).

use vena_render::{ShadingMode, StereoMode};

pub fn shading(mode: ShadingMode) -> &'static str {
    match mode {
        ShadingMode::Gouraud => "0 · Gouraud: Blinn–Phong per vertex",
        ShadingMode::DiffuseVertex => "1 · diffuse per vertex",
        ShadingMode::Diffuse => "2 · diffuse per fragment",
        ShadingMode::Ambient => "3 · + ambient",
        ShadingMode::BlinnPhong => "4 · + Blinn–Phong highlight",
        ShadingMode::Phong => "5 · Phong (reflection vector)",
        ShadingMode::Flat => "flat · faceted",
    }
}

pub fn stereo(mode: StereoMode) -> &'static str {
    match mode {
        StereoMode::Mono => "Off (mono)",
        StereoMode::Left => "Left eye only",
        StereoMode::Right => "Right eye only",
        StereoMode::RowInterlaced => "Row-interlaced (passive 3D monitor)",
        StereoMode::ColumnInterlaced => "Column-interlaced",
        StereoMode::Checkerboard => "Checkerboard",
        StereoMode::Anaglyph => "Anaglyph red–cyan",
        StereoMode::AnaglyphDubois => "Anaglyph red–cyan, Dubois colours",
        StereoMode::SideBySide => "Side by side",
        StereoMode::SideBySideHalf => "Side by side, half width",
        StereoMode::TopBottom => "Top and bottom",
        StereoMode::TopBottomHalf => "Top and bottom, half height",
    }
}
