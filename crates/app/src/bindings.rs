//! Every command and the key that runs it, in one table: the input code dispatches from it and the
//! help window is generated from it, so the two cannot disagree.

use egui::{Key, Modifiers};
use vena_camera::StandardView;
use vena_render::ShadingMode;

use crate::tool::Tool;

/// Something the user asks for, from a key, a menu, a panel's button, a dropped file or a test:
/// pushed onto the app's queue and carried out where the frame drains it, and written to the
/// frame log (as JSON), so a recorded session can be replayed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Action {
    Open,
    /// The folder dialog, for a DICOM series.
    OpenFolder,
    Reload,
    SaveImage,
    Quit,
    Shading(ShadingMode),
    View(StandardView),
    Fit,
    ToggleOrthographic,
    ToggleWireframe,
    ToggleHud,
    ToggleHelp,
    ToggleFullscreen,
    CancelLoad,
    SubdivideMore,
    SubdivideLess,
    ShowBase,
    ToggleStereo,
    SwapEyes,
    #[serde(alias = "Centerlines")]
    Centrelines,
    /// Compute the centrelines of the model on screen (again).
    ComputeCentrelines,
    BranchColours,
    CentrelineMarks,
    BranchList,
    CycleColourBy,
    GroupsPanel,
    ToggleClipping,
    AnnotationsPanel,
    Tool(Tool),
    Undo,
    Redo,
    SaveView,
    /// The n-th saved view, restored.
    RestoreView(usize),
    /// The camera to a place on a branch of the centrelines: `at` along it from its start (the
    /// branch list's least and greatest radii).
    GoToBranch {
        branch: usize,
        at: f32,
    },
    /// The Sections panel (on the branch it shows), opened or closed.
    SectionsPanel,
    /// The Sections panel on this branch.
    SectionsOf(usize),
    /// The camera looking along the vessel at the section of `branch` nearest `at` along it (a
    /// click on the sections' plot).
    LookAlongSection {
        branch: usize,
        at: f32,
    },
    /// The Slices panel (a volume's axial, coronal and sagittal slices), opened or closed.
    SlicesPanel,
    /// Plane k (axial, coronal, sagittal) of the slices to `to` mm along its axis.
    SlicesMove {
        plane: usize,
        to: f64,
    },
    /// Every plane of the slices through this LPS point (a click on a slice).
    SlicesThrough([f64; 3]),
    /// The slices' window preset (an index into vena_volume's presets).
    SlicesPreset(usize),
    /// A seed (or with `stop`, a stopper) for segmenting the vessel, LPS mm.
    SegmentSeed {
        point: [f64; 3],
        stop: bool,
    },
    SegmentClear,
    /// Grow the vessel from the seeds and show its surface.
    Segment,
    CasesPanel,
    SaveCase,
    /// Open this file (a drop, a recent file, a path typed in).
    OpenFile(std::path::PathBuf),
    /// File > Compare with…: the dialog (or the "open a path" window) for the other surface.
    CompareDialog,
    /// The model as loaded measured against the surface in this file.
    CompareWith(std::path::PathBuf),
    /// The n-th of the recent files.
    OpenRecent(usize),
    OpenSample,
    /// The "open a path" dialog.
    OpenPathDialog,
    ShowLicences,
    /// Show a panel (menus open it; its key toggles it).
    ShowPanel(crate::panels::PanelId),
    SetAntiAliasing(vena_render::AntiAliasing),
    ColourBy(Option<vena_anatomy::field::ColourSource>),
    ColourMap(Option<vena_render::ColourMap>),
    GroupsFrom(crate::model::Grouping),
    /// A value a widget set: a slider, a checkbox, a colour, a panel's row.
    Set(crate::edit::Edit),
}

