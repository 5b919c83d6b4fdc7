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
    /// Settings written before the spelling was made one keep theirs (`color`).
    #[serde(alias = "color")]
    pub colour: Srgb,
    /// Ambient light as a fraction of the colour.
    pub ambient: f32,
    /// Strength of the highlight.
    pub specular: f32,
    /// Phong exponent (Blinn–Phong uses four times it, which gives a highlight of similar size).
    pub shininess: f32,
    /// Use the file's vertex colours instead of `colour` where it has them.
    #[serde(alias = "vertex_colors")]
    pub vertex_colours: bool,
}

impl Default for Material {
    /// Venous blood red, a little glossy like a wet vessel wall.
    fn default() -> Self {
        Material {
            colour: Srgb([0xa8, 0x1c, 0x1c]),
            ambient: 0.18,
            specular: 0.45,
            shininess: 32.0,
            vertex_colours: true,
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

/// How the two eyes' pictures become one (SPEC §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StereoMode {
    /// No stereo: one camera.
    #[default]
    Mono,
    /// The left eye alone, for checking.
    Left,
    /// The right eye alone.
    Right,
    /// Even screen rows the left eye, odd rows the right (passive 3D monitors; the original's mode).
    RowInterlaced,
    /// Even screen columns the left eye, odd columns the right.
    ColumnInterlaced,
    /// Pixels whose screen column + row is even the left eye, the others the right (DLP 3D).
    Checkerboard,
    /// Red from the left eye, green and blue from the right (red–cyan glasses).
    Anaglyph,
    /// Red–cyan with Dubois' least-squares matrices: colours survive, less ghosting.
    AnaglyphDubois,
    /// Left eye in the left half, right eye in the right half, each with its own proportions
    /// (for cross or parallel viewing, or a double-width output).
    SideBySide,
    /// Each eye squeezed to half the width (frame-compatible 3D TVs stretch it back).
    SideBySideHalf,
    /// Left eye on top, right eye below, each with its own proportions.
    TopBottom,
    /// Each eye squeezed to half the height (frame-compatible).
    TopBottomHalf,
}

impl StereoMode {
    pub const ALL: [StereoMode; 12] = [
        StereoMode::Mono,
        StereoMode::Left,
        StereoMode::Right,
        StereoMode::RowInterlaced,
        StereoMode::ColumnInterlaced,
        StereoMode::Checkerboard,
        StereoMode::Anaglyph,
        StereoMode::AnaglyphDubois,
        StereoMode::SideBySide,
        StereoMode::SideBySideHalf,
        StereoMode::TopBottom,
        StereoMode::TopBottomHalf,
    ];

    /// The mode turning stereo on gives: the original's.
    pub const DEFAULT_STEREO: StereoMode = StereoMode::RowInterlaced;

    pub fn name(self) -> &'static str {
        match self {
            StereoMode::Mono => "mono",
            StereoMode::Left => "left",
            StereoMode::Right => "right",
            StereoMode::RowInterlaced => "row-interlaced",
            StereoMode::ColumnInterlaced => "column-interlaced",
            StereoMode::Checkerboard => "checkerboard",
            StereoMode::Anaglyph => "anaglyph",
            StereoMode::AnaglyphDubois => "anaglyph-dubois",
            StereoMode::SideBySide => "side-by-side",
            StereoMode::SideBySideHalf => "side-by-side-half",
            StereoMode::TopBottom => "top-bottom",
            StereoMode::TopBottomHalf => "top-bottom-half",
        }
    }

    pub fn parse(s: &str) -> Option<StereoMode> {
        let s = s.trim().to_ascii_lowercase().replace('_', "-");
        Self::ALL.into_iter().find(|m| m.name() == s)
    }

    pub fn is_stereo(self) -> bool {
        self != StereoMode::Mono
    }

    /// Whether both eyes are drawn and composited (not mono or a single eye).
    pub fn composites(self) -> bool {
        !matches!(self, StereoMode::Mono | StereoMode::Left | StereoMode::Right)
    }

    /// Whether the result depends on where the picture sits on the screen (the interlaced modes).
    pub fn uses_screen_parity(self) -> bool {
        matches!(self, StereoMode::RowInterlaced | StereoMode::ColumnInterlaced | StereoMode::Checkerboard)
    }

    /// The size each eye is drawn at for a picture of `size`: the whole picture, or its half
    /// (the first half gets the odd pixel).
    pub fn eye_size(self, size: [u32; 2]) -> [u32; 2] {
        let [w, h] = size;
        match self {
            StereoMode::SideBySide | StereoMode::SideBySideHalf => [w.div_ceil(2).max(1), h],
            StereoMode::TopBottom | StereoMode::TopBottomHalf => [w, h.div_ceil(2).max(1)],
            _ => size,
        }
    }

    /// The aspect ratio each eye's camera uses: its own picture's, except in the squeezed modes,
    /// which draw the whole picture's proportions into half of it.
    pub fn eye_aspect(self, size: [u32; 2]) -> f32 {
        let s = match self {
            StereoMode::SideBySideHalf | StereoMode::TopBottomHalf => size,
            _ => self.eye_size(size),
        };
        s[0].max(1) as f32 / s[1].max(1) as f32
    }
}

/// Stereo settings: how the eyes' pictures are composed, and where vena-camera's rig puts the
/// eyes (its own type; the renderer only passes it on).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Stereo {
    pub mode: StereoMode,
    #[serde(flatten)]
    pub rig: vena_camera::RigParams,
    /// Give each eye the other's rows, columns, half or colours.
    pub swap_eyes: bool,
    /// Where the picture's top-left pixel is on the screen, in physical pixels: the interlaced
    /// modes count rows and columns from the screen's corner, not the picture's.
    #[serde(skip)]
    pub screen_offset: [i32; 2],
    /// The quick picture while the view moves: the interlaced modes draw each eye at half
    /// resolution across the interlacing (each eye sees only every other row or column anyway),
    /// so that stereo turns as fast as mono. Not pixel exact; the picture at rest is.
    #[serde(skip)]
    pub preview: bool,
}

