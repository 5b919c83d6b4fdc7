//! `RenderOptions`: everything about how a picture looks. The command line, the viewer's settings
//! and the golden tests all fill this one struct, so their pictures come from the same code.

use serde::{Deserialize, Serialize};

/// The shading modes of SPEC §3.2, each one step further towards Phong shading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadingMode {
    /// 0: Blinn–Phong lighting per vertex, colours interpolated (the fixed-function look).
    Gouraud,
    /// 1: diffuse intensity per vertex, interpolated, times the material colour.
    DiffuseVertex,
    /// 2: normals interpolated and renormalised per fragment; diffuse per fragment.
    Diffuse,
    /// 3: mode 2 plus ambient light.
    Ambient,
    /// 4: mode 3 plus a Blinn–Phong highlight per fragment (half vector, viewer at infinity).
    BlinnPhong,
    /// 5: mode 4 with the true Phong highlight (reflection vector), using the interpolated
    /// fragment position for the view direction. The default.
    #[default]
    Phong,
    /// Each triangle lit with its own normal (faceted), otherwise like mode 5.
    Flat,
}

impl ShadingMode {
    /// The numbered modes, in order; keys 0–5 pick them.
    pub const NUMBERED: [ShadingMode; 6] = [
        ShadingMode::Gouraud,
        ShadingMode::DiffuseVertex,
        ShadingMode::Diffuse,
        ShadingMode::Ambient,
        ShadingMode::BlinnPhong,
        ShadingMode::Phong,
    ];
    pub const ALL: [ShadingMode; 7] = [
        ShadingMode::Gouraud,
        ShadingMode::DiffuseVertex,
        ShadingMode::Diffuse,
        ShadingMode::Ambient,
        ShadingMode::BlinnPhong,
        ShadingMode::Phong,
        ShadingMode::Flat,
    ];

    /// The number the shader switches on (and the key that selects it; flat is 6).
    pub fn index(self) -> u32 {
        Self::ALL.iter().position(|m| *m == self).unwrap_or(5) as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::DiffuseVertex => "diffuse-vertex",
            ShadingMode::Diffuse => "diffuse",
            ShadingMode::Ambient => "ambient",
            ShadingMode::BlinnPhong => "blinn-phong",
            ShadingMode::Phong => "phong",
            ShadingMode::Flat => "flat",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            ShadingMode::Gouraud => "0 · Gouraud: Blinn–Phong per vertex",
            ShadingMode::DiffuseVertex => "1 · diffuse per vertex",
            ShadingMode::Diffuse => "2 · diffuse per fragment",
            ShadingMode::Ambient => "3 · + ambient",
            ShadingMode::BlinnPhong => "4 · + Blinn–Phong highlight",
            ShadingMode::Phong => "5 · Phong (reflection vector)",
            ShadingMode::Flat => "flat · faceted",
        }
    }

    /// `0`–`5`, `flat`, or a mode's name.
    pub fn parse(s: &str) -> Option<ShadingMode> {
        let s = s.trim().to_ascii_lowercase();
        if let Ok(n) = s.parse::<usize>() {
            return Self::NUMBERED.get(n).copied();
        }
        Self::ALL.into_iter().find(|m| m.name() == s || m.name().replace('-', "") == s.replace(['-', '_'], ""))
    }
}

/// An sRGB colour as people write it (`#b01515`); the renderer converts it to linear light.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Srgb(pub [u8; 3]);

impl Srgb {
    pub fn parse(s: &str) -> Option<Srgb> {
        let h = s.trim().trim_start_matches('#');
        if h.len() != 6 || !h.is_ascii() {
            return None;
        }
        let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Srgb([c(0)?, c(2)?, c(4)?]))
    }

    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0[0], self.0[1], self.0[2])
    }

    pub fn to_linear(self) -> [f32; 3] {
        self.0.map(|c| {
            let c = f32::from(c) / 255.0;
            if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
        })
    }
}

/// Surface appearance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Material {
    pub color: Srgb,
    /// Ambient light as a fraction of the colour.
    pub ambient: f32,
    /// Strength of the highlight.
    pub specular: f32,
    /// Phong exponent (Blinn–Phong uses four times it, which gives a highlight of similar size).
    pub shininess: f32,
    /// Use the file's vertex colours instead of `color` where it has them.
    pub vertex_colors: bool,
}

impl Default for Material {
    /// Venous blood red, a little glossy like a wet vessel wall.
    fn default() -> Self {
        Material {
            color: Srgb([0xa8, 0x1c, 0x1c]),
            ambient: 0.18,
            specular: 0.45,
            shininess: 32.0,
            vertex_colors: true,
        }
    }
}

/// Where the light is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightKind {
    /// A point light at the camera: what is seen is lit.
    Headlight,
    /// A light at infinity, coming from `direction` in the camera's frame (+z is towards the viewer).
    Directional { direction: [f32; 3] },
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Light {
    pub kind: LightKind,
    pub intensity: f32,
}

impl Default for Light {
    fn default() -> Self {
        Light { kind: LightKind::Headlight, intensity: 1.0 }
    }
}

/// What is behind the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Background {
    Solid(Srgb),
    /// From `top` at the top of the view to `bottom` at its bottom.
    Gradient {
        top: Srgb,
        bottom: Srgb,
    },
}

impl Default for Background {
    fn default() -> Self {
        Background::Gradient { top: Srgb([0x2e, 0x34, 0x40]), bottom: Srgb([0x0c, 0x0e, 0x12]) }
    }
}

/// Everything about how a picture looks (not where the camera is).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RenderOptions {
    /// Width and height in physical pixels.
    pub size: [u32; 2],
    pub shading: ShadingMode,
    pub material: Material,
    pub light: Light,
    pub background: Background,
    /// Samples per pixel: 1 (off) or 4.
    pub msaa: u32,
    /// Draw the triangle edges over the surface.
    pub wireframe: bool,
    pub wireframe_color: Srgb,
    /// Vertical field of view of the perspective camera, in degrees.
    pub fov_y_degrees: f32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            size: [1280, 720],
            shading: ShadingMode::default(),
            material: Material::default(),
            light: Light::default(),
            background: Background::default(),
            msaa: 4,
            wireframe: false,
            wireframe_color: Srgb([0x10, 0x10, 0x10]),
            fov_y_degrees: 30.0,
        }
    }
}

impl RenderOptions {
    pub fn aspect(&self) -> f32 {
        self.size[0].max(1) as f32 / self.size[1].max(1) as f32
    }

    /// MSAA must be 1 or 4 (what every adapter supports for our formats).
    pub fn sample_count(&self) -> u32 {
        if self.msaa >= 4 { 4 } else { 1 }
    }
}