impl Action {
    pub fn label(&self) -> String {
        match self.clone() {
            Action::Set(edit) => edit.label(),
            Action::Open => "Open a model…".to_owned(),
            Action::OpenFolder => "Open a DICOM folder (its largest series)…".to_owned(),
            Action::Reload => "Reload the model from disk".to_owned(),
            Action::SaveImage => "Save the view as a PNG at full resolution".to_owned(),
            Action::Quit => "Quit (settings are saved)".to_owned(),
            Action::Shading(m) => format!("Shading {}", crate::labels::shading(m)),
            Action::View(v) => format!("{} view", capitalised(v.name())),
            Action::Fit => "Fit the model in the view (reset the camera distance)".to_owned(),
            Action::ToggleOrthographic => "Orthographic / perspective projection".to_owned(),
            Action::ToggleWireframe => "Wireframe over the surface".to_owned(),
            Action::ToggleHud => "Show or hide the on-screen move and turn pads".to_owned(),
            Action::ToggleHelp => "This help".to_owned(),
            Action::ToggleFullscreen => "Fullscreen".to_owned(),
            Action::CancelLoad => {
                "Close the topmost window or panel; with none open, cancel the work in flight".to_owned()
            }
            Action::SubdivideMore => "Subdivide one level more (cached levels come back at once)".to_owned(),
            Action::SubdivideLess => "Back one subdivision level".to_owned(),
            Action::ShowBase => "Back to the model as loaded".to_owned(),
            Action::ToggleStereo => "Stereo 3D on or off (the mode is in the Stereo menu)".to_owned(),
            Action::SwapEyes => "Swap the eyes (when the wrong eye sees each row)".to_owned(),
            Action::Centrelines => "Centrelines: compute them, then show or hide them".to_owned(),
            Action::ComputeCentrelines => "Compute the centrelines".to_owned(),
            Action::BranchColours => "Colour the surface by vessel branch".to_owned(),
            Action::CentrelineMarks => "Mark the vessel ends and bifurcations".to_owned(),
            Action::BranchList => "List the branches and bifurcations with their measurements".to_owned(),
            Action::GroupsPanel => "The groups (vessels): show, hide, colour, isolate".to_owned(),
            Action::ToggleClipping => "Clipping plane on or off (Ctrl+drag in the view moves it)".to_owned(),
            Action::AnnotationsPanel => "Landmarks, measurements and saved views".to_owned(),
            Action::Tool(t) => format!("Clicks: {}", t.label().to_lowercase()),
            Action::Undo => "Undo the last change to the landmarks and measurements".to_owned(),
            Action::Redo => "Redo it".to_owned(),
            Action::SaveView => "Save this view (camera and display settings)".to_owned(),
            Action::RestoreView(k) => format!("Restore saved view {}", k + 1),
            Action::GoToBranch { branch, at } => format!("Look at branch {branch}, {at:.4} along it"),
            Action::SectionsPanel => {
                "Sections along a branch: area and diameters plotted, the narrowest and the stenosis".to_owned()
            }
            Action::SectionsOf(b) => format!("The sections along branch {b}"),
            Action::LookAlongSection { branch, at } => {
                format!("Look along branch {branch} at its section {at:.4} along it")
            }
            Action::SlicesPanel => "A volume's axial, coronal and sagittal slices, with window and level".to_owned(),
            Action::SlicesMove { plane, to } => {
                format!("The {} slice to {to:.2} mm", ["axial", "coronal", "sagittal"].get(plane).unwrap_or(&"?"))
            }
            Action::SlicesThrough(p) => format!("The slices through L {:.1}, P {:.1}, S {:.1} mm", p[0], p[1], p[2]),
            Action::SegmentSeed { point: p, stop } => {
                format!("A {} at L {:.1}, P {:.1}, S {:.1} mm", if stop { "stopper" } else { "seed" }, p[0], p[1], p[2])
            }
            Action::SegmentClear => "Clear the seeds and stoppers".to_owned(),
            Action::Segment => "Segment the vessel from the seeds (the Slices panel)".to_owned(),
            Action::SlicesPreset(k) => {
                format!("Window the slices for {}", vena_volume::slice::Preset::ALL.get(k).map_or("?", |p| p.name()))
            }
            Action::CasesPanel => "The case library: search, open, save".to_owned(),
            Action::SaveCase => "Save the case (or make a case of the open file)".to_owned(),
            Action::OpenFile(p) => format!("Open {}", p.display()),
            Action::CompareDialog => "Compare with another surface (colour by the distance to it)…".to_owned(),
            Action::CompareWith(p) => format!("Compare with {}", p.display()),
            Action::OpenRecent(n) => format!("Open recent file {}", n + 1),
            Action::OpenSample => "Open the built-in sample".to_owned(),
            Action::OpenPathDialog => "Open a path…".to_owned(),
            Action::ShowLicences => "The licences of every bundled crate".to_owned(),
            Action::ShowPanel(p) => format!("Show the {} panel", p.title()),
            Action::SetAntiAliasing(aa) => format!("Anti-aliasing: {aa:?}"),
            Action::ColourBy(None) => "Colour by nothing (the material colour)".to_owned(),
            Action::ColourBy(Some(f)) => format!("Colour by {}", f.label()),
            Action::ColourMap(None) => "The automatic colour map".to_owned(),
            Action::ColourMap(Some(m)) => format!("Colour map {}", m.name()),
            Action::GroupsFrom(g) => format!("Groups from {}", g.label()),
            Action::CycleColourBy => {
                "Colour by the next value: mean and Gaussian curvature, radius, branch, the file's arrays, none"
                    .to_owned()
            }
        }
    }
}

