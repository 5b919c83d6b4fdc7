//! The values widgets set (sliders, checkboxes, colours, a panel's rows), as the payload of
//! [`crate::bindings::Action::Set`]: each names the one field it sets, so an edit and a key
//! pressed in the same frame do not undo each other, and a recorded session replays them.

use vena_render::{Background, Srgb, StereoMode};

use crate::settings::SubdivisionSettings;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Edit {
    /// Levels of detail on or off.
    Lod(bool),
    /// The surface's opacity, 0.05 to 1.
    Opacity(f32),
    /// Radii a second.
    CameraSpeed(f32),
    /// The model's, the background's and the wireframe's colours, and whether the file's vertex
    /// colours are used.
    Colours {
        model: Srgb,
        background: Background,
        wireframe: Srgb,
        vertex_colours: bool,
    },
    StereoMode(StereoMode),
    /// × the default; below 0 swaps the eyes.
    EyeSeparation(f32),
    /// × the distance to the model's centre.
    Convergence(f32),
    /// The rig's defaults (the mode and whether stereo is on stay).
    StereoDefaults,
    Subdivision(SubdivisionSettings),
    ShowCentrelines(bool),
    MarkCentrelineEnds(bool),
    /// The window's inner size, in points (out of fullscreen).
    WindowSize([f32; 2]),
    ClipOn(bool),
    /// The clipping plane's unit normal (model coordinates) and its offset (−1 to 1); whether it
    /// cuts is [`Edit::ClipOn`].
    ClipPlane {
        normal: [f32; 3],
        offset: f32,
    },
    ClipOffset(f32),
    /// Each group in its own colour.
    GroupColours(bool),
    /// Group k: shown, its own colour, its opacity.
    Group {
        k: usize,
        visible: bool,
        colour: Option<Srgb>,
        opacity: f32,
    },
    /// Only group k (again: every group).
    IsolateGroup(usize),
    /// Every group shown, or none.
    AllGroups(bool),
    SelectLandmark(usize),
    /// Landmark k's label and comment.
    RenameLandmark {
        k: usize,
        label: String,
        comment: String,
    },
    DeleteLandmark(usize),
    DeleteMeasurement(usize),
    DeleteView(usize),
    /// Slicer markups written to (or read from) this path.
    Markups {
        export: bool,
        path: String,
    },
    /// The listed case with this id, opened.
    OpenCase(vena_cases::CaseId),
    /// A panel shown or closed.
    PanelOpen {
        panel: crate::panels::PanelId,
        open: bool,
    },
    /// A panel floating over the view, or back in the dock.
    PanelFloats {
        panel: crate::panels::PanelId,
        floats: bool,
    },
    /// The Display window (window sizes, fullscreen, video modes).
    DisplayWindow,
}

impl Edit {
    pub fn label(&self) -> String {
        match self {
            Edit::Lod(on) => format!("Levels of detail {}", on_off(*on)),
            Edit::Opacity(o) => format!("Surface opacity {o:.2}"),
            Edit::CameraSpeed(s) => format!("Camera speed {s:.2} radii/s"),
            Edit::Colours { .. } => "Colours".to_owned(),
            Edit::StereoMode(m) => format!("Stereo mode {}", m.name()),
            Edit::EyeSeparation(s) => format!("Eye separation {s:.2}× the default"),
            Edit::Convergence(c) => format!("Convergence {c:.2}× the distance to the model"),
            Edit::StereoDefaults => "Stereo rig defaults".to_owned(),
            Edit::Subdivision(_) => "Subdivision scheme".to_owned(),
            Edit::ShowCentrelines(on) => format!("Centrelines shown {}", on_off(*on)),
            Edit::MarkCentrelineEnds(on) => format!("Ends and bifurcations marked {}", on_off(*on)),
            Edit::WindowSize([w, h]) => format!("Window {w} × {h}"),
            Edit::ClipOn(on) => format!("Clipping {}", on_off(*on)),
            Edit::ClipPlane { .. } => "Clipping plane placed".to_owned(),
            Edit::ClipOffset(o) => format!("Clipping plane at {o:.2}"),
            Edit::GroupColours(on) => format!("Each group in its own colour {}", on_off(*on)),
            Edit::Group { k, .. } => format!("Group {}", k + 1),
            Edit::IsolateGroup(k) => format!("Only group {}", k + 1),
            Edit::AllGroups(shown) => (if *shown { "Show every group" } else { "Hide every group" }).to_owned(),
            Edit::SelectLandmark(k) => format!("Select landmark {}", k + 1),
            Edit::RenameLandmark { k, .. } => format!("Rename landmark {}", k + 1),
            Edit::DeleteLandmark(k) => format!("Delete landmark {}", k + 1),
            Edit::DeleteMeasurement(k) => format!("Delete measurement {}", k + 1),
            Edit::DeleteView(k) => format!("Delete saved view {}", k + 1),
            Edit::Markups { export, .. } => {
                (if *export { "Export Slicer markups" } else { "Import Slicer markups" }).to_owned()
            }
            Edit::OpenCase(id) => format!("Open case {id}"),
            Edit::PanelOpen { panel, open } => format!("{} {}", panel.title(), if *open { "shown" } else { "closed" }),
            Edit::PanelFloats { panel, floats } => {
                format!("{} {}", panel.title(), if *floats { "floating" } else { "docked" })
            }
            Edit::DisplayWindow => "Display and window size".to_owned(),
        }
    }
}

fn on_off(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}
