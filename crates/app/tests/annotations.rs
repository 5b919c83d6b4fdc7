//! Landmarks, measurements, saved views and cases in the real viewer (egui_kittest, lavapipe):
//! placed by clicks, edited, dragged, deleted, undone, saved in a case and opened again.

use std::path::PathBuf;
use std::time::{Duration, Instant};

mod common;

use common::{corpus, drop_file};
use egui::{Key, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use vena_app::annotations::Tool;
use vena_app::settings::SettingsStore;
use vena_app::{Startup, VenaApp};

fn wait_until(h: &mut Harness<'_, VenaApp>, what: &str, done: impl Fn(&VenaApp) -> bool) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(start.elapsed() < Duration::from_secs(120), "timed out waiting for {what}");
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(3);
}

/// The Aneurisk artery, ready to be picked on.
fn artery(library: Option<PathBuf>) -> Harness<'static, VenaApp> {
    let file = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let mut h = Harness::builder().wgpu().with_size(Vec2::new(900.0, 650.0)).build_eframe(move |cc| {
        assert!(cc.wgpu_render_state.is_some(), "the viewer tests need a GPU adapter (lavapipe: mesa-vulkan-drivers)");
        let mut app = VenaApp::new(cc, Startup::new(SettingsStore::none(), Some(file)));
        app.features.cases.dir = library;
        app
    });
    wait_until(&mut h, "the model and its picking", |app| {
        app.shown().is_some_and(|m| app.features.annotations.ready(m)) && app.frames_drawn > 0
    });
    h
}

fn click(h: &mut Harness<'_, VenaApp>, pos: Pos2) {
    let button = egui::PointerButton::Primary;
    for e in [
        egui::Event::PointerMoved(pos),
        egui::Event::PointerButton { pos, button, pressed: true, modifiers: egui::Modifiers::NONE },
        egui::Event::PointerButton { pos, button, pressed: false, modifiers: egui::Modifiers::NONE },
    ] {
        h.event(e);
        h.step();
    }
    h.run_steps(2);
}

fn drag(h: &mut Harness<'_, VenaApp>, from: Pos2, to: Pos2) {
    let button = egui::PointerButton::Primary;
    h.event(egui::Event::PointerMoved(from));
    h.step();
    h.event(egui::Event::PointerButton { pos: from, button, pressed: true, modifiers: egui::Modifiers::NONE });
    h.step();
    for k in 1..=8 {
        h.event(egui::Event::PointerMoved(from + (to - from) * (k as f32 / 8.0)));
        h.step();
    }
    h.event(egui::Event::PointerButton { pos: to, button, pressed: false, modifiers: egui::Modifiers::NONE });
    h.run_steps(3);
}

/// The point of the artery under the view's centre, found by the app's own picking.
fn centre_hit(h: &Harness<'_, VenaApp>) -> (Pos2, glam::Vec3) {
    let app = h.state();
    let rect = app.view_rect;
    let hit = app
        .features
        .annotations
        .pick(app.state.scene.as_ref().unwrap(), rect, rect.center())
        .expect("the artery is under the centre");
    (rect.center(), hit.point)
}