pub(crate) fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map(|f| f.to_uppercase().collect::<String>() + c.as_str()).unwrap_or_default()
}

/// A key (with modifiers) that runs an action when pressed.
#[derive(Debug, Clone)]
pub struct Binding {
    pub key: Key,
    pub modifiers: Modifiers,
    pub action: Action,
}

const NONE: Modifiers = Modifiers::NONE;
const CTRL: Modifiers = Modifiers::COMMAND;
const SHIFT: Modifiers = Modifiers::SHIFT;
const CTRL_SHIFT: Modifiers = Modifiers { shift: true, ..Modifiers::COMMAND };

pub const BINDINGS: &[Binding] = &[
    Binding { key: Key::O, modifiers: CTRL, action: Action::Open },
    Binding { key: Key::O, modifiers: CTRL_SHIFT, action: Action::OpenFolder },
    Binding { key: Key::F5, modifiers: NONE, action: Action::Reload },
    Binding { key: Key::D, modifiers: CTRL, action: Action::CompareDialog },
    Binding { key: Key::F12, modifiers: NONE, action: Action::SaveImage },
    Binding { key: Key::Q, modifiers: CTRL, action: Action::Quit },
    Binding { key: Key::Num0, modifiers: NONE, action: Action::Shading(ShadingMode::Gouraud) },
    Binding { key: Key::Num1, modifiers: NONE, action: Action::Shading(ShadingMode::DiffuseVertex) },
    Binding { key: Key::Num2, modifiers: NONE, action: Action::Shading(ShadingMode::Diffuse) },
    Binding { key: Key::Num3, modifiers: NONE, action: Action::Shading(ShadingMode::Ambient) },
    Binding { key: Key::Num4, modifiers: NONE, action: Action::Shading(ShadingMode::BlinnPhong) },
    Binding { key: Key::Num5, modifiers: NONE, action: Action::Shading(ShadingMode::Phong) },
    Binding { key: Key::Num6, modifiers: NONE, action: Action::Shading(ShadingMode::Flat) },
    Binding { key: Key::Num1, modifiers: CTRL, action: Action::View(StandardView::Front) },
    Binding { key: Key::Num2, modifiers: CTRL, action: Action::View(StandardView::Back) },
    Binding { key: Key::Num3, modifiers: CTRL, action: Action::View(StandardView::Left) },
    Binding { key: Key::Num4, modifiers: CTRL, action: Action::View(StandardView::Right) },
    Binding { key: Key::Num5, modifiers: CTRL, action: Action::View(StandardView::Top) },
    Binding { key: Key::Num6, modifiers: CTRL, action: Action::View(StandardView::Bottom) },
    Binding { key: Key::Num7, modifiers: CTRL, action: Action::View(StandardView::Iso) },
    Binding { key: Key::Home, modifiers: NONE, action: Action::Fit },
    Binding { key: Key::O, modifiers: NONE, action: Action::ToggleOrthographic },
    Binding { key: Key::L, modifiers: NONE, action: Action::ToggleWireframe },
    Binding { key: Key::H, modifiers: NONE, action: Action::ToggleHud },
    Binding { key: Key::F1, modifiers: NONE, action: Action::ToggleHelp },
    Binding { key: Key::F11, modifiers: NONE, action: Action::ToggleFullscreen },
    Binding { key: Key::Escape, modifiers: NONE, action: Action::CancelLoad },
    Binding { key: Key::Plus, modifiers: NONE, action: Action::SubdivideMore },
    Binding { key: Key::Equals, modifiers: NONE, action: Action::SubdivideMore },
    Binding { key: Key::Minus, modifiers: NONE, action: Action::SubdivideLess },
    Binding { key: Key::Num0, modifiers: CTRL, action: Action::ShowBase },
    Binding { key: Key::F3, modifiers: NONE, action: Action::ToggleStereo },
    Binding { key: Key::F4, modifiers: NONE, action: Action::SwapEyes },
    Binding { key: Key::C, modifiers: NONE, action: Action::Centrelines },
    Binding { key: Key::B, modifiers: NONE, action: Action::BranchColours },
    Binding { key: Key::M, modifiers: NONE, action: Action::CentrelineMarks },
    Binding { key: Key::N, modifiers: NONE, action: Action::BranchList },
    Binding { key: Key::N, modifiers: SHIFT, action: Action::SectionsPanel },
    Binding { key: Key::V, modifiers: SHIFT, action: Action::SlicesPanel },
    Binding { key: Key::V, modifiers: NONE, action: Action::CycleColourBy },
    Binding { key: Key::G, modifiers: NONE, action: Action::GroupsPanel },
    Binding { key: Key::X, modifiers: NONE, action: Action::ToggleClipping },
    Binding { key: Key::T, modifiers: NONE, action: Action::AnnotationsPanel },
    Binding { key: Key::Z, modifiers: NONE, action: Action::Tool(Tool::Look) },
    Binding { key: Key::P, modifiers: NONE, action: Action::Tool(Tool::Landmark) },
    Binding { key: Key::U, modifiers: NONE, action: Action::Tool(Tool::Distance) },
    Binding { key: Key::Y, modifiers: NONE, action: Action::Tool(Tool::SurfaceDistance) },
    Binding { key: Key::I, modifiers: NONE, action: Action::Tool(Tool::Diameter) },
    Binding { key: Key::J, modifiers: NONE, action: Action::Tool(Tool::Angle) },
    Binding { key: Key::Z, modifiers: CTRL, action: Action::Undo },
    Binding { key: Key::Y, modifiers: CTRL, action: Action::Redo },
    Binding { key: Key::B, modifiers: CTRL, action: Action::SaveView },
    Binding { key: Key::K, modifiers: NONE, action: Action::CasesPanel },
    Binding { key: Key::S, modifiers: CTRL, action: Action::SaveCase },
];