impl Stereo {
    /// How many output pixels each eye pixel spans across and down: 2 along the interlacing in a
    /// preview of an interlaced mode, else 1.
    pub fn eye_scale(&self) -> [u32; 2] {
        match (self.preview, self.mode) {
            (true, StereoMode::RowInterlaced) => [1, 2],
            (true, StereoMode::ColumnInterlaced | StereoMode::Checkerboard) => [2, 1],
            _ => [1, 1],
        }
    }

    /// The size each eye is drawn at for a picture of `size`.
    pub fn eye_size(&self, size: [u32; 2]) -> [u32; 2] {
        let [w, h] = self.mode.eye_size(size);
        let [sx, sy] = self.eye_scale();
        [w.div_ceil(sx), h.div_ceil(sy)]
    }

    /// The separation to give the stereo rig: none (the default) or the chosen one in stereo,
    /// zero in mono, whose two "eyes" are then the camera itself.
    pub fn rig_separation(&self) -> Option<f32> {
        if self.mode.is_stereo() { self.rig.eye_separation } else { Some(0.0) }
    }

    /// The left and right eye's cameras for `camera` (in mono, the camera itself twice).
    pub fn eye_frames(&self, camera: &vena_camera::Camera, radius: f32, aspect: f32) -> [vena_camera::FrameCamera; 2] {
        vena_camera::StereoRig::eye_frames(camera, radius, self.rig_separation(), self.rig.convergence, aspect)
    }
}

/// A colour map for data on the surface: perceptual and colour-blind-safe sequential maps (from
/// the `colorous` crate), a diverging blue–red for signed data, greys, and a categorical palette
/// for labels (the Okabe–Ito colours, integer values each their own colour).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ColourMap {
    #[default]
    Viridis,
    Cividis,
    Magma,
    Inferno,
    Plasma,
    Turbo,
    CoolWarm,
    Greys,
    Categorical,
}

/// The Okabe–Ito colours, safe for the common colour-vision deficiencies.
pub const CATEGORICAL: [[u8; 3]; 8] = [
    [230, 159, 0],
    [86, 180, 233],
    [0, 158, 115],
    [240, 228, 66],
    [0, 114, 178],
    [213, 94, 0],
    [204, 121, 167],
    [160, 160, 160],
];

