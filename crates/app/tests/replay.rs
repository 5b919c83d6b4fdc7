//! Recorded sessions replayed on the real app state (egui_kittest, lavapipe), as f3d replays its
//! interaction recordings: the actions of a frame log, pushed frame by frame onto the viewer's
//! queue, must end in the same settings and the same picture.
//!
//! `recordings/sample_keys.jsonl` is cut from the frame log of the real window under Xvfb
//! (`vena --frame-log`, keys 2, X, Ctrl+3 and F3 sent with xdotool on the sample): its lines that
//! carried out actions. `golden/NAME.png` is the view's picture at the end; `UPDATE_GOLDEN=1`
//! rewrites it.

mod common;

use std::path::Path;

use common::{harness, settle, wait_until};
use vena_app::bindings::Action;
use vena_app::edit::Edit;
use vena_app::settings::SettingsStore;
use vena_render::{ShadingMode, Srgb, StereoMode};

/// At most this share of pixels may differ from the golden picture by more than 8/255 (lavapipe
/// draws the same picture every run; the slack allows another Mesa's rounding at edges).
const MAX_OFF_FRACTION: f64 = 0.005;

fn replay(name: &str) -> (egui_kittest::Harness<'static, vena_app::VenaApp>, image::RgbaImage) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let log = std::fs::read_to_string(dir.join("recordings").join(format!("{name}.jsonl"))).unwrap();
    let frames = vena_app::frame_log::recorded_actions(&log).unwrap();
    assert!(frames.len() >= 3, "the recording holds {} frames of actions", frames.len());
    let mut h = harness(None, SettingsStore::none());
    for actions in frames {
        for a in actions {
            h.state_mut().push(a);
        }
        h.step();
        settle(&mut h);
    }
    let out = tempfile::tempdir().unwrap();
    let png = out.path().join("view.png");
    h.state_mut().save_image(Some(png.clone()));
    wait_until(&mut h, |app| app.state.notices.iter().any(|(n, _)| n.starts_with("Saved")));
    let picture = image::open(&png).unwrap().to_rgba8();
    let golden = dir.join("golden").join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        picture.save(&golden).unwrap();
    }
    let expected = image::open(&golden)
        .unwrap_or_else(|e| panic!("no golden picture at {} ({e}); run with UPDATE_GOLDEN=1", golden.display()))
        .to_rgba8();
    assert_eq!(picture.dimensions(), expected.dimensions(), "the view's size");
    let off = picture.pixels().zip(expected.pixels()).filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 8)).count();
    let fraction = off as f64 / f64::from(picture.width() * picture.height());
    assert!(
        fraction <= MAX_OFF_FRACTION,
        "{name}: {:.2}% of pixels differ from {}",
        100.0 * fraction,
        golden.display()
    );
    (h, picture)
}

#[test]
fn a_recorded_session_of_keys_replays_to_the_same_settings_and_picture() {
    let (h, picture) = replay("sample_keys");
    let app = h.state();
    assert_eq!(app.state.settings.render.shading, ShadingMode::Diffuse);
    assert!(app.features.clipping.on && app.features.clipping.open, "the clipping plane is on, its panel docked");
    assert_eq!(app.state.scene.as_ref().unwrap().camera.orientation, vena_camera::StandardView::Left.orientation());
    assert!(app.state.settings.stereo.on && app.state.settings.stereo.mode == StereoMode::RowInterlaced);
    // Row-interlaced: even and odd rows show different eyes, so neighbouring rows differ often.
    let rows_differ = (0..picture.height() - 1)
        .filter(|&y| (0..picture.width()).any(|x| picture.get_pixel(x, y) != picture.get_pixel(x, y + 1)))
        .count();
    assert!(rows_differ > picture.height() as usize / 4, "{rows_differ} rows differ from the next");
}