/// The key that runs `action`, for menus.
pub fn shortcut(action: Action) -> Option<&'static Binding> {
    BINDINGS.iter().find(|b| b.action == action)
}

/// How a binding is written: `Ctrl+O`, `F5`, `3`.
pub fn key_text(b: &Binding) -> String {
    let mut s = String::new();
    if b.modifiers.command || b.modifiers.ctrl {
        s.push_str("Ctrl+");
    }
    if b.modifiers.shift {
        s.push_str("Shift+");
    }
    if b.modifiers.alt {
        s.push_str("Alt+");
    }
    s.push_str(&key_name(b.key));
    s
}

/// A key's name in plain text (the arrow symbols are not in every font).
pub fn key_name(key: Key) -> String {
    match key {
        Key::ArrowLeft => "Left".to_owned(),
        Key::ArrowRight => "Right".to_owned(),
        Key::ArrowUp => "Up".to_owned(),
        Key::ArrowDown => "Down".to_owned(),
        Key::Escape => "Esc".to_owned(),
        k => k.name().to_owned(),
    }
}

/// The viewer's key list as Markdown, for docs/user/keys.md: made from the same tables the input
/// code dispatches from and the help window shows, and a test fails when the file differs.
pub fn keys_markdown() -> String {
    let mut s = String::from(
        "# Keys and mouse\n\n\
         <!-- Generated from crates/app/src/bindings.rs; `UPDATE_DOCS=1 cargo test -p vena-app keys_doc` \
         rewrites it. -->\n\n\
         Keys act whenever no text field has the keyboard; Ctrl shortcuts act even then. F1 in the viewer \
         shows this list.\n\n| key | what it does |\n|---|---|\n",
    );
    for b in BINDINGS {
        s.push_str(&format!("| {} | {} |\n", key_text(b), b.action.label()));
    }
    s.push_str("\n## The free camera (held keys; Shift: four times faster)\n\n| key | what it does |\n|---|---|\n");
    for (key, _, _, what) in FLY_KEYS {
        s.push_str(&format!("| {} | {what} |\n", key_name(*key)));
    }
    s.push_str("\n## Mouse\n\n| input | what it does |\n|---|---|\n");
    for (input, what) in MOUSE {
        s.push_str(&format!("| {input} | {what} |\n"));
    }
    s
}