impl ColourMap {
    pub const ALL: [ColourMap; 9] = [
        ColourMap::Viridis,
        ColourMap::Cividis,
        ColourMap::Magma,
        ColourMap::Inferno,
        ColourMap::Plasma,
        ColourMap::Turbo,
        ColourMap::CoolWarm,
        ColourMap::Greys,
        ColourMap::Categorical,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ColourMap::Viridis => "viridis",
            ColourMap::Cividis => "cividis",
            ColourMap::Magma => "magma",
            ColourMap::Inferno => "inferno",
            ColourMap::Plasma => "plasma",
            ColourMap::Turbo => "turbo",
            ColourMap::CoolWarm => "coolwarm",
            ColourMap::Greys => "greys",
            ColourMap::Categorical => "categorical",
        }
    }

    pub fn parse(s: &str) -> Option<ColourMap> {
        ColourMap::ALL.into_iter().find(|m| m.name().eq_ignore_ascii_case(s))
    }

    /// The map as 256 sRGB colours, start to end; for the categorical map, entry `k` is the
    /// colour of the integer `k` (over the range -0.5 to 255.5, each integer mid-entry).
    pub fn table(self) -> [[u8; 4]; COLOUR_MAP_TEXELS] {
        let gradient = match self {
            ColourMap::Viridis => colorous::VIRIDIS,
            ColourMap::Cividis => colorous::CIVIDIS,
            ColourMap::Magma => colorous::MAGMA,
            ColourMap::Inferno => colorous::INFERNO,
            ColourMap::Plasma => colorous::PLASMA,
            ColourMap::Turbo => colorous::TURBO,
            ColourMap::CoolWarm => colorous::RED_BLUE,
            ColourMap::Greys => colorous::GREYS,
            ColourMap::Categorical => colorous::VIRIDIS,
        };
        std::array::from_fn(|k| {
            if self == ColourMap::Categorical {
                let [r, g, b] = CATEGORICAL[k % CATEGORICAL.len()];
                return [r, g, b, 255];
            }
            let t = k as f64 / (COLOUR_MAP_TEXELS - 1) as f64;
            // colorous's red–blue runs red to blue; negative values are blue here.
            let t = if self == ColourMap::CoolWarm { 1.0 - t } else { t };
            let c = gradient.eval_continuous(t);
            [c.r, c.g, c.b, 255]
        })
    }

    /// The colour at `t` from 0 to 1 (for legends drawn outside the renderer).
    pub fn at(self, t: f32) -> [u8; 3] {
        let k = (t.clamp(0.0, 1.0) * (COLOUR_MAP_TEXELS - 1) as f32).round() as usize;
        let [r, g, b, _] = self.table()[k];
        [r, g, b]
    }
}

/// Entries of a colour map's table (the texture the shader looks values up in).
pub const COLOUR_MAP_TEXELS: usize = 256;

/// Colour the surface by its per-vertex scalar (set on the GPU mesh with `GpuMesh::set_scalars`):
/// the map and the values at its two ends. Values are interpolated across each triangle before
/// the lookup (in data space), so thin bands stay sharp; labels (the categorical map) are not
/// interpolated: each triangle takes its first vertex's. NaN ("no value") is drawn grey.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ColourBy {
    pub map: ColourMap,
    pub range: [f32; 2],
}

impl ColourBy {
    /// How `values` are shown by default, and their true range (least, greatest): the
    /// categorical map for labels (each integer its entry), a diverging map centred on zero for
    /// signed values, else viridis; over the 2nd to 98th percentile, so a few outliers do not wash
    /// out the map. `map` overrides the map. `None` when no value is finite.
    pub fn automatic(values: &[f32], labels: bool, map: Option<ColourMap>) -> Option<(ColourBy, [f32; 2])> {
        let mut finite: Vec<f32> = values.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() {
            return None;
        }
        finite.sort_unstable_by(f32::total_cmp);
        let full = [finite[0], finite[finite.len() - 1]];
        let at = |q: f64| finite[((finite.len() - 1) as f64 * q).round() as usize];
        let robust = if at(0.98) > at(0.02) { [at(0.02), at(0.98)] } else { full };
        let signed = robust[0] < 0.0 && robust[1] > 0.0;
        let map = map.unwrap_or(if labels {
            ColourMap::Categorical
        } else if signed {
            ColourMap::CoolWarm
        } else {
            ColourMap::Viridis
        });
        let range = match map {
            ColourMap::Categorical => [-0.5, COLOUR_MAP_TEXELS as f32 - 0.5],
            ColourMap::CoolWarm if signed => {
                let m = robust[0].abs().max(robust[1].abs());
                [-m, m]
            }
            _ if full[0] == full[1] => [full[0] - 0.5, full[0] + 0.5],
            _ => robust,
        };
        Some((ColourBy { map, range }, full))
    }
}