fn position(app: &VenaApp, k: usize) -> glam::Vec3 {
    let p = app.features.annotations.landmarks[k].position;
    glam::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

#[test]
fn landmarks_are_placed_edited_dragged_deleted_and_undone() {
    let mut h = artery(None);
    let (centre, surface_point) = centre_hit(&h);
    h.key_press(Key::P);
    h.run_steps(2);
    assert_eq!(h.state().features.annotations.tool, Tool::Landmark);
    click(&mut h, centre);
    assert_eq!(h.state().features.annotations.landmarks.len(), 1, "a click placed a landmark");
    let placed = position(h.state(), 0);
    assert!((placed - surface_point).length() < 1e-3, "on the surface under the click: {placed} vs {surface_point}");
    assert_eq!(h.state().features.annotations.landmarks[0].label, "L1");
    // A second one, numbered on.
    click(&mut h, centre + Vec2::new(12.0, 30.0));
    assert_eq!(h.state().features.annotations.landmarks.len(), 2);
    assert_eq!(h.state().features.annotations.landmarks[1].label, "L2");

    // The panel lists them; its Delete removes one, Ctrl+Z brings it back.
    h.key_press(Key::T);
    h.run_steps(3);
    assert!(h.state().features.annotations.open);
    h.get_all_by_label("Delete").next().expect("a Delete button per landmark").click();
    h.run_steps(3);
    assert_eq!(h.state().features.annotations.landmarks.len(), 1);
    assert_eq!(h.state().features.annotations.landmarks[0].label, "L2");
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().features.annotations.landmarks.len(), 2, "undone");
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::Y);
    h.run_steps(2);
    assert_eq!(h.state().features.annotations.landmarks.len(), 1, "redone");
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::Z);
    h.run_steps(2);

    // Typed into the panel's comment field (the first landmark's label, then its comment).
    let comment =
        h.get_all_by_role(egui::accesskit::Role::TextInput).nth(1).expect("the first landmark's comment field");
    comment.focus();
    comment.type_text("aneurysm neck");
    h.run_steps(3);
    assert_eq!(h.state().features.annotations.landmarks[0].comment, "aneurysm neck");
    assert_eq!(h.state().features.annotations.landmarks[0].label, "L1");
    // Away from the field, T closes the panel.
    h.get_by_label_contains("Landmarks (").click();
    h.run_steps(2);
    h.key_press(Key::T);
    h.run_steps(2);
    assert!(!h.state().features.annotations.open);

    // Dragging the landmark moves it along the surface; the model does not turn.
    let rotation = h.state().state.scene.as_ref().unwrap().model_rotation;
    h.key_press(Key::Z);
    drag(&mut h, centre, centre + Vec2::new(0.0, -25.0));
    let moved = position(h.state(), 0);
    assert!((moved - placed).length() > 0.2, "the landmark moved: {placed} → {moved}");
    assert_eq!(h.state().state.scene.as_ref().unwrap().model_rotation, rotation, "the drag did not turn the model");
    let app = h.state();
    let at = app
        .features
        .annotations
        .pick(app.state.scene.as_ref().unwrap(), app.view_rect, centre + Vec2::new(0.0, -25.0))
        .unwrap();
    assert!((at.point - moved).length() < 1e-3, "it lies on the surface under the pointer");
    // The drag is one step of undo.
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::Z);
    h.run_steps(2);
    assert!((position(h.state(), 0) - placed).length() < 1e-6, "the drag was undone");
}

#[test]
fn distances_angles_and_diameters_are_measured_by_clicks() {
    let mut h = artery(None);
    let (centre, _) = centre_hit(&h);
    let (a, b) = (centre + Vec2::new(0.0, -40.0), centre + Vec2::new(0.0, 40.0));
    h.key_press(Key::U);
    click(&mut h, a);
    click(&mut h, b);
    let (pa, pb) = {
        let app = h.state();
        let s = app.state.scene.as_ref().unwrap();
        (
            app.features.annotations.pick(s, app.view_rect, a).unwrap().point,
            app.features.annotations.pick(s, app.view_rect, b).unwrap().point,
        )
    };
    let m = &h.state().features.annotations.measurements;
    assert_eq!(m.len(), 1);
    assert!((m[0].value as f32 - (pb - pa).length()).abs() < 1e-3, "{} vs {}", m[0].value, (pb - pa).length());
    // Along the surface, in a worker: at least the straight distance.
    h.key_press(Key::Y);
    click(&mut h, a);
    click(&mut h, b);
    wait_until(&mut h, "the distance along the surface", |app| app.features.annotations.measurements.len() == 2);
    let along = h.state().features.annotations.measurements[1].value;
    assert!(along >= m_value(&h, 0) - 1e-4 && along < m_value(&h, 0) * 2.0, "{along}");
    // The diameter at a point: a vessel's, a few millimetres.
    h.key_press(Key::I);
    click(&mut h, centre);
    wait_until(&mut h, "the diameter", |app| app.features.annotations.measurements.len() == 3);
    let d = m_value(&h, 2);
    assert!(d > 1.0 && d < 9.0, "{d}");
    // An angle of three clicks.
    h.key_press(Key::J);
    for p in [a, centre, b] {
        click(&mut h, p);
    }
    assert_eq!(h.state().features.annotations.measurements.len(), 4);
    let angle = m_value(&h, 3);
    assert!(angle > 0.0 && angle <= 180.0, "{angle}");
    // Issue 34: a VTP file does not say its units: the lengths are kept (and go to the case
    // library) in "model units", not passed off as millimetres; the angle in degrees.
    let units: Vec<String> = h.state().features.annotations.measurements.iter().map(|m| m.unit.clone()).collect();
    assert_eq!(units, ["model units", "model units", "model units", "deg"]);
    assert!(h.state().features.annotations.measurements[2].comment.contains("model units²"));
    assert!(
        h.state().state.notices.iter().any(|(n, _)| n.contains("does not say what its lengths are in")),
        "said once as it opened: {:?}",
        h.state().state.notices
    );
    // Esc drops points placed for a measurement not finished.
    h.key_press(Key::U);
    click(&mut h, a);
    assert_eq!(h.state().features.annotations.pending.len(), 1);
    h.key_press(Key::Escape);
    h.run_steps(2);
    assert!(h.state().features.annotations.pending.is_empty());
}