/// What a held key does to the free camera: an axis of [`vena_camera::FlyInput`] and a direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlyAxis {
    Forward,
    Right,
    Up,
    Yaw,
    Pitch,
    Roll,
}

/// Keys held down to fly the camera: key, axis, sign, what the help says.
pub const FLY_KEYS: &[(Key, FlyAxis, f32, &str)] = &[
    (Key::W, FlyAxis::Forward, 1.0, "move forward"),
    (Key::S, FlyAxis::Forward, -1.0, "move back"),
    (Key::A, FlyAxis::Right, -1.0, "move left"),
    (Key::D, FlyAxis::Right, 1.0, "move right"),
    (Key::R, FlyAxis::Up, 1.0, "move up"),
    (Key::F, FlyAxis::Up, -1.0, "move down"),
    (Key::ArrowLeft, FlyAxis::Yaw, -1.0, "turn left"),
    (Key::ArrowRight, FlyAxis::Yaw, 1.0, "turn right"),
    (Key::ArrowUp, FlyAxis::Pitch, 1.0, "look up"),
    (Key::ArrowDown, FlyAxis::Pitch, -1.0, "look down"),
    (Key::Q, FlyAxis::Roll, -1.0, "roll left"),
    (Key::E, FlyAxis::Roll, 1.0, "roll right"),
];

/// The mouse controls, for the help window.
pub const MOUSE: &[(&str, &str)] = &[
    ("Left drag", "rotate the model: the point you grab follows the cursor (arcball)"),
    ("Right drag", "turn the camera (yaw and pitch)"),
    ("Middle drag", "pan"),
    ("Ctrl+drag", "move the clipping plane along its normal (when clipping is on)"),
    ("Wheel", "move towards or away from the point under the cursor"),
    ("Shift (held)", "free camera four times faster"),
    ("Drop a file", "open it"),
    (
        "Move pad (HUD, left)",
        "press the circle to move in the view's plane; its top and bottom ends move forward and back",
    ),
    ("Turn pad (HUD, right)", "press the circle to turn; its left and right ends roll"),
];

/// The key of `action` as menus show it ("Ctrl+B"), or nothing.
pub(crate) fn shortcut_text(action: Action) -> String {
    shortcut(action).map(key_text).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_does_two_things() {
        for (i, a) in BINDINGS.iter().enumerate() {
            for b in &BINDINGS[i + 1..] {
                assert!(
                    !(a.key == b.key && a.modifiers == b.modifiers),
                    "{:?} and {:?} share {}",
                    a.action,
                    b.action,
                    key_text(a)
                );
            }
            if a.modifiers == NONE {
                assert!(FLY_KEYS.iter().all(|(k, ..)| *k != a.key), "{} is also a camera key", key_text(a));
            }
        }
    }

    #[test]
    fn every_shading_mode_and_view_has_a_key() {
        for m in ShadingMode::ALL {
            assert!(shortcut(Action::Shading(m)).is_some(), "{m:?}");
        }
        for v in StandardView::ALL {
            assert!(shortcut(Action::View(v)).is_some(), "{v:?}");
        }
        assert_eq!(key_text(shortcut(Action::Open).unwrap()), "Ctrl+O");
        assert_eq!(key_text(shortcut(Action::Shading(ShadingMode::Ambient)).unwrap()), "3");
    }

    #[test]
    fn keys_doc_is_the_binding_table() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/user/keys.md");
        let made = keys_markdown();
        if std::env::var_os("UPDATE_DOCS").is_some() {
            std::fs::write(&path, &made).unwrap();
        }
        let written = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            written == made,
            "{} differs from the key bindings; run UPDATE_DOCS=1 cargo test -p vena-app keys_doc",
            path.display()
        );
    }
}
