//! Settings kept between runs (SPEC §6.2), as RON in the platform's config directory. Versioned;
//! fields that are new or missing take their defaults, unknown ones are ignored, and a file that
//! cannot be read is set aside (renamed) with a notice — it never stops the viewer.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use vena_render::{RenderOptions, Stereo, StereoMode};

/// The version this build writes; older files are read with defaults for what they lack.
pub const VERSION: u32 = 1;
const MAX_RECENT: usize = 10;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    pub version: u32,
    pub window: WindowSettings,
    /// Shading, colours, MSAA, wireframe (the size is the view's, not kept; the stereo part is
    /// made from `stereo` each frame).
    pub render: RenderOptions,
    /// The perspective camera's vertical field of view, in degrees.
    pub fov_y_degrees: f32,
    pub orthographic: bool,
    /// Free-camera speed in model radii per second.
    pub camera_speed: f32,
    pub hud: bool,
    pub recent: Vec<PathBuf>,
    pub subdivision: SubdivisionSettings,
    pub stereo: StereoSettings,
    /// The side panel the panels dock in.
    pub dock: crate::panels::DockSettings,
}

/// Stereo 3D in the viewer (SPEC §5). Separation and convergence are kept relative to the
/// defaults the rig derives from the model, so they suit every model, large or small.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StereoSettings {
    pub on: bool,
    /// The mode shown while stereo is on.
    pub mode: StereoMode,
    /// Eye separation as a multiple of the default (a thirtieth of the convergence distance);
    /// negative swaps the eyes.
    pub separation: f32,
    /// Convergence distance as a multiple of the distance to the model's centre.
    pub convergence: f32,
    pub swap_eyes: bool,
}

impl StereoSettings {
    pub const SEPARATION_RANGE: std::ops::RangeInclusive<f32> = -4.0..=4.0;
    pub const CONVERGENCE_RANGE: std::ops::RangeInclusive<f32> = 0.25..=4.0;

    /// The renderer's stereo options for `camera` and a model of `radius`, the picture's top-left
    /// corner at `screen_offset` on the monitor.
    pub fn stereo(&self, camera: &vena_camera::Camera, radius: f32, screen_offset: [i32; 2]) -> Stereo {
        if !self.on {
            return Stereo::default();
        }
        let convergence = vena_camera::StereoRig::default_convergence(camera, radius)
            * self.convergence.clamp(*Self::CONVERGENCE_RANGE.start(), *Self::CONVERGENCE_RANGE.end());
        let separation = convergence
            * vena_camera::StereoRig::SEPARATION_PER_CONVERGENCE
            * self.separation.clamp(*Self::SEPARATION_RANGE.start(), *Self::SEPARATION_RANGE.end());
        Stereo {
            mode: self.mode,
            rig: vena_camera::RigParams { eye_separation: Some(separation), convergence: Some(convergence) },
            swap_eyes: self.swap_eyes,
            screen_offset,
            preview: false,
        }
    }
}

impl Default for StereoSettings {
    fn default() -> Self {
        StereoSettings {
            on: false,
            mode: StereoMode::DEFAULT_STEREO,
            separation: 1.0,
            convergence: 1.0,
            swap_eyes: false,
        }
    }
}

/// How the viewer subdivides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SubdivisionSettings {
    /// Loop instead of the original 6× scheme.
    pub loop_scheme: bool,
    /// The textbook vertex rule instead of the original's (original scheme only).
    pub textbook_rule: bool,
    pub crease_groups: bool,
}

impl SubdivisionSettings {
    pub fn options(&self) -> vena_mesh::subdivide::SubdivideOptions {
        use vena_mesh::subdivide::{Scheme, VertexRule};
        vena_mesh::subdivide::SubdivideOptions {
            scheme: if self.loop_scheme { Scheme::Loop } else { Scheme::Original },
            rule: if self.textbook_rule { VertexRule::Textbook } else { VertexRule::Original },
            crease_groups: self.crease_groups,
            ..Default::default()
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WindowSettings {
    /// Inner size in points.
    pub size: [f32; 2],
    pub fullscreen: bool,
}

impl Default for WindowSettings {
    fn default() -> Self {
        WindowSettings { size: [1280.0, 800.0], fullscreen: false }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            version: VERSION,
            window: WindowSettings::default(),
            render: RenderOptions::default(),
            fov_y_degrees: vena_camera::DEFAULT_FOV_Y_DEGREES,
            orthographic: false,
            camera_speed: 0.5,
            hud: true,
            recent: Vec::new(),
            subdivision: SubdivisionSettings::default(),
            stereo: StereoSettings::default(),
            dock: crate::panels::DockSettings::default(),
        }
    }
}

impl Settings {
    /// Puts `path` first in the recent files.
    pub fn remember(&mut self, path: &Path) {
        let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|p| *p != path);
        self.recent.insert(0, path);
        self.recent.truncate(MAX_RECENT);
    }
}

/// Where settings live and how they are read and written.
#[derive(Debug, Clone)]
pub struct SettingsStore {
    path: Option<PathBuf>,
}

impl SettingsStore {
    /// The platform's place (e.g. ~/.config/vena/settings.ron), or none where there is no home.
    pub fn default_location() -> SettingsStore {
        let path = directories::ProjectDirs::from("org", "Vena", "vena").map(|d| d.config_dir().join("settings.ron"));
        SettingsStore { path }
    }