fn m_value(h: &Harness<'_, VenaApp>, k: usize) -> f64 {
    h.state().features.annotations.measurements[k].value
}

#[test]
fn a_saved_view_comes_back_exactly() {
    let mut h = artery(None);
    h.key_press(Key::L); // wireframe on: display settings are part of the view
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::B);
    h.run_steps(3);
    let saved = h.state().state.scene.clone().unwrap();
    assert_eq!(h.state().features.annotations.views.len(), 1);
    wait_until(&mut h, "the view's thumbnail", |app| app.features.annotations.views[0].thumbnail.is_some());
    let c = h.state().view_rect.center();
    h.key_press(Key::L);
    drag(&mut h, c + Vec2::new(-60.0, 0.0), c + Vec2::new(80.0, 30.0));
    assert_ne!(h.state().state.scene.as_ref().unwrap().model_rotation, saved.model_rotation);
    h.state_mut().restore_view(0);
    h.run_steps(2);
    let now = h.state().state.scene.clone().unwrap();
    assert_eq!(now.camera, saved.camera);
    assert!(now.model_rotation.abs_diff_eq(saved.model_rotation, 1e-6));
    assert!(h.state().state.settings.render.wireframe, "the display settings came back");
}

#[test]
fn a_case_is_saved_and_opened_again_with_its_marks_and_view() {
    let library = tempfile::tempdir().unwrap();
    let mut h = artery(Some(library.path().to_owned()));
    let (centre, _) = centre_hit(&h);
    h.key_press(Key::P);
    click(&mut h, centre);
    h.state_mut().features.annotations.rename(0, "dome".into(), "aneurysm dome".into());
    let c = h.state().view_rect.center();
    drag(&mut h, c + Vec2::new(-50.0, 10.0), c + Vec2::new(40.0, -20.0));
    let camera = h.state().state.scene.clone().unwrap();
    // Ctrl+S makes a case of the open file.
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::S);
    wait_until(&mut h, "the new case", |app| app.features.cases.current.is_some());
    assert!(!h.state().features.annotations.unsaved);
    // Reloading the file (F5) keeps the marks and the case.
    let generation = h.state().shown().unwrap().generation;
    h.key_press(Key::F5);
    wait_until(&mut h, "the reload", |app| {
        app.state.models.load.is_none() && app.shown().is_some_and(|m| m.generation != generation)
    });
    assert_eq!(h.state().features.annotations.landmarks.len(), 1);
    assert!(h.state().features.cases.current.is_some());
    // Another file: the marks go.
    drop_file(&mut h, &corpus("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl"));
    wait_until(&mut h, "the other file", |app| {
        app.state.models.load.is_none() && app.shown().is_some_and(|m| m.mesh.triangle_count() == 1402)
    });
    assert!(h.state().features.annotations.landmarks.is_empty());
    assert!(h.state().features.cases.current.is_none());
    // The Cases panel finds it by its landmark's comment and opens it.
    h.key_press(Key::K);
    h.run_steps(3);
    h.state_mut().features.cases.search = "dome".into();
    h.run_steps(3);
    assert_eq!(h.state().features.cases.list.len(), 1, "found by the comment");
    h.get_by_label("Open").click();
    wait_until(&mut h, "the case's model", |app| {
        app.state.models.load.is_none()
            && app.shown().is_some_and(|m| m.mesh.triangle_count() == 7485)
            && !app.features.annotations.landmarks.is_empty()
    });
    let app = h.state();
    assert_eq!(app.features.annotations.landmarks[0].label, "dome");
    assert_eq!(app.features.annotations.landmarks[0].comment, "aneurysm dome");
    let scene = app.state.scene.as_ref().unwrap();
    assert_eq!(scene.camera, camera.camera, "the view as it was saved");
    assert!(scene.model_rotation.abs_diff_eq(camera.model_rotation, 1e-6));
    assert!(app.features.cases.current.is_some());
}