/// Every action the UI can push survives the frame log's JSON, so any session can be recorded.
#[test]
fn every_kind_of_action_goes_through_the_frame_log() {
    use vena_anatomy::field::{ColourSource, SurfaceField};
    let mut all: Vec<Action> = vena_app::bindings::BINDINGS.iter().map(|b| b.action.clone()).collect();
    all.extend([
        Action::OpenFile("/data/neck veins.obj".into()),
        Action::OpenRecent(2),
        Action::OpenSample,
        Action::OpenPathDialog,
        Action::ShowLicences,
        Action::ShowPanel(vena_app::panels::PanelId::Cases),
        Action::SetAntiAliasing(vena_render::AntiAliasing::Fxaa),
        Action::ColourBy(Some(ColourSource::Computed(SurfaceField::Radius))),
        Action::ColourBy(Some(ColourSource::File { name: "Pressure".into(), component: Some(1), cell: true })),
        Action::ColourMap(Some(vena_render::ColourMap::Viridis)),
        Action::GroupsFrom(vena_app::model::Grouping::Parts),
        Action::RestoreView(1),
        Action::ComputeCentrelines,
        Action::CompareWith("/data/follow up.stl".into()),
    ]);
    all.extend(widget_edits().into_iter().map(Action::Set));
    let line = serde_json::json!({ "t": 1.0, "actions": all }).to_string();
    assert_eq!(vena_app::frame_log::recorded_actions(&line).unwrap(), vec![all]);
}

/// One of each kind of widget edit, with values a test can check.
fn widget_edits() -> Vec<Edit> {
    use vena_app::panels::PanelId;
    vec![
        Edit::Lod(false),
        Edit::Opacity(0.5),
        Edit::CameraSpeed(2.0),
        Edit::Colours {
            model: Srgb([10, 20, 30]),
            background: vena_render::Background::Solid(Srgb([1, 2, 3])),
            wireframe: Srgb([200, 0, 0]),
            vertex_colours: false,
        },
        Edit::StereoMode(StereoMode::SideBySide),
        Edit::EyeSeparation(1.5),
        Edit::Convergence(2.0),
        Edit::Subdivision(vena_app::settings::SubdivisionSettings { loop_scheme: true, ..Default::default() }),
        Edit::ShowCentrelines(false),
        Edit::MarkCentrelineEnds(true),
        Edit::ClipOn(true),
        Edit::ClipPlane { normal: [0.0, 1.0, 0.0], offset: 0.25 },
        Edit::ClipOffset(0.5),
        Edit::GroupColours(false),
        Edit::AllGroups(false),
        Edit::Group { k: 1, visible: true, colour: Some(Srgb([0, 255, 0])), opacity: 0.5 },
        Edit::PanelOpen { panel: PanelId::Groups, open: true },
        Edit::PanelFloats { panel: PanelId::Clipping, floats: true },
        Edit::WindowSize([1024.0, 768.0]),
        Edit::Markups { export: false, path: "/nowhere/points.mrk.json".into() },
        Edit::DeleteView(7),
    ]
}

/// What sliders, checkboxes, colours and panel rows set goes through the queue too: a session of
/// them replays to the same state.
#[test]
fn widget_edits_replayed_set_what_they_name() {
    let mut h = harness(None, SettingsStore::none());
    settle(&mut h);
    let shading = h.state().state.settings.render.shading;
    // A key pressed in the same frame as the edits keeps its effect: each edit sets one field.
    h.state_mut().push(Action::ToggleWireframe);
    for edit in widget_edits() {
        h.state_mut().push(Action::Set(edit));
    }
    h.step();
    settle(&mut h);
    let app = h.state();
    let (s, f) = (&app.state.settings, &app.features);
    assert!(s.render.wireframe && s.render.shading == shading, "the key's change stays");
    assert!(!s.render.lod && s.render.opacity == 0.5 && s.camera_speed == 2.0);
    assert_eq!((s.render.material.colour, s.render.wireframe_colour), (Srgb([10, 20, 30]), Srgb([200, 0, 0])));
    assert!(!s.render.material.vertex_colours);
    assert!(s.stereo.on && s.stereo.mode == StereoMode::SideBySide);
    assert!(s.stereo.separation == 1.5 && s.stereo.convergence == 2.0 && s.subdivision.loop_scheme);
    assert!(!f.anatomy.show && f.anatomy.marks);
    assert!(f.clipping.on && f.clipping.normal == glam::Vec3::Y && f.clipping.offset == 0.5);
    assert!(!f.groups.by_group && f.groups.open && s.dock.floats(vena_app::panels::PanelId::Clipping));
    let choices: Vec<(bool, Option<Srgb>, f32)> =
        f.groups.choices.iter().map(|c| (c.visible, c.colour, c.opacity)).collect();
    assert!(choices.len() > 2, "the sample's vessels are groups");
    assert_eq!(choices[1], (true, Some(Srgb([0, 255, 0])), 0.5));
    assert!(choices.iter().enumerate().all(|(k, c)| c.0 == (k == 1)), "all hidden, then group 2 shown");
    assert!(app.state.errors.iter().any(|e| e.contains("/nowhere/points.mrk.json")), "{:?}", app.state.errors);
}