    pub fn at(path: impl Into<PathBuf>) -> SettingsStore {
        SettingsStore { path: Some(path.into()) }
    }

    /// Settings that are never read or written (for tests and `--no-settings`).
    pub fn none() -> SettingsStore {
        SettingsStore { path: None }
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Reads the settings; a notice says what went wrong, if anything did.
    pub fn load(&self) -> (Settings, Option<String>) {
        let Some(path) = &self.path else { return (Settings::default(), None) };
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return (Settings::default(), None),
            Err(e) => {
                return (Settings::default(), Some(format!("Settings could not be read ({e}); defaults are used.")));
            }
        };
        match ron::from_str::<Settings>(&text) {
            Ok(mut s) => {
                s.version = VERSION;
                // The menu offers what every adapter supports; anything else in the file is a
                // hand edit or an old version's, and gets the default.
                if !matches!(s.render.msaa, 1 | 4) {
                    s.render.msaa = RenderOptions::default().msaa;
                }
                if !(5.0..=120.0).contains(&s.fov_y_degrees) {
                    s.fov_y_degrees = vena_camera::DEFAULT_FOV_Y_DEGREES;
                }
                (s, None)
            }
            Err(e) => {
                let stamp = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_secs())
                    .unwrap_or_default();
                let aside = path.with_extension(format!("ron.corrupt-{stamp}"));
                let moved = std::fs::rename(path, &aside).is_ok();
                let notice = if moved {
                    format!(
                        "The settings file was damaged ({e}); it was kept as {} and defaults are used.",
                        aside.display()
                    )
                } else {
                    format!("The settings file was damaged ({e}); defaults are used.")
                };
                (Settings::default(), Some(notice))
            }
        }
    }

    /// Writes the settings (to a temporary file first, so a crash cannot leave half a file).
    pub fn save(&self, settings: &Settings) -> std::io::Result<()> {
        let Some(path) = &self.path else { return Ok(()) };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let text = ron::ser::to_string_pretty(settings, ron::ser::PrettyConfig::default())
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        let tmp = path.with_extension("ron.tmp");
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let store = SettingsStore::at(dir.path().join("sub/settings.ron"));
        let mut s = Settings::default();
        s.render.shading = vena_render::ShadingMode::Gouraud;
        s.orthographic = true;
        s.camera_speed = 2.5;
        s.hud = false;
        s.window.size = [1024.0, 700.0];
        s.remember(dir.path());
        store.save(&s).unwrap();
        let (back, notice) = store.load();
        assert_eq!(notice, None);
        assert_eq!(back, s);
    }

    #[test]
    fn missing_fields_take_defaults_and_unknown_ones_are_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("settings.ron");
        std::fs::write(&path, "(version: 0, hud: false, future_setting: [1, 2, 3], render: (shading: ambient))")
            .unwrap();
        let (s, notice) = SettingsStore::at(&path).load();
        assert_eq!(notice, None);
        assert!(!s.hud);
        assert_eq!(s.render.shading, vena_render::ShadingMode::Ambient);
        assert_eq!(s.camera_speed, Settings::default().camera_speed);
        assert_eq!(s.version, VERSION);
    }

    #[test]
    fn a_corrupt_file_is_set_aside() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("settings.ron");
        std::fs::write(&path, "(version: 1, hud: tru").unwrap();
        let (s, notice) = SettingsStore::at(&path).load();
        assert_eq!(s, Settings::default());
        assert!(notice.unwrap().contains("damaged"));
        assert!(!path.exists());
        let kept: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(kept.iter().any(|n| n.to_string_lossy().starts_with("settings.ron.corrupt-")), "{kept:?}");
    }
}