#[test]
fn landmarks_go_to_slicer_markups_and_come_back() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("points.mrk.json");
    let mut h = artery(None);
    let (centre, _) = centre_hit(&h);
    h.key_press(Key::P);
    click(&mut h, centre);
    click(&mut h, centre + Vec2::new(10.0, 25.0));
    let before = h.state().features.annotations.landmarks.clone();
    h.key_press(Key::T);
    h.run_steps(3);
    h.state_mut().features.annotations.markups_path = path.display().to_string();
    h.get_by_label("Export").click();
    h.run_steps(3);
    let text = std::fs::read_to_string(&path).expect("the markups file was written");
    assert!(text.contains("\"Fiducial\"") && text.contains("\"LPS\""), "{text}");
    // Delete both in the panel, then import the file.
    for _ in 0..2 {
        h.get_all_by_label("Delete").next().unwrap().click();
        h.run_steps(3);
    }
    assert!(h.state().features.annotations.landmarks.is_empty());
    h.get_by_label("Import").click();
    h.run_steps(3);
    let after = &h.state().features.annotations.landmarks;
    assert_eq!(after.len(), 2);
    for (a, b) in after.iter().zip(&before) {
        assert_eq!(a.label, b.label);
        assert!((0..3).all(|k| (a.position[k] - b.position[k]).abs() < 1e-9));
    }
    // A broken file says why and changes nothing.
    std::fs::write(&path, "{ not json").unwrap();
    h.get_by_label("Import").click();
    h.run_steps(3);
    assert_eq!(h.state().features.annotations.landmarks.len(), 2);
    assert!(h.state().state.errors.iter().any(|e| e.contains("not JSON")), "{:?}", h.state().state.errors);
}

/// File > Compare with…: the artery against a copy of it moved 0.4 mm along x. The comparison
/// shows both (the copy a see-through group), is coloured by the signed distance on the diverging
/// map, says its statistics, reads out the distance under the cursor, and Reload brings the
/// artery back alone.
#[test]
fn comparing_with_a_moved_copy_colours_by_the_distance() {
    use vena_anatomy::field::ColourSource;
    use vena_app::bindings::Action;
    let mut h = artery(None);
    let tmp = tempfile::tempdir().unwrap();
    let mut copy = vena_mesh::load(corpus("vascular/aneurisk_C0015_ica_vampy.vtp")).unwrap();
    for p in &mut copy.positions {
        p[0] += 0.4;
    }
    let moved = tmp.path().join("moved.obj");
    vena_mesh::save(&copy, &moved, vena_mesh::WriteFormat::Obj).unwrap();
    let triangles = h.state().shown().unwrap().mesh.triangle_count();
    h.state_mut().push(Action::CompareWith(moved));
    wait_until(&mut h, "the comparison, coloured", |app| {
        app.shown().is_some_and(|m| {
            m.compared.is_some()
                && app.features.colouring.colour_by(m.generation).is_some()
                && app.features.annotations.ready(m)
        })
    });
    let app = h.state();
    let model = app.shown().unwrap();
    let compared = model.compared.as_ref().unwrap();
    assert_eq!(model.mesh.triangle_count(), 2 * triangles);
    assert_eq!(model.mesh.groups[compared.group].name, "moved.obj (compared)");
    assert_eq!(app.features.groups.choices[compared.group].opacity, vena_app::model::Compared::OPACITY);
    // A shift of 0.4 puts no vertex farther than 0.4 from the other surface, and most a good part of it.
    let (to, from) = (&compared.to_other, &compared.from_other);
    assert!(to.max <= 0.4 + 1e-4 && from.max <= 0.4 + 1e-4 && to.max > 0.3, "{to:?} {from:?}");
    assert!(to.mean > 0.05 && to.signed.as_ref().is_some_and(|s| s.inside > 0 && s.outside > 0), "{to:?}");
    assert_eq!(
        app.features.colouring.field,
        Some(ColourSource::File { name: "Distance".into(), component: None, cell: false })
    );
    let by = app.features.colouring.colour_by(model.generation).unwrap();
    assert_eq!(by.map, vena_render::ColourMap::CoolWarm);
    assert!((by.range[0] + by.range[1]).abs() < 1e-6, "centred on 0: {:?}", by.range);
    assert!(
        app.state.notices.iter().any(|(n, _)| n.starts_with("Distance to moved.obj: mean ")),
        "{:?}",
        app.state.notices
    );
    // The distance under the centre of the view is a number within the shift.
    let hit = app.features.annotations.pick(app.state.scene.as_ref().unwrap(), app.view_rect, app.view_rect.center());
    let value = hit.and_then(|hit| app.features.colouring.value_at(model, &hit)).expect("a value under the centre");
    assert!(value.abs() <= 0.4 + 1e-4, "{value}");
    h.state_mut().push(Action::Reload);
    wait_until(&mut h, "the artery alone", |app| app.shown().is_some_and(|m| m.compared.is_none()));
    assert_eq!(h.state().shown().unwrap().mesh.triangle_count(), triangles);
}
