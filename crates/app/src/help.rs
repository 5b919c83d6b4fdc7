//! Help (F1), generated from the key-binding table the input code uses, and the licences of every
//! bundled crate.

use crate::bindings::{BINDINGS, FLY_KEYS, MOUSE, key_text};
use crate::licences::{CRATES, PROBLEM, TEXTS};

/// The paragraphs under the key table. Menu paths are written "Menu > Item", as the menus name
/// them (a test checks each against the menus).
pub const NOTES: &[&str] = &[
    "Shading modes 0–5 build up Phong shading step by step: 0 Blinn–Phong per vertex (Gouraud), \
     1 diffuse per vertex, 2 diffuse per fragment, 3 plus ambient, 4 plus a Blinn–Phong highlight \
     (viewer at infinity), 5 Phong highlight from the fragment's own position (default).",
    "Display: View > Display and window size… lists the monitor's video modes. Exclusive fullscreen in a \
     chosen mode works where the platform offers it (X11, Windows, macOS); Wayland offers only borderless \
     fullscreen (F11).",
    "Stereo 3D (F3, the Stereo menu): row-interlaced for passive 3D monitors by default, and column-interlaced, \
     checkerboard, anaglyph, side by side and top and bottom. Interlaced rows are counted on the monitor, so moving \
     the window keeps each eye on its rows. Where the platform does not tell windows where they are (Wayland), \
     rows are counted from the window's corner: if each eye sees the other's picture, swap the eyes (F4) or make \
     the separation negative.",
    "Subdivide (+ and −, the Subdivide menu): each level is made in the background and kept, so going back and \
     forth between levels made is instant; other scheme settings drop the levels made the old way.",
    "Centrelines (C, the Anatomy menu): found in the background from the open ends (or, on a closed model, the \
     tips of the vessel tree), with the inscribed-sphere and cross-section radii at every point: hover a line to \
     read them. B colours the surface by branch, M marks the ends (the source in green) and bifurcations, N lists \
     the branches with their lengths, tortuosity and radii and the bifurcations' angles. The lines are drawn over \
     the surface, in mono views.",
    "Colour by value (V, View > Colour by, View > Colour map): mean or Gaussian curvature, the radius (the \
     distance to the centreline) or the branch, computed in the background for the model or level on screen, \
     with a legend of the map's range and the values' true range. Values are interpolated across each triangle \
     and looked up per pixel; labels are not blended; grey means no value (an open edge, for curvature).",
    "Groups (G, View > Groups…): the model's groups (the sample's vessels, a file's groups) listed by name, each \
     shown or hidden, given a colour of its own or isolated (Isolate again shows all); \"Each group in its own \
     colour\" uses colour-blind-safe colours first and keys them at the top left of the view.",
    "Clipping (X, View > Clipping plane…): cuts the model across x, y or z or facing the view, keeping the side \
     the plane faces away from; the slider or Ctrl+drag in the view moves it, Flip keeps the other side. The cut \
     of a closed model is drawn filled, so the lumen's cross-section shows; an open model shows its wall.",
    "Transparency: the Surface opacity slider in the View menu, and each group's opacity in the Groups \
     window, let the far wall or the centrelines show through; transparent surfaces are blended in any order.",
];

/// Every line of the help, as (keys, what they do): what the window shows and the tests check.
pub fn help_lines() -> Vec<(String, String)> {
    let mut lines: Vec<(String, String)> = BINDINGS.iter().map(|b| (key_text(b), b.action.label())).collect();
    for (key, _, _, what) in FLY_KEYS {
        lines.push((crate::bindings::key_name(*key), format!("free camera: {what} (hold; Shift: faster)")));
    }
    for (input, what) in MOUSE {
        lines.push(((*input).to_owned(), (*what).to_owned()));
    }
    lines
}

pub fn help_window(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Help").open(open).default_width(560.0).show(ctx, |ui| {
        ui.label("Vena shows surface models of blood vessels. Open OBJ, STL, PLY, VTK or VTP files from File, or drop them on the window.");
        ui.separator();
        egui::ScrollArea::vertical().max_height(420.0).show(ui, |ui| {
            egui::Grid::new("keys").striped(true).num_columns(2).show(ui, |ui| {
                for (keys, what) in help_lines() {
                    ui.monospace(keys);
                    ui.label(what);
                    ui.end_row();
                }
            });
        });
        for note in NOTES {
            ui.separator();
            ui.label(*note);
        }
    });
}

pub fn licences_window(ctx: &egui::Context, open: &mut bool) {
    let id = egui::Id::unique("licence shown");
    egui::Window::new("Licences").open(open).default_width(640.0).default_height(480.0).show(ctx, |ui| {
        if let Some(p) = PROBLEM {
            ui.colored_label(egui::Color32::YELLOW, format!("The licence list could not be generated: {p}"));
        }
        ui.label(format!("Vena is built from {} crates. Click one to read its licence.", CRATES.len()));
        let mut shown: Option<usize> = ui.data(|d| d.get_temp(id));
        ui.columns(2, |cols| {
            egui::ScrollArea::vertical().id_salt("crates").max_height(400.0).show(&mut cols[0], |ui| {
                for (i, c) in CRATES.iter().enumerate() {
                    let text = format!("{} {} — {}", c.name, c.version, c.license);
                    if ui.selectable_label(shown == Some(i), text).clicked() {
                        shown = Some(i);
                    }
                }
            });
            egui::ScrollArea::vertical().id_salt("text").max_height(400.0).show(&mut cols[1], |ui| {
                match shown.and_then(|i| CRATES.get(i)) {
                    None => {
                        ui.label("(choose a crate)");
                    }
                    Some(c) => {
                        ui.heading(format!("{} {}", c.name, c.version));
                        ui.label(format!("Licence: {}", c.license));
                        if !c.repository.is_empty() {
                            ui.label(c.repository);
                        }
                        if c.texts.is_empty() {
                            ui.label("The crate ships no licence file; its licence is the SPDX expression above.");
                        }
                        for (file, index) in c.texts {
                            ui.separator();
                            ui.strong(*file);
                            ui.monospace(TEXTS.get(*index).copied().unwrap_or_default());
                        }
                    }
                }
            });
        });
        ui.data_mut(|d| d.insert_temp(id, shown));
    });
}