/// How one group of a model is drawn (a vessel of the sample, an OBJ group, a branch).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroupStyle {
    pub visible: bool,
    /// Its own colour instead of the material's.
    #[serde(alias = "color")]
    pub colour: Option<Srgb>,
    /// 1 opaque, less to see through it (times [`RenderOptions::opacity`]).
    pub opacity: f32,
}

impl Default for GroupStyle {
    fn default() -> Self {
        GroupStyle { visible: true, colour: None, opacity: 1.0 }
    }
}

/// The colour "each group in its own colour" gives the `k`th group: the file's own for it (a
/// segmentation's segment colour, an OBJ material's), else [`group_colour`].
pub fn own_group_colour(file: Option<[f32; 3]>, k: usize) -> Srgb {
    file.map_or_else(|| group_colour(k), |c| Srgb(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)))
}

/// The `k`th colour for groups: the Okabe–Ito colours (without their grey), then ColorBrewer's
/// Set2 (its yellow, too near Okabe–Ito's, swapped for Dark2's brown), so that up to 15 groups
/// (the sample's 13 vessels) each get their own.
pub fn group_colour(k: usize) -> Srgb {
    const SET2: [[u8; 3]; 8] = [
        [102, 194, 165],
        [252, 141, 98],
        [141, 160, 203],
        [231, 138, 195],
        [166, 216, 84],
        [166, 118, 29],
        [229, 196, 148],
        [179, 179, 179],
    ];
    let k = k % 15;
    Srgb(if k < 7 { CATEGORICAL[k] } else { SET2[k - 7] })
}

/// A plane that cuts the model away on one side, in model coordinates: what lies on the side the
/// normal points to is kept (as VTK's clip filters keep it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClipPlane {
    pub point: [f32; 3],
    pub normal: [f32; 3],
}

impl ClipPlane {
    /// `x,y,z,nx,ny,nz`.
    pub fn parse(s: &str) -> Result<ClipPlane, String> {
        let v: Vec<f32> = s
            .split(',')
            .map(|x| x.trim().parse::<f32>().map_err(|_| format!("'{}' is not a number", x.trim())))
            .collect::<Result<_, _>>()?;
        let [x, y, z, nx, ny, nz] = v[..] else {
            return Err(format!("a clipping plane is x,y,z,nx,ny,nz: six numbers, not {}", v.len()));
        };
        let plane = ClipPlane { point: [x, y, z], normal: [nx, ny, nz] };
        if !v.iter().all(|x| x.is_finite()) || plane.unit_normal().is_none() {
            return Err("a clipping plane needs finite numbers and a normal that is not zero".to_owned());
        }
        Ok(plane)
    }

    pub fn unit_normal(&self) -> Option<glam::Vec3> {
        glam::Vec3::from(self.normal).try_normalize()
    }

    /// (n, −n·p) with n of unit length: positive on the kept side.
    pub fn equation(&self) -> [f32; 4] {
        let n = self.unit_normal().unwrap_or(glam::Vec3::Z);
        [n.x, n.y, n.z, -n.dot(glam::Vec3::from(self.point))]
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
    /// How edges are smoothed.
    pub aa: AntiAliasing,
    /// Samples per pixel when `aa` is MSAA: 4, or another count the adapter supports.
    pub msaa: u32,
    /// Draw a model's level of detail whose error is under half a pixel, when it has levels
    /// (never under the wireframe, which shows the model's own triangles).
    pub lod: bool,
    /// The largest error a level of detail may show, in pixels of this picture.
    pub lod_pixels: f32,
    /// Draw the triangle edges over the surface.
    pub wireframe: bool,
    pub wireframe_colour: Srgb,
    pub stereo: Stereo,
    /// Colour by the mesh's scalar instead of the material colour, when it has one.
    pub colour_by: Option<ColourBy>,
    /// How each of the model's groups is drawn, by index (a group without one is drawn as usual).
    /// Belongs to one model, so the viewer's saved settings leave it out.
    #[serde(skip)]
    pub groups: Vec<GroupStyle>,
    /// Cut the model along a plane, filling the cut of a closed model (its inside).
    #[serde(skip)]
    pub clip: Option<ClipPlane>,
    /// The whole model's opacity: 1 opaque; less draws it transparent (order-independent, so
    /// overlapping vessels look the same whatever their order in the file).
    #[serde(skip)]
    pub opacity: f32,
    /// Lines and dots drawn over the picture with each eye's camera (the viewer's centrelines
    /// and marks in stereo); shared, as the options are cloned every frame.
    #[serde(skip)]
    pub overlay: std::sync::Arc<[crate::OverlaySegment]>,
    /// Moves every pixel's centre by this much, in pixels of each eye's picture: one of the
    /// pictures a view at rest averages ([`crate::Accumulation`]).
    #[serde(skip)]
    pub jitter: [f32; 2],
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            size: [1280, 720],
            shading: ShadingMode::default(),
            material: Material::default(),
            light: Light::default(),
            background: Background::default(),
            aa: AntiAliasing::Auto,
            msaa: 4,
            lod: true,
            lod_pixels: crate::LOD_PIXELS,
            wireframe: false,
            wireframe_colour: Srgb([0x10, 0x10, 0x10]),
            stereo: Stereo::default(),
            colour_by: None,
            groups: Vec::new(),
            clip: None,
            opacity: 1.0,
            overlay: Default::default(),
            jitter: [0.0, 0.0],
        }
    }
}

impl RenderOptions {
    pub fn aspect(&self) -> f32 {
        self.size[0].max(1) as f32 / self.size[1].max(1) as f32
    }

    /// What `aa` means on an adapter that is (or is not) a software rasteriser: never `Auto`.
    pub fn anti_aliasing(&self, software: bool) -> AntiAliasing {
        match self.aa {
            AntiAliasing::Auto if software => AntiAliasing::Fxaa,
            AntiAliasing::Auto => AntiAliasing::Msaa,
            AntiAliasing::Msaa if self.msaa <= 1 => AntiAliasing::Off,
            aa => aa,
        }
    }

    /// Samples per pixel; the target refuses a count the adapter does not support.
    pub fn sample_count(&self, software: bool) -> u32 {
        match self.anti_aliasing(software) {
            AntiAliasing::Msaa => self.msaa.max(1),
            _ => 1,
        }
    }

    /// Whether the finished picture goes through the FXAA pass.
    pub fn fxaa(&self, software: bool) -> bool {
        self.anti_aliasing(software) == AntiAliasing::Fxaa
    }
}

/// How edges are smoothed (SPEC §3.3): multisampling costs a software rasteriser about as much as
/// drawing four pictures, a post-process a fraction of one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum AntiAliasing {
    /// MSAA on a GPU; on a software rasteriser, FXAA in one picture and [`AntiAliasing::Accumulate`]
    /// in the viewer.
    #[default]
    Auto,
    /// Multisampling at [`RenderOptions::msaa`] samples per pixel.
    Msaa,
    /// A post-process on the finished picture.
    Fxaa,
    /// The mean of [`crate::accumulate::SAMPLES`] pictures, each with its pixel centres moved
    /// ([`crate::Accumulation`]); one picture alone is drawn without anti-aliasing.
    Accumulate,
    Off,
}

impl AntiAliasing {
    pub const ALL: [AntiAliasing; 5] =
        [AntiAliasing::Auto, AntiAliasing::Msaa, AntiAliasing::Fxaa, AntiAliasing::Accumulate, AntiAliasing::Off];

    /// The name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            AntiAliasing::Auto => "auto",
            AntiAliasing::Msaa => "msaa4",
            AntiAliasing::Fxaa => "fxaa",
            AntiAliasing::Accumulate => "accumulate",
            AntiAliasing::Off => "off",
        }
    }

    /// How the menu and messages say it, for `msaa` samples.
    pub fn label(self, msaa: u32) -> String {
        match self {
            AntiAliasing::Auto => {
                "Automatic (MSAA on a GPU; on a software renderer, jittered pictures at rest)".to_owned()
            }
            AntiAliasing::Msaa => format!("{msaa}× MSAA"),
            AntiAliasing::Fxaa => "FXAA".to_owned(),
            AntiAliasing::Accumulate => format!("{} jittered pictures at rest", crate::accumulate::SAMPLES),
            AntiAliasing::Off => "Off".to_owned(),
        }
    }
}
