//! The viewer driven through egui_kittest with the real app state and a real GPU adapter (lavapipe):
//! files dropped and opened, keys, the arcball, the free camera, the HUD pads, settings and help.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

mod common;

use common::{SIZE, corpus, drop_file, harness, settle, wait_until};
use egui::{Key, Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::Vec3;
use vena_app::bindings::{BINDINGS, key_text};
use vena_app::loader::{Job, JobError};
use vena_app::settings::SettingsStore;
use vena_app::{Startup, VenaApp};
use vena_render::ShadingMode;

fn aneurysm() -> Harness<'static, VenaApp> {
    harness(Some(corpus("vascular/aneurisk_C0015_ica_vampy.vtp")), SettingsStore::none())
}

/// The centre of the 3D view in points.
fn view_centre(h: &Harness<'_, VenaApp>) -> Pos2 {
    view_rect(h).center()
}

#[test]
fn dropped_files_open_and_bad_ones_keep_the_old_model() {
    let mut h = aneurysm();
    assert_eq!(h.state().state.models.base.as_ref().unwrap().mesh.triangle_count(), 7485);
    drop_file(&mut h, &corpus("vascular/aneurisk_C0015_ica_clip_vampy_ascii.stl"));
    wait_until(&mut h, |app| app.state.models.load.is_none());
    assert_eq!(h.state().state.models.base.as_ref().unwrap().mesh.triangle_count(), 1402, "the dropped STL is shown");
    drop_file(&mut h, &corpus("quirks/trimesh/notenoughindices.obj"));
    wait_until(&mut h, |app| app.state.models.load.is_none());
    let app = h.state();
    assert_eq!(app.state.models.base.as_ref().unwrap().mesh.triangle_count(), 1402, "the previous model stays");
    assert_eq!(app.state.errors.len(), 1);
    assert!(
        app.state.errors[0].contains("notenoughindices.obj:9: a face needs at least 3 vertices"),
        "{}",
        app.state.errors[0]
    );
    // The message is on screen and can be dismissed.
    h.get_by_label("OK").click();
    settle(&mut h);
    assert!(h.state().state.errors.is_empty());
}

#[test]
fn keys_0_to_5_change_the_shading_and_the_picture() {
    let mut h = aneurysm();
    let mut pictures = Vec::new();
    for (key, mode) in
        [Key::Num0, Key::Num1, Key::Num2, Key::Num3, Key::Num4, Key::Num5].into_iter().zip(ShadingMode::NUMBERED)
    {
        h.key_press(key);
        settle(&mut h);
        assert_eq!(h.state().state.settings.render.shading, mode, "{key:?}");
        pictures.push(h.render().expect("render the window"));
    }
    for i in 1..pictures.len() {
        assert_ne!(pictures[i - 1].as_raw(), pictures[i].as_raw(), "modes {} and {} look the same", i - 1, i);
    }
}

fn pointer(h: &mut Harness<'_, VenaApp>, event: egui::Event) {
    h.event(event);
    h.step();
}

/// Presses or releases the primary button at `pos`.
fn button(h: &mut Harness<'_, VenaApp>, pos: Pos2, pressed: bool) {
    let button = egui::PointerButton::Primary;
    pointer(h, egui::Event::PointerButton { pos, button, pressed, modifiers: egui::Modifiers::NONE });
}

fn drag(h: &mut Harness<'_, VenaApp>, button: egui::PointerButton, path: &[Pos2]) {
    pointer(h, egui::Event::PointerMoved(path[0]));
    pointer(h, egui::Event::PointerButton { pos: path[0], button, pressed: true, modifiers: egui::Modifiers::NONE });
    for p in &path[1..] {
        pointer(h, egui::Event::PointerMoved(*p));
    }
    let last = *path.last().unwrap();
    pointer(h, egui::Event::PointerButton { pos: last, button, pressed: false, modifiers: egui::Modifiers::NONE });
    settle(h);
}

#[test]
fn arcball_drag_turns_the_model_about_its_centre_with_the_grabbed_point_under_the_cursor() {
    let mut h = aneurysm();
    let centre = view_centre(&h);
    let start = centre + Vec2::new(20.0, -15.0);
    let end = centre + Vec2::new(90.0, 40.0);
    let steps: Vec<Pos2> = (0..=10).map(|k| start + (end - start) * (k as f32 / 10.0)).collect();
    // The view's rectangle: everything below the menu and above the status bar.
    let (before, aspect, ndc) = {
        let app = h.state();
        let scene = app.state.scene.clone().unwrap();
        let rect = view_rect(&h);
        let ndc = move |p: Pos2| {
            glam::Vec2::new(
                (p.x - rect.left()) / rect.width() * 2.0 - 1.0,
                1.0 - (p.y - rect.top()) / rect.height() * 2.0,
            )
        };
        (scene, rect.width() / rect.height(), ndc)
    };
    // The point the arcball grabs, in the model's own (unturned) frame.
    let ray = before.camera.ray_through(ndc(start).x, ndc(start).y, aspect);
    let grabbed = before.model_rotation.inverse() * vena_camera::arcball::sphere_point(&ray, before.radius);
    drag(&mut h, egui::PointerButton::Primary, &steps);
    let after = h.state().state.scene.clone().unwrap();
    assert!(after.model_rotation.angle_between(before.model_rotation) > 0.2, "the model turned");
    assert_eq!(after.camera, before.camera, "an arcball drag moves the model, not the camera");
    let model_centre = -before.model_offset;
    let c = after.project(model_centre, aspect);
    assert!(c.x.abs() < 1e-4 && c.y.abs() < 1e-4, "the centre stays put: {c}");
    let frame = after.frame(aspect);
    let under = (frame.projection * frame.view).project_point3(after.model_rotation * grabbed);
    let target = ndc(end);
    assert!(
        (under.x - target.x).abs() < 0.01 && (under.y - target.y).abs() < 0.01,
        "grabbed point at {under}, cursor at {target}"
    );
}

/// Where the 3D view is, as the app laid it out.
fn view_rect(h: &Harness<'_, VenaApp>) -> egui::Rect {
    h.state().view_rect
}

#[test]
fn free_camera_keys_move_and_turn_in_the_camera_frame() {
    let mut h = aneurysm();
    let before = h.state().state.scene.clone().unwrap().camera;
    h.key_down(Key::W);
    for _ in 0..10 {
        h.step();
    }
    h.key_up(Key::W);
    settle(&mut h);
    let moved = h.state().state.scene.clone().unwrap().camera;
    let delta = moved.position - before.position;
    assert!(delta.length() > 0.0, "W moves the camera");
    assert!(delta.normalize().dot(before.forward()) > 0.999, "along its own forward axis: {delta}");
    assert_eq!(moved.orientation, before.orientation);

    h.key_down(Key::ArrowRight);
    for _ in 0..10 {
        h.step();
    }
    h.key_up(Key::ArrowRight);
    settle(&mut h);
    let turned = h.state().state.scene.clone().unwrap().camera;
    // Turning right is a right-multiplication by a rotation about the camera's own up axis.
    let relative = moved.orientation.inverse() * turned.orientation;
    let (axis, angle) = relative.to_axis_angle();
    assert!(angle > 0.01, "the arrow key turns the camera");
    // `to_axis_angle` gives angles of 0 to π, so the sense is in the axis: turning right is a
    // positive turn about the camera's down axis (−y in its own frame).
    assert!((axis - Vec3::NEG_Y).length() < 1e-3, "{axis} {angle}");
    assert!(turned.forward().dot(moved.right()) > 0.0, "towards the camera's right");
    assert_eq!(turned.position, moved.position);

    h.key_down(Key::D);
    for _ in 0..5 {
        h.step();
    }
    h.key_up(Key::D);
    settle(&mut h);
    let strafed = h.state().state.scene.clone().unwrap().camera;
    let d = strafed.position - turned.position;
    assert!(d.normalize().dot(turned.right()) > 0.999, "D strafes along the camera's right: {d}");
}

#[test]
fn hud_pads_move_and_turn_the_camera() {
    let mut h = aneurysm();
    let rect = view_rect(&h);
    let pads = vena_app::hud::pads(rect);
    // Hold the move pad's top end: forward.
    let before = h.state().state.scene.clone().unwrap().camera;
    let top = pads[0].centre - Vec2::new(0.0, pads[0].a * 0.85);
    pointer(&mut h, egui::Event::PointerMoved(top));
    button(&mut h, top, true);
    for _ in 0..8 {
        h.step();
    }
    assert!(h.state().control.pad_active.is_some(), "the pad is shown pressed (with its arrow)");
    let pressed_picture = h.render().unwrap();
    button(&mut h, top, false);
    settle(&mut h);
    let after = h.state().state.scene.clone().unwrap().camera;
    let delta = after.position - before.position;
    assert!(delta.length() > 0.0 && delta.normalize().dot(before.forward()) > 0.999, "forward: {delta}");
    assert_eq!(
        h.state().state.scene.clone().unwrap().model_rotation,
        glam::Quat::IDENTITY,
        "the pad does not turn the model"
    );
    let released_picture = h.render().unwrap();
    assert_ne!(pressed_picture.as_raw(), released_picture.as_raw(), "the arrow is drawn while the pad is held");

    // Hold the turn pad's right end: roll right, position unchanged.
    let right = pads[1].centre + Vec2::new(pads[1].a * 0.85, 0.0);
    pointer(&mut h, egui::Event::PointerMoved(right));
    button(&mut h, right, true);
    for _ in 0..8 {
        h.step();
    }
    button(&mut h, right, false);
    settle(&mut h);
    let rolled = h.state().state.scene.clone().unwrap().camera;
    assert_eq!(rolled.position, after.position);
    let (axis, angle) = (after.orientation.inverse() * rolled.orientation).to_axis_angle();
    assert!(angle > 0.01 && (axis.z.abs() - 1.0).abs() < 1e-3, "a roll about the line of sight: {axis} {angle}");
    assert!(rolled.up().dot(after.right()) > 0.0, "rolled clockwise: the up axis leans right");

    // The centre circle turns in proportion: a point right of centre yaws right.
    let c = pads[1].centre + Vec2::new(pads[1].circle_radius * 0.5, 0.0);
    pointer(&mut h, egui::Event::PointerMoved(c));
    button(&mut h, c, true);
    for _ in 0..8 {
        h.step();
    }
    button(&mut h, c, false);
    settle(&mut h);
    let yawed = h.state().state.scene.clone().unwrap().camera;
    assert!(yawed.forward().dot(rolled.right()) > 0.0, "turned right");
}

#[test]
fn settings_survive_a_corrupt_file_and_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("settings.ron");
    std::fs::write(&path, "(version: 1, render: (shading: !!!").unwrap();
    let mut h = harness(None, SettingsStore::at(&path));
    assert!(h.state().state.notices.iter().any(|(n, _)| n.contains("damaged")), "a notice says what happened");
    assert_eq!(h.state().state.models.base.as_ref().unwrap().path, None, "the sample opens");
    h.key_press(Key::Num2);
    h.key_press(Key::H);
    settle(&mut h);
    h.state_mut().save_settings();
    let (saved, notice) = SettingsStore::at(&path).load();
    assert_eq!(notice, None);
    assert_eq!(saved.render.shading, ShadingMode::Diffuse);
    assert!(!saved.hud);
    // A new viewer starts with them.
    let h2 = harness(None, SettingsStore::at(&path));
    assert_eq!(h2.state().state.settings.render.shading, ShadingMode::Diffuse);
}

#[test]
fn help_lists_every_binding() {
    let mut h = aneurysm();
    h.key_press(Key::F1);
    settle(&mut h);
    assert!(h.state().help_open);
    let lines = vena_app::help::help_lines();
    for b in BINDINGS {
        let (keys, what) = (key_text(b), b.action.label());
        assert!(lines.iter().any(|(k, w)| *k == keys && *w == what), "{keys} — {what} missing from the help");
    }
    for (keys, what) in &lines {
        // Each line is on screen: its key and its description.
        assert!(h.query_all_by_label(what).count() >= 1, "{what}");
        assert!(h.query_all_by_label(keys).count() >= 1, "{keys}");
    }
}

#[test]
fn save_image_writes_the_view_at_full_resolution() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = aneurysm();
    let out = dir.path().join("view.png");
    h.state_mut().save_image(Some(out.clone()));
    // Written by a worker once the full picture is finished, with a notice.
    wait_until(&mut h, |app| app.state.notices.iter().any(|(n, _)| n.starts_with("Saved")));
    let saved = image::open(&out).unwrap().to_rgba8();
    let rect = view_rect(&h);
    assert_eq!((saved.width() as f32, saved.height() as f32), (rect.width().round(), rect.height().round()));
    // The very picture on screen, where no HUD pad covers it (nor a notice: the saved one, and
    // that the file does not say its units).
    h.state_mut().state.notices.clear();
    h.run_steps(2);
    let window = h.render().unwrap();
    let (x, y) = (rect.min.x as u32 + saved.width() / 5, rect.min.y as u32 + saved.height() / 8);
    let (w, hh) = (saved.width() * 3 / 5, saved.height() * 5 / 8);
    let shown = image::imageops::crop_imm(&window, x, y, w, hh).to_image();
    let saved_part = image::imageops::crop_imm(&saved, x - rect.min.x as u32, y - rect.min.y as u32, w, hh).to_image();
    assert!(shown == saved_part, "the saved picture is the one in the view");
}

#[test]
fn subdivision_keys_make_levels_in_the_background_and_come_back_at_once() {
    let mut h = aneurysm();
    let base = h.state().state.models.base.as_ref().unwrap().mesh.triangle_count();
    // A level asked for while the model is still checked edge by edge waits for the check (on a
    // loaded machine the check can outlast the first picture): start from a quiet viewer.
    wait_until(&mut h, |app| !app.state.models.busy());
    h.key_press(Key::Plus);
    h.step();
    assert!(h.state().state.models.subdivide.is_some(), "the level is made in the background");
    wait_until(&mut h, |app| app.state.models.subdivide.is_none());
    assert_eq!(h.state().state.models.level, 1);
    assert_eq!(h.state().shown().unwrap().mesh.triangle_count(), base * 6, "the original scheme: 6 per triangle");
    let subdivided_picture = h.render().unwrap();
    h.key_press(Key::Minus);
    settle(&mut h);
    assert_eq!(h.state().state.models.level, 0);
    assert!(h.state().state.models.subdivide.is_none());
    assert_ne!(h.render().unwrap().as_raw(), subdivided_picture.as_raw(), "the picture follows the level");
    h.key_press(Key::Plus);
    h.step();
    assert!(
        h.state().state.models.subdivide.is_none() && h.state().state.models.level == 1,
        "a level already made comes back at once"
    );
    // Loop instead: the levels made the other way are dropped by the viewer itself, and the next
    // level has 4 triangles per triangle.
    h.state_mut().state.settings.subdivision.loop_scheme = true;
    h.step();
    assert!(h.state().state.models.levels.is_empty(), "the levels of the original scheme are dropped");
    assert_eq!(h.state().state.models.level, 0);
    h.key_press(Key::Plus);
    wait_until(&mut h, |app| app.state.models.subdivide.is_none() && app.state.models.level == 1);
    assert_eq!(h.state().shown().unwrap().mesh.triangle_count(), base * 4);
    assert!(h.state().shown().unwrap().name().contains("subdivided ×1"));
}

/// The window's pixels inside the 3D view, and the view's top row in window pixels.
fn view_pixels(h: &mut Harness<'_, VenaApp>) -> (image::RgbaImage, u32) {
    settle(h);
    let window = h.render().expect("render the window");
    let ppp = h.ctx.pixels_per_point();
    let r = view_rect(h);
    let (x, y) = ((r.min.x * ppp).round() as u32, (r.min.y * ppp).round() as u32);
    let (w, hgt) = ((r.width() * ppp).round() as u32, (r.height() * ppp).round() as u32);
    (image::imageops::crop_imm(&window, x, y, w, hgt).to_image(), y)
}

#[test]
fn stereo_toggle_interlaces_screen_rows_and_is_kept_in_the_settings() {
    use vena_render::StereoMode;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("settings.ron");
    let mut h = harness(Some(corpus("vascular/aneurisk_C0015_ica_vampy.vtp")), SettingsStore::at(&path));
    h.key_press(Key::H); // The pads would cover part of the view.
    // So would the notice that the file's units are unknown, fading as the pictures are taken.
    h.state_mut().state.notices.clear();
    h.state_mut().state.settings.stereo.separation = 4.0;
    let (mono, _) = view_pixels(&mut h);
    h.key_press(Key::F3);
    let (rows, top) = view_pixels(&mut h);
    // The menu bar puts the view's first row on an odd screen row, so counting rows from the view
    // instead of the screen would fail below.
    assert_eq!(top % 2, 1, "the view's top row ({top}) is no longer odd: move the view to keep this test sharp");
    assert!(h.state().state.settings.stereo.on);
    assert_eq!(h.state().state.settings.stereo.mode, StereoMode::RowInterlaced, "stereo starts row-interlaced");
    assert_ne!(rows, mono);
    let mut eye = |mode| {
        h.state_mut().state.settings.stereo.mode = mode;
        view_pixels(&mut h).0
    };
    let (left, right) = (eye(StereoMode::Left), eye(StereoMode::Right));
    assert_ne!(left, right);
    for (x, y, p) in rows.enumerate_pixels() {
        // Even rows of the screen (not of the view) are the left eye's.
        let expected = if (top + y) % 2 == 0 { left.get_pixel(x, y) } else { right.get_pixel(x, y) };
        assert_eq!(p, expected, "view pixel ({x}, {y}), screen row {}", top + y);
    }
    h.state_mut().state.settings.stereo.mode = StereoMode::RowInterlaced;
    h.key_press(Key::F4);
    let (swapped, _) = view_pixels(&mut h);
    assert!(h.state().state.settings.stereo.swap_eyes);
    for (x, y, p) in swapped.enumerate_pixels() {
        let expected = if (top + y) % 2 == 0 { right.get_pixel(x, y) } else { left.get_pixel(x, y) };
        assert_eq!(p, expected, "swapped: view pixel ({x}, {y})");
    }
    // The status bar says so, and the settings keep it.
    assert!(h.query_all_by_label_contains("stereo: Row-interlaced").count() >= 1);
    h.state_mut().save_settings();
    let (saved, _) = SettingsStore::at(&path).load();
    assert!(saved.stereo.on && saved.stereo.swap_eyes);
    assert_eq!((saved.stereo.mode, saved.stereo.separation), (StereoMode::RowInterlaced, 4.0));
    // Off again: the mono picture.
    h.key_press(Key::F3);
    h.key_press(Key::F4);
    assert_eq!(view_pixels(&mut h).0, mono);
}

#[test]
fn the_name_sample_opens_the_built_in_sample() {
    let h = harness(Some(PathBuf::from(vena_mesh::samples::SAMPLE_NAME)), SettingsStore::none());
    let app = h.state();
    assert!(app.state.errors.is_empty(), "{:?}", app.state.errors);
    let model = app.state.models.base.as_ref().unwrap();
    assert_eq!(model.path, None, "the built-in sample, not a file");
    assert_eq!(model.mesh.triangle_count(), vena_mesh::samples::neck_veins().triangle_count());
}

#[test]
fn a_benchmark_whose_model_cannot_be_opened_stops_with_the_error() {
    let mut h = Harness::builder().wgpu().with_size(SIZE).build_eframe(|cc| {
        let mut startup = Startup::new(SettingsStore::none(), Some(PathBuf::from("/no/such/model.obj")));
        startup.benchmark_frames = Some(5);
        VenaApp::new(cc, startup)
    });
    let failure = h.state().failure();
    wait_until(&mut h, |_| failure.lock().unwrap().is_some());
    let why = failure.lock().unwrap().clone().unwrap();
    assert!(why.contains("Could not open model.obj") && why.contains("/no/such/model.obj"), "{why}");
}

#[test]
fn a_saved_wireframe_is_drawn_on_every_model_shown() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("settings.ron");
    let mut s = vena_app::Settings::default();
    s.render.wireframe = true;
    s.hud = false;
    SettingsStore::at(&path).save(&s).unwrap();
    let mut h = harness(Some(corpus("vascular/aneurisk_C0015_ica_vampy.vtp")), SettingsStore::at(&path));
    let has_wireframe = |app: &VenaApp| app.shown().and_then(|m| m.gpu.as_ref()).is_some_and(|g| g.has_wireframe());
    wait_until(&mut h, has_wireframe);
    let (wired, _) = view_pixels(&mut h);
    h.key_press(Key::L);
    let (bare, _) = view_pixels(&mut h);
    assert!(wired.pixels().zip(bare.pixels()).filter(|(a, b)| a != b).count() > 1000, "the wireframe is drawn");
    // On again, one level up and back to the model as loaded: each shown model has its edges.
    h.key_press(Key::L);
    h.key_press(Key::Plus);
    wait_until(&mut h, |app| app.state.models.subdivide.is_none() && app.state.models.level == 1);
    wait_until(&mut h, has_wireframe);
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::Num0);
    settle(&mut h);
    assert_eq!(h.state().state.models.level, 0, "Ctrl+0: back to the model as loaded");
    assert!(has_wireframe(h.state()));
    assert_eq!(view_pixels(&mut h).0, wired, "the same wireframe picture as before");
}

#[test]
fn cancelled_loads_are_silent_and_models_are_told_apart() {
    let mut h = aneurysm();
    let first = h.state().state.models.base.as_ref().unwrap().generation;
    let ctx = h.ctx.clone();
    h.state_mut().open(Some(corpus("vascular/aneurisk_C0015_ica_vampy.obj")), &ctx);
    h.key_press(Key::Escape);
    wait_until(&mut h, |app| app.state.models.load.is_none());
    assert!(h.state().state.errors.is_empty(), "a cancelled load says nothing: {:?}", h.state().state.errors);
    h.state_mut().open(Some(corpus("vascular/aneurisk_C0015_ica_vampy.obj")), &ctx);
    wait_until(&mut h, |app| app.state.models.load.is_none());
    let second = h.state().state.models.base.as_ref().unwrap().generation;
    assert_ne!(first, second, "a new model, a new generation (the view's cache keys on it)");
    // The same without a race: a reader's own cancellation is the typed Cancelled, which the
    // viewer keeps quiet about, while a failure is shown.
    let options = vena_mesh::LoadOptions {
        cancel: Arc::new(std::sync::atomic::AtomicBool::new(true)).into(),
        ..Default::default()
    };
    let e = vena_mesh::load_with(corpus("vascular/aneurisk_C0015_ica_vampy.obj"), &options).unwrap_err();
    assert_eq!(JobError::from(e), JobError::Cancelled);
    for (outcome, shown) in [(JobError::Cancelled, false), (JobError::failed("the disk is gone"), true)] {
        h.state_mut().state.models.load = Some(Job::spawn("a test", "Reading", ctx.clone(), move |_, _| Err(outcome)));
        wait_until(&mut h, |app| app.state.models.load.is_none());
        assert_eq!(
            h.state().state.errors.iter().any(|e| e.contains("the disk is gone")),
            shown,
            "{:?}",
            h.state().state.errors
        );
        assert_eq!(h.state().state.models.base.as_ref().unwrap().generation, second, "the model shown stays");
    }
}

#[test]
fn keys_still_work_after_a_menu_click_and_ctrl_shortcuts_while_typing() {
    let mut h = aneurysm();
    h.get_by_label("View").click();
    settle(&mut h);
    h.get_by_label_contains("Wireframe").click();
    settle(&mut h);
    assert!(h.state().state.settings.render.wireframe, "the menu's checkbox ticked");
    h.key_press(Key::Escape);
    h.key_press(Key::Num2);
    settle(&mut h);
    assert_eq!(
        h.state().state.settings.render.shading,
        ShadingMode::Diffuse,
        "a clicked widget does not take the keys"
    );
    // While a path is typed, plain keys are text, but Ctrl shortcuts still act.
    h.state_mut().open_path_open = true;
    settle(&mut h);
    h.get_by_role(egui::accesskit::Role::TextInput).focus();
    settle(&mut h);
    h.key_press(Key::Num4);
    settle(&mut h);
    assert_eq!(h.state().state.settings.render.shading, ShadingMode::Diffuse, "typing a 4 is not shading mode 4");
    h.key_press_modifiers(egui::Modifiers::COMMAND, Key::Num5);
    settle(&mut h);
    let top = h.state().state.scene.clone().unwrap().camera.orientation;
    assert_eq!(top, vena_camera::StandardView::Top.orientation(), "Ctrl+5 (top view) acts while typing");
}

#[test]
fn plus_twice_makes_two_levels() {
    let mut h = aneurysm();
    for level in 1..=2 {
        h.key_press(Key::Plus);
        h.step();
        wait_until(&mut h, |app| app.state.models.subdivide.is_none());
        assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
        assert_eq!(h.state().state.models.level, level);
    }
    assert_eq!(h.state().shown().unwrap().mesh.triangle_count(), 7485 * 36);
}

#[test]
fn a_large_level_shows_its_stand_in_at_once_and_its_full_picture_a_few_frames_later() {
    let mut h = harness(None, SettingsStore::none());
    let on_screen = |h: &Harness<'_, VenaApp>| h.state().on_screen().expect("a picture");
    settle(&mut h);
    assert!(on_screen(&h).full && on_screen(&h).level == 0);
    h.key_press(Key::Plus);
    h.step();
    wait_until(&mut h, |app| app.state.models.subdivide.is_none() && app.state.models.level == 1);
    // The sample's level 1 (775 k triangles) first as its stand-in, drawn in parts, within a few
    // frames of its arrival…
    let frames_to = |h: &mut Harness<'_, VenaApp>, level| {
        // A few frames; more on a busy machine, where the parts become small.
        (0..100).find(|_| {
            let there = on_screen(h).level == level;
            if !there {
                h.step();
            }
            there
        })
    };
    frames_to(&mut h, 1);
    let first = on_screen(&h);
    assert_eq!(first.level, 1, "the new level is on screen within a few frames");
    assert!(!first.full && first.drawing, "as its stand-in, while the full picture is drawn: {first:?}");
    assert!(first.triangles < 100_000, "{first:?}");
    let stand_in = h.render().unwrap();
    // …then in full, drawn in parts over several frames, none of which shows a half-drawn picture.
    let mut frames = 0;
    while !on_screen(&h).full {
        assert!(on_screen(&h).triangles == first.triangles);
        h.step();
        frames += 1;
        assert!(frames < 500, "the full picture comes");
    }
    // Then smoothed over the next frames (jittered pictures averaged), each showing the full picture.
    let mut smoothing = 0;
    while on_screen(&h).drawing {
        h.step();
        smoothing += 1;
        assert!(on_screen(&h).full, "the mean of full pictures, frame {smoothing}");
        assert!(smoothing < 500, "the picture at rest is finished");
    }
    assert!(smoothing >= vena_render::accumulate::SAMPLES as usize - 1, "{smoothing} frames of smoothing");
    let full = on_screen(&h);
    let triangles = h.state().shown().unwrap().mesh.triangle_count();
    // In full, or at a level of detail if those were made meanwhile.
    assert!(full.level == 1 && full.triangles <= triangles && !full.drawing, "{full:?}");
    assert!(frames >= 2, "775 k triangles on lavapipe take several parts ({frames} frames)");
    assert_ne!(h.render().unwrap().as_raw(), stand_in.as_raw(), "the full picture replaces the stand-in");
    // Back to the model as loaded (129 k triangles, no stand-in), drawn in a few parts…
    h.key_press(Key::Minus);
    settle(&mut h);
    assert_eq!((on_screen(&h).level, on_screen(&h).full), (0, true));
    // …and forward to the level made already: on screen as soon as its stand-in is drawn.
    h.key_press(Key::Plus);
    h.step();
    assert!(frames_to(&mut h, 1).is_some(), "a cached level comes back within a few frames");
}

#[test]
fn past_the_gpu_budget_the_least_recently_shown_levels_let_their_buffers_go_and_come_back() {
    let mut h = harness(None, SettingsStore::none());
    // Room for level 2 of the sample (4.65 M triangles, about 120 MB) and little else.
    h.state_mut().state.models.gpu_budget = vena_app::models::GpuBudget(130 << 20);
    for level in 1..=2 {
        h.key_press(Key::Plus);
        h.step();
        wait_until(&mut h, |app| app.state.models.subdivide.is_none() && app.state.models.level == level);
    }
    settle(&mut h);
    let on_gpu = |h: &Harness<'_, VenaApp>| {
        let m = &h.state().state.models;
        let all: Vec<bool> = m.base.iter().chain(&m.levels).map(|m| m.gpu.is_some()).collect();
        all
    };
    assert_eq!(on_gpu(&h), [false, false, true], "only the shown level keeps its buffers");
    assert!(h.state().state.models.levels.iter().all(|l| l.proxy.is_some()), "the stand-ins stay");
    // Back to level 1: its stand-in at once, its buffers uploaded in a worker, then in full.
    h.key_press(Key::Minus);
    h.step();
    for _ in 0..100 {
        if h.state().on_screen().unwrap().level == 1 {
            break;
        }
        h.step();
    }
    let first = h.state().on_screen().unwrap();
    assert_eq!((first.level, first.full), (1, false), "{first:?}");
    wait_until(&mut h, |app| app.on_screen().is_some_and(|s| s.level == 1 && s.full && !s.drawing));
    settle(&mut h);
    assert_eq!(on_gpu(&h), [false, true, false], "level 2, shown least recently, let its buffers go");
}

/// Opens `mesh`, saved as a binary PLY, in a viewer, and steps until the model is shown.
fn shown(mesh: &vena_mesh::Mesh, name: &str) -> (Harness<'static, VenaApp>, PathBuf) {
    let dir = std::env::temp_dir().join(format!("vena-viewer-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.ply"));
    vena_mesh::save(mesh, &path, vena_mesh::WriteFormat::PlyBinary).unwrap();
    let settings = SettingsStore::none();
    let file = path.clone();
    let mut h = Harness::builder()
        .wgpu()
        .with_size(SIZE)
        .build_eframe(move |cc| VenaApp::new(cc, Startup::new(settings, Some(file.clone()))));
    let start = Instant::now();
    while h.state().state.models.base.is_none() {
        assert!(start.elapsed() < Duration::from_secs(120), "timed out waiting for the model");
        h.step();
    }
    (h, dir)
}

/// A file wound inside out is shown turned outward at once (by its volume) and checked edge by
/// edge in a worker afterwards; a level asked for meanwhile waits for the check.
#[test]
fn a_file_turned_inside_out_is_shown_turned_outward_at_once_and_checked_afterwards() {
    let vessel = vena_mesh::load(corpus("vascular/aneurisk_C0015_ica_vampy.vtp")).unwrap();
    let mut inside_out = vessel.clone();
    inside_out.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    let (mut h, dir) = shown(&inside_out, "inside-out");
    // The frame that took the model started its check, whose result a later pass can take (egui
    // may run a frame twice, and the check of 7 k triangles is quick): this is the model as
    // loading turned it, shown before its check ended.
    let ctx = h.ctx.clone();
    let app = h.state_mut();
    let first = app.state.models.base.as_ref().unwrap();
    let times = app.state.models.times;
    assert!(times.oriented.is_none_or(|o| Some(o) > times.shown), "shown before the edge check: {times:?}");
    let checked = first.oriented;
    assert!(checked || !first.closed, "nothing culled before the check");
    assert_eq!(first.mesh.triangles, vessel.triangles, "turned outward by loading");
    assert_eq!(first.mesh.normals, vessel.normals);
    let first_generation = first.generation;
    assert!(app.state.notices.iter().any(|(n, _)| n.contains("faced inward")), "{:?}", app.state.notices);
    app.state.models.subdivide_more(None, &ctx).unwrap();
    assert!(checked || app.state.models.subdivide.is_none(), "the level waits for the check");

    wait_until(&mut h, |app| !app.state.models.busy() && app.state.models.level == 1);
    let app = h.state();
    let base = app.state.models.base.as_ref().unwrap();
    assert!(base.oriented);
    assert_eq!(base.generation, first_generation, "nothing flipped: the same model (and picture)");
    assert_eq!(base.mesh.triangles, vessel.triangles);
    let options = vena_mesh::subdivide::SubdivideOptions { levels: 1, ..app.state.settings.subdivision.options() };
    let expected = vena_mesh::subdivide::subdivide(&vessel, &options).unwrap();
    assert!(app.state.models.levels[0].mesh.triangles == expected.triangles, "the level is of the oriented model");
    let times = app.state.models.times;
    assert!(times.shown.unwrap() <= times.oriented.unwrap(), "{times:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A file with faces wound against their neighbours is shown at once and replaced by the
/// consistent model once the worker's edge check has flipped them.
#[test]
fn a_file_wound_inconsistently_is_made_consistent_afterwards() {
    let vessel = vena_mesh::load(corpus("vascular/aneurisk_C0015_ica_vampy.vtp")).unwrap();
    let mut mixed = vessel.clone();
    mixed.triangles.iter_mut().step_by(7).for_each(|t| t.swap(1, 2));
    let (mut h, dir) = shown(&mixed, "mixed");
    let first = h.state().state.models.base.as_ref().unwrap();
    assert!(!first.oriented);
    assert_ne!(first.mesh.triangles, vessel.triangles, "the check has not run yet");
    let first_generation = first.generation;
    wait_until(&mut h, |app| !app.state.models.busy() && app.state.models.base.as_ref().is_some_and(|b| b.oriented));
    let app = h.state();
    let base = app.state.models.base.as_ref().unwrap();
    assert_ne!(base.generation, first_generation, "flipped triangles make a new model (and picture)");
    assert_eq!(base.mesh.triangles, vessel.triangles, "made consistent and outward as loading would have");
    assert_eq!(base.mesh.normals, vessel.normals);
    assert!(app.state.notices.iter().any(|(n, _)| n.contains("flipped to match")), "{:?}", app.state.notices);
    std::fs::remove_dir_all(&dir).ok();
}

/// View ▸ Anti-aliasing chooses how edges are smoothed; automatic is jittered pictures averaged
/// on lavapipe.
#[test]
fn the_anti_aliasing_menu_chooses_fxaa_msaa_accumulation_or_none() {
    use vena_render::AntiAliasing;
    let mut h = aneurysm();
    assert_eq!(h.state().state.settings.render.aa, AntiAliasing::Auto, "the default");
    let auto = view_pixels(&mut h).0;
    let mut pictures = Vec::new();
    let accumulate = AntiAliasing::Accumulate.label(4);
    for (label, aa) in [
        (accumulate.as_str(), AntiAliasing::Accumulate),
        ("FXAA", AntiAliasing::Fxaa),
        ("4× MSAA", AntiAliasing::Msaa),
        ("Off", AntiAliasing::Off),
    ] {
        h.get_by_label("View").click();
        settle(&mut h);
        h.get_by_label("Anti-aliasing").hover();
        settle(&mut h);
        h.get_by_label(label).click();
        settle(&mut h);
        assert_eq!(h.state().state.settings.render.aa, aa, "{label}");
        h.key_press(Key::Escape);
        // The pointer away, as for the first picture (kittest draws it).
        h.event(egui::Event::PointerGone);
        pictures.push(view_pixels(&mut h).0);
    }
    assert!(pictures[0] == auto, "automatic is accumulation on a software renderer");
    for i in 0..pictures.len() {
        for j in i + 1..pictures.len() {
            assert!(pictures[i] != pictures[j], "modes {i} and {j} draw alike");
        }
    }
}

/// A large model gets levels of detail in a worker; then it moves as its own coarser levels (not
/// the clustered stand-in) and rests at a level whose error is under half a pixel.
#[test]
fn a_large_model_moves_and_rests_at_its_levels_of_detail() {
    let mut h = harness(None, SettingsStore::none());
    h.key_press(Key::Plus);
    h.step();
    // The sample's level 1: 775,080 triangles.
    wait_until(&mut h, |app| app.state.models.level == 1 && !app.state.models.busy());
    settle(&mut h);
    let model = h.state().shown().unwrap();
    let gpu = model.gpu.as_ref().expect("on the GPU");
    assert!(gpu.level_count() >= 3, "{} levels", gpu.level_count());
    let levels: Vec<usize> = (1..=gpu.level_count()).map(|k| gpu.triangles_at(k) as usize).collect();
    let (all, proxy) = (model.mesh.triangle_count(), model.proxy_triangles);
    // While the pointer drags, the picture is one of the model's levels.
    let c = view_centre(&h);
    let button = egui::PointerButton::Primary;
    pointer(&mut h, egui::Event::PointerMoved(c));
    pointer(&mut h, egui::Event::PointerButton { pos: c, button, pressed: true, modifiers: egui::Modifiers::NONE });
    // The picture at rest stays until the first moving picture, drawn in parts, is finished.
    let (mut moving_pictures, mut i) = (0, 0);
    while moving_pictures < 4 && i < 60 {
        i += 1;
        pointer(&mut h, egui::Event::PointerMoved(c + Vec2::new(i as f32, 0.0)));
        let moving = h.state().on_screen().unwrap();
        if moving_pictures > 0 || !moving.full {
            moving_pictures += 1;
            assert!(!moving.full, "{moving:?}");
            assert!(
                levels.contains(&moving.triangles),
                "moving as a level ({levels:?}), not {moving:?} (stand-in {proxy})"
            );
        }
    }
    assert!(moving_pictures == 4, "moving pictures within a few frames: {moving_pictures} of {i}");
    let last = c + Vec2::new(i as f32, 0.0);
    pointer(&mut h, egui::Event::PointerButton { pos: last, button, pressed: false, modifiers: egui::Modifiers::NONE });
    // A moment after the motion stops, the full picture.
    wait_until(&mut h, |app| app.on_screen().is_some_and(|s| s.full && !s.drawing));
    let rest = h.state().on_screen().unwrap();
    assert!(rest.full && levels.contains(&rest.triangles), "at rest, a level of the {all} triangles: {rest:?}");
}

#[test]
fn anatomy_keys_compute_centrelines_colour_branches_and_list_them() {
    let mut h = aneurysm();
    h.key_press(Key::H); // The pads would cover part of the view.
    let (plain, _) = view_pixels(&mut h);
    h.key_press(Key::C);
    wait_until(&mut h, |app| app.features.anatomy.result.is_some());
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
    assert!(
        h.state().state.notices.iter().any(|(n, _)| n.starts_with("Centrelines: 3 ends, 3 branches, 1 bifurcations"))
    );
    let (lines, _) = view_pixels(&mut h);
    assert_ne!(plain, lines, "the centrelines are drawn over the view");
    // Coloured by branch, the red surface turns partly blue and green (Okabe–Ito colours).
    h.key_press(Key::B);
    h.step();
    let generation = h.state().shown().unwrap().generation;
    wait_until(&mut h, |app| app.features.colouring.colour_by(generation).is_some());
    let (coloured, _) = view_pixels(&mut h);
    let bluish =
        |img: &image::RgbaImage| img.pixels().filter(|p| u16::from(p[2]) > u16::from(p[0]) + 40 && p[2] > 90).count();
    assert!(bluish(&coloured) > 20 * bluish(&lines).max(50), "{} bluish pixels", bluish(&coloured));
    // The list of branches, and the marks.
    h.key_press(Key::N);
    h.run_steps(2);
    assert!(h.state().features.anatomy.list_open);
    let _ =
        h.get_by_label("3 ends (source: end 0), 3 branches, 1 bifurcations. Lengths and radii in model units (the file does not say what they are).");
    // Issue 34: a click on a branch's least radius takes the camera there.
    let c = h.state().features.anatomy.result.as_ref().unwrap().centrelines.clone();
    let least = c.branches[1].inscribed_radius.unwrap();
    let before = h.state().state.scene.as_ref().unwrap().camera.position;
    h.get_all_by_label(&format!("{:.3}", least.min)).next().unwrap().click();
    h.run_steps(2);
    let scene = h.state().state.scene.clone().unwrap();
    let (place, radius) = c.place(1, least.min_at).unwrap();
    let to = scene.model_matrix().transform_point3(place) - scene.camera.position;
    assert_ne!(scene.camera.position, before);
    assert!(to.normalize().dot(scene.camera.forward()) > 0.999, "the camera looks past the place: {to}");
    assert!(
        (to.length() - 12.0 * radius).abs() < 0.01 * to.length(),
        "{} from a place of radius {radius}",
        to.length()
    );
    h.key_press(Key::N);
    h.key_press(Key::M);
    let (marked, _) = view_pixels(&mut h);
    assert_ne!(marked, coloured);
    // C again hides the lines; another model forgets them.
    h.key_press(Key::C);
    h.step();
    assert!(!h.state().features.anatomy.show);
    let ctx = h.ctx.clone();
    h.state_mut().open(None, &ctx);
    wait_until(&mut h, |app| {
        app.state.models.load.is_none() && app.state.models.base.as_ref().is_some_and(|m| m.path.is_none())
    });
    assert!(h.state().features.anatomy.result.is_none());
}

/// Issue 28 (2): Shift+N plots the sections along a branch; hovering the plot draws that section
/// on the model, a click looks along the vessel there, the branch list's "sections" link changes
/// the branch, and Esc closes the panel.
#[test]
fn sections_panel_plots_a_branch_shows_the_hovered_section_and_looks_along_it() {
    use vena_app::panels::PanelId;
    let mut h = aneurysm();
    h.key_press(Key::H);
    h.key_press_modifiers(egui::Modifiers::SHIFT, Key::N);
    wait_until(&mut h, |app| app.features.sections.taken.is_some());
    assert!(h.state().features.sections.open && !h.state().features.anatomy.list_open, "Shift+N is not N");
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
    let c = h.state().features.anatomy.result.as_ref().unwrap().centrelines.clone();
    let t = h.state().features.sections.taken.as_ref().unwrap();
    let branch = &c.branches[0];
    assert_eq!(t.branch, 0);
    // Every fifth of a radius along the branch, a section of about the branch's own size.
    let spacing = branch.length / t.sections.len() as f32;
    let r = branch.inscribed_radius.unwrap().mean;
    assert!(
        t.sections.len() > 20 && spacing < 0.5 * r,
        "{} sections on {} (radius {r})",
        t.sections.len(),
        branch.length
    );
    let median = {
        let mut d: Vec<f32> = t.sections.iter().map(|a| a.section.diameter).collect();
        d.sort_by(f32::total_cmp);
        d[d.len() / 2]
    };
    assert!((median / (2.0 * r) - 1.0).abs() < 0.25, "median diameter {median} against 2 × {r}");
    let s = t.stenosis.clone().expect("a stenosis over the branch's statistics part");
    let over = t.over.unwrap();
    assert!((over.from..=over.to).contains(&s.at), "the narrowest lies where it is looked for");
    h.run_steps(2);
    let _ = h.get_by_label_contains("Narrowest:");
    let (plotted, _) = view_pixels(&mut h);
    // The plot's middle: the section there is drawn on the model.
    let rect = h.state().features.sections.plot_rect.expect("the diameters' plot is drawn");
    pointer(&mut h, egui::Event::PointerMoved(rect.center()));
    h.step();
    let hovered = h.state().features.sections.hovered.expect("the section under the plot's cursor");
    let t = h.state().features.sections.taken.as_ref().unwrap();
    let middle = t.sections[hovered].at;
    assert!(
        (middle - 0.5 * (t.sections[0].at + t.sections.last().unwrap().at)).abs() < 0.2 * branch.length,
        "{middle}"
    );
    let (shown, _) = view_pixels(&mut h);
    if let Ok(dir) = std::env::var("VENA_TEST_PICTURES") {
        plotted.save(format!("{dir}/sections-plotted.png")).unwrap();
        shown.save(format!("{dir}/sections-shown.png")).unwrap();
        h.render().unwrap().save(format!("{dir}/sections-window.png")).unwrap();
    }
    // The hovered section is yellow over the view.
    let yellow = |img: &image::RgbaImage| img.pixels().filter(|p| p[0] > 200 && p[1] > 180 && p[2] < 110).count();
    assert!(
        yellow(&shown) > 30 + yellow(&plotted),
        "yellow pixels: {} with the section, {} before",
        yellow(&shown),
        yellow(&plotted)
    );
    // A click looks along the vessel at it.
    button(&mut h, rect.center(), true);
    button(&mut h, rect.center(), false);
    h.run_steps(2);
    let t = h.state().features.sections.taken.as_ref().unwrap();
    let chosen = h.state().features.sections.chosen.expect("the clicked section");
    let a = &t.sections[chosen];
    let scene = h.state().state.scene.clone().unwrap();
    let forward = scene.model_rotation * a.direction;
    assert!(scene.camera.forward().dot(forward) > 0.999, "the camera looks along the vessel");
    let to = scene.model_matrix().transform_point3(a.centre) - scene.camera.position;
    assert!(to.normalize().dot(forward) > 0.999 && (to.length() - 6.0 * a.section.diameter).abs() < 0.01 * to.length());
    // The branch list's link takes another branch.
    h.key_press(Key::N);
    h.run_steps(2);
    h.get_all_by_label("sections").nth(1).expect("a link per branch").click();
    wait_until(&mut h, |app| app.features.sections.taken.as_ref().is_some_and(|t| t.branch == 1));
    assert_eq!(h.state().features.sections.branch, 1);
    assert!(h.state().features.sections.chosen.is_none(), "the old branch's section is forgotten");
    // Esc closes the topmost panel: the branch list first, then the sections.
    h.key_press(Key::Escape);
    h.key_press(Key::Escape);
    h.run_steps(2);
    assert!(!h.state().panel_open(PanelId::Sections) && !h.state().panel_open(PanelId::Branches));
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
}

/// Issue 27 (1): a DICOM folder dropped on the window opens as its largest series' surface.
#[test]
fn a_dropped_dicom_folder_opens_its_largest_series() {
    let mut h = aneurysm();
    let study = common::corpus_dir().join("dicom/study");
    drop_file(&mut h, &study);
    wait_until(&mut h, |app| {
        app.state.models.load.is_none()
            && app.state.models.base.as_ref().is_some_and(|m| m.path.as_deref() == Some(&study))
    });
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
    let m = h.state().state.models.base.as_ref().unwrap();
    assert!(m.mesh.triangles.len() > 100, "{} triangles", m.mesh.triangles.len());
    assert_eq!(m.units, vena_mesh::units::Units::Millimetres);
    // File > Open a DICOM folder… has its key.
    let key = vena_app::bindings::shortcut(vena_app::bindings::Action::OpenFolder).unwrap();
    assert_eq!(key_text(key), "Ctrl+Shift+O");
}

/// Issue 27 (2): Shift+V shows a volume's three slices; the wheel moves through one, a click puts
/// the others through the point, the cursor reads out the value, presets set the window, and the
/// surface is drawn where it cuts each slice.
#[test]
fn a_volume_shows_its_slices_with_readout_wheel_click_and_window() {
    use vena_volume::slice::Plane;
    let study = common::corpus_dir().join("dicom/study");
    let mut h = harness(Some(study), SettingsStore::none());
    h.key_press(Key::H);
    h.key_press_modifiers(egui::Modifiers::SHIFT, Key::V);
    h.run_steps(3);
    let s = &h.state().features.slices;
    assert!(s.open && s.volume.is_some());
    assert_eq!(s.window, (600.0, 170.0), "a CT opens in the CT angio window");
    for plane in Plane::ALL {
        let (slice, cuts) = s.shown(plane).expect("each plane drawn");
        assert!(slice.width > 4 && slice.height > 4, "{plane:?}");
        assert!(cuts > 4, "{plane:?}: the surface cuts it ({cuts} segments)");
    }
    // The value under the cursor is the volume's there.
    let rect = s.rects[0].unwrap();
    pointer(&mut h, egui::Event::PointerMoved(rect.center()));
    h.step();
    let (p, value) = h.state().features.slices.hovered.expect("a value under the cursor");
    let axial = h.state().features.slices.at[0];
    assert!((p.z - axial).abs() < 1e-6, "on the axial plane");
    let v = h.state().features.slices.volume.clone().unwrap();
    let ijk = v.ijk_to_lps.inverse().transform_point3(p);
    let near = ijk.round();
    let index = |q: glam::DVec3| q.x as usize + v.dims[0] * (q.y as usize + v.dims[1] * q.z as usize);
    let [lo, hi] = v.range();
    assert!(value >= lo && value <= hi, "{value} within the volume's range");
    if (ijk - near).length() < 0.05 {
        assert!((value - v.values.get(index(near))).abs() < 2.0, "{value} at voxel {near}");
    }
    if let Ok(dir) = std::env::var("VENA_TEST_PICTURES") {
        h.render().unwrap().save(format!("{dir}/slices-window.png")).unwrap();
    }
    // The wheel over the axial slice moves it.
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, 1.0),
        phase: egui::TouchPhase::Move,
        modifiers: egui::Modifiers::NONE,
        source: egui::MouseWheelSource::Wheel,
    });
    h.run_steps(3);
    let moved = h.state().features.slices.at[0];
    assert!((moved - axial).abs() > 0.1, "the wheel moved the axial slice: {axial} to {moved}");
    // A click puts the coronal and sagittal planes through the point.
    let at = rect.center() + egui::vec2(rect.width() * 0.2, -rect.height() * 0.1);
    pointer(&mut h, egui::Event::PointerMoved(at));
    button(&mut h, at, true);
    button(&mut h, at, false);
    h.run_steps(2);
    let (p, _) = h.state().features.slices.hovered.expect("under the cursor");
    let s = &h.state().features.slices;
    assert!((s.at[1] - p.y).abs() < 0.5 && (s.at[2] - p.x).abs() < 0.5, "{:?} through {p}", s.at);
    // A preset.
    h.state_mut().push(vena_app::bindings::Action::SlicesPreset(2));
    h.run_steps(2);
    assert_eq!(h.state().features.slices.window, (1800.0, 400.0));
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
}

/// Issue 27 (3): a seed clicked on a slice grows the vessel; its surface becomes the model, and
/// the slices stay where they were, now cut by the vessel's surface.
#[test]
fn a_seed_on_a_slice_segments_the_vessel_into_the_model() {
    use vena_app::bindings::Action;
    let cta = common::corpus_dir().join("volumes/synthetic_cta.nii.gz");
    let mut h = harness(Some(cta), SettingsStore::none());
    h.key_press_modifiers(egui::Modifiers::SHIFT, Key::V);
    h.run_steps(3);
    let at = h.state().features.slices.at;
    // Shift+click on the axial slice adds a seed there.
    let rect = h.state().features.slices.rects[0].expect("the axial slice");
    pointer(&mut h, egui::Event::PointerMoved(rect.center()));
    let shift = egui::Modifiers::SHIFT;
    let press = |pressed| egui::Event::PointerButton {
        pos: rect.center(),
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: shift,
    };
    h.event(egui::Event::ModifiersChanged(shift));
    pointer(&mut h, press(true));
    pointer(&mut h, press(false));
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run_steps(2);
    assert_eq!(h.state().features.slices.seeds.len(), 1, "Shift+click adds a seed");
    assert_eq!(h.state().features.slices.at, at, "and does not move the planes");
    h.state_mut().push(Action::SegmentClear);
    h.state_mut().push(Action::SegmentSeed { point: [0.0, 0.0, 10.0], stop: false });
    h.state_mut().push(Action::Segment);
    wait_until(&mut h, |app| {
        app.state.models.load.is_none()
            && app
                .state
                .models
                .base
                .as_ref()
                .is_some_and(|m| m.mesh.groups.first().is_some_and(|g| g.name == "segmented vessel"))
    });
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
    let m = h.state().state.models.base.as_ref().unwrap();
    assert!(m.volume.is_some() && m.closed, "the vessel keeps the volume and is closed");
    h.run_steps(3);
    let s = &h.state().features.slices;
    assert!(s.volume.is_some() && s.at == at && s.seeds.len() == 1, "the slices and the seed stay");
    assert!(
        s.shown(vena_volume::slice::Plane::Axial).is_some_and(|(_, cuts)| cuts > 4),
        "the vessel cuts the axial slice"
    );
    if let Ok(dir) = std::env::var("VENA_TEST_PICTURES") {
        settle(&mut h);
        h.render().unwrap().save(format!("{dir}/segmented.png")).unwrap();
    }
}

/// Issue 26 (9): in stereo the centrelines are drawn in both eyes (they were left out, drawn in
/// 2-D through the centre camera only): the rows of each eye change when they appear.
#[test]
fn centrelines_are_drawn_in_both_eyes_in_stereo() {
    let mut h = aneurysm();
    h.key_press(Key::H);
    h.key_press(Key::F3);
    h.key_press(Key::C);
    wait_until(&mut h, |app| app.features.anatomy.result.is_some());
    let (lines, top) = view_pixels(&mut h);
    // C again hides them: what changes is the lines.
    h.key_press(Key::C);
    h.step();
    assert!(!h.state().features.anatomy.show);
    let (plain, _) = view_pixels(&mut h);
    let changed = |parity: u32| {
        plain.enumerate_pixels().filter(|(x, y, p)| (y + top) % 2 == parity && lines.get_pixel(*x, *y) != *p).count()
    };
    let (even, odd) = (changed(0), changed(1));
    assert!(even > 100 && odd > 100, "changed pixels on even rows {even}, odd rows {odd}");
}

#[test]
fn colour_by_key_colours_the_surface_and_follows_the_level() {
    use vena_anatomy::field::{ColourSource, SurfaceField};
    let mut h = aneurysm();
    h.key_press(Key::H);
    let (plain, _) = view_pixels(&mut h);
    // V: mean curvature first, then Gaussian curvature, then the radius.
    for _ in 0..3 {
        h.key_press(Key::V);
        h.step();
    }
    assert_eq!(h.state().features.colouring.field, Some(ColourSource::Computed(SurfaceField::Radius)));
    let generation = h.state().shown().unwrap().generation;
    wait_until(&mut h, |app| app.features.colouring.colour_by(generation).is_some());
    let (coloured, _) = view_pixels(&mut h);
    assert_ne!(plain, coloured);
    let greenish = coloured.pixels().filter(|p| u16::from(p[1]) > u16::from(p[0]) + 30).count();
    assert!(greenish > 1000, "viridis shows: {greenish} greenish pixels");
    // A subdivided level gets its own values.
    h.key_press(Key::Plus);
    wait_until(&mut h, |app| app.state.models.subdivide.is_none() && app.state.models.level == 1);
    let level = h.state().shown().unwrap().generation;
    wait_until(&mut h, |app| app.features.colouring.colour_by(level).is_some());
    // V past the last field turns colouring off.
    h.key_press(Key::V);
    h.key_press(Key::V);
    h.step();
    assert_eq!(h.state().features.colouring.field, None);
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
}

#[test]
fn the_sample_opens_with_its_vessels_coloured_and_g_and_x_hide_colour_and_cut() {
    let mut h = harness(None, SettingsStore::none());
    h.key_press(Key::H);
    assert_eq!(h.state().features.groups.count(), 13, "the sample's 13 vessels");
    assert!(h.state().features.groups.by_group, "each vessel in its own colour");
    let styles = h.state().features.groups.styles();
    let mut colours: Vec<_> = styles.iter().map(|s| s.colour.unwrap().0).collect();
    colours.sort();
    colours.dedup();
    assert_eq!(colours.len(), 13, "13 distinct colours");
    let (coloured, _) = view_pixels(&mut h);
    // Several hues on screen: count the coarse hues of the lit pixels.
    let mut hues = std::collections::BTreeSet::new();
    for p in coloured.pixels().filter(|p| p[0].max(p[1]).max(p[2]) > 80) {
        hues.insert((p[0] / 64, p[1] / 64, p[2] / 64));
    }
    assert!(hues.len() >= 6, "{} coarse colours", hues.len());
    // G opens the list of the vessels by name; hiding one changes the picture, isolating shows it alone.
    h.key_press(Key::G);
    h.run_steps(2);
    assert!(h.state().features.groups.open);
    let _ = h.get_by_label("superior vena cava");
    h.key_press(Key::G);
    h.state_mut().features.groups.choices[0].visible = false;
    let (hidden, _) = view_pixels(&mut h);
    assert!(hidden != coloured, "hiding a vessel changes the picture");
    h.state_mut().features.groups.isolate(0);
    let (alone, _) = view_pixels(&mut h);
    // Vessel pixels are coloured; the background and the key's text are grey.
    let lit = |img: &image::RgbaImage| {
        img.pixels().filter(|p| i32::from(p[0].max(p[1]).max(p[2])) - i32::from(p[0].min(p[1]).min(p[2])) > 60).count()
    };
    assert!(lit(&alone) < lit(&coloured) / 2, "one vessel alone: {} of {} pixels", lit(&alone), lit(&coloured));
    h.state_mut().features.groups.isolate(0);
    assert!(h.state().features.groups.choices.iter().all(|c| c.visible), "isolate again shows all");
    // X cuts the model; the picture changes, and again X puts it back.
    let (whole, _) = view_pixels(&mut h);
    h.key_press(Key::X);
    h.step();
    assert!(h.state().features.clipping.on && h.state().features.clipping.open);
    let (cut, _) = view_pixels(&mut h);
    assert!(cut != whole, "the cut shows");
    h.key_press(Key::X);
    h.state_mut().features.clipping.open = false;
    let (back, _) = view_pixels(&mut h);
    assert!(back == whole, "without the cut, the whole model again");
    // Half transparent (View > Surface opacity), then one vessel alone (its opacity in the list).
    h.state_mut().state.settings.render.opacity = 0.5;
    let (glass, _) = view_pixels(&mut h);
    assert!(glass != whole, "a transparent surface looks different");
    h.state_mut().state.settings.render.opacity = 1.0;
    h.state_mut().features.groups.choices[12].opacity = 0.3;
    let (one, _) = view_pixels(&mut h);
    assert!(one != whole && one != glass, "one transparent vessel");
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
}

#[test]
fn groups_come_from_the_branches_or_the_connected_parts_and_go_back_to_the_files() {
    use vena_app::model::Grouping;
    let mut h = aneurysm();
    h.key_press(Key::H);
    let file = h.state().state.models.base.as_ref().unwrap().mesh.clone();
    let regrouped = |g: Grouping| {
        move |app: &VenaApp| app.state.models.base.as_ref().is_some_and(|b| b.grouping == g) && !app.state.models.busy()
    };
    // By branch: the centrelines are computed first, then each branch is a group in its own colour.
    h.state_mut().features.groups.wanted = Grouping::Branches;
    wait_until(&mut h, regrouped(Grouping::Branches));
    settle(&mut h);
    assert!(h.state().features.anatomy.result.is_some());
    assert_eq!(h.state().features.groups.count(), 3, "the aneurysm's three branches");
    assert!(h.state().features.groups.by_group);
    h.key_press(Key::G);
    h.run_steps(2);
    for name in ["branch 0", "branch 1", "branch 2"] {
        let _ = h.get_by_label(name);
    }
    h.key_press(Key::G);
    h.state_mut().features.anatomy.show = false;
    let (branches, _) = view_pixels(&mut h);
    let coloured = |img: &image::RgbaImage| {
        img.pixels().filter(|p| i32::from(p[0].max(p[1]).max(p[2])) - i32::from(p[0].min(p[1]).min(p[2])) > 60).count()
    };
    let mut hues = std::collections::BTreeSet::new();
    for p in branches.pixels().filter(|p| p[0].max(p[1]).max(p[2]) > 80) {
        hues.insert((p[0] / 64, p[1] / 64, p[2] / 64));
    }
    assert!(hues.len() >= 3, "{} coarse colours", hues.len());
    h.state_mut().features.groups.choices[0].visible = false;
    let (hidden, _) = view_pixels(&mut h);
    assert!(coloured(&hidden) < coloured(&branches), "hiding a branch removes its pixels");
    // A level made from it keeps its groups; regrouping by part makes the level again.
    h.key_press(Key::Plus);
    wait_until(&mut h, |app| app.state.models.subdivide.is_none() && app.state.models.level == 1);
    assert_eq!(h.state().shown().unwrap().grouping, Grouping::Branches);
    h.state_mut().features.groups.wanted = Grouping::Parts;
    wait_until(&mut h, |app| regrouped(Grouping::Parts)(app) && app.state.models.level == 1);
    assert_eq!(h.state().shown().unwrap().grouping, Grouping::Parts);
    let parts = vena_mesh::regroup::Labels::parts(&file).names;
    assert_eq!(h.state().features.groups.count(), parts.len());
    // The file's groups and order again, exactly.
    h.state_mut().features.groups.wanted = Grouping::File;
    wait_until(&mut h, |app| regrouped(Grouping::File)(app) && app.state.models.level == 1);
    let back = h.state().state.models.base.as_ref().unwrap().mesh.clone();
    assert!(back.triangles == file.triangles && back.groups == file.groups, "the file's order is back");
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
}

#[test]
fn a_segmentation_volume_opens_with_a_coloured_surface_per_label() {
    let nii = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../volume/tests/fixtures/nibabel_qform.nii.gz");
    let mut h = harness(Some(nii), SettingsStore::none());
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
    let model = h.state().shown().unwrap();
    let names: Vec<&str> = model.mesh.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["label 1", "label 2"]);
    assert!(model.closed && model.oriented);
    assert!(h.state().features.groups.by_group, "each label in its own colour");
    let (picture, _) = view_pixels(&mut h);
    let coloured = picture.pixels().filter(|p| p[0].max(p[1]).max(p[2]) > 80).count();
    assert!(coloured > 1000, "{coloured} lit pixels of the surfaces");
}

/// Panels dock in a side panel beside the 3D view, never over it; one can float as a window and
/// dock again, and the choice is kept in the settings.
#[test]
fn panels_dock_beside_the_view_and_can_float() {
    let mut h = aneurysm();
    let full = view_rect(&h).width();
    assert!(full > SIZE.x - 2.0, "no panel open: the view is the whole width ({full})");
    // Groups, Clipping, Annotations and Cases all open: stacked in the dock.
    for key in [Key::G, Key::X, Key::T, Key::K] {
        h.key_press(key);
    }
    settle(&mut h);
    let view = view_rect(&h);
    assert!(view.width() < full - 200.0, "the dock takes its width from the view: {view:?}");
    for label in ["Groups from", "Cut the model (X)", "A click in the view:", "Search:"] {
        let found = h.get_by_label(label);
        assert!(found.rect().min.x >= view.max.x - 1.0, "'{label}' at {:?} covers the view {view:?}", found.rect());
    }
    // Float the first panel (Groups): it leaves the dock, as a window of its own.
    h.get_all_by_label("Float").next().unwrap().click();
    settle(&mut h);
    assert_eq!(h.state().state.settings.dock.floating, vec!["Groups".to_owned()]);
    assert!(h.state().features.groups.open);
    h.get_by_label("Dock").click();
    settle(&mut h);
    assert!(h.state().state.settings.dock.floating.is_empty());
    // Closing every panel gives the view back its width.
    for _ in 0..4 {
        h.get_all_by_label("×").next().unwrap().click();
        settle(&mut h);
    }
    assert!(
        !h.state().features.groups.open
            && !h.state().features.clipping.open
            && !h.state().features.annotations.open
            && !h.state().features.cases.open
    );
    assert!(view_rect(&h).width() > SIZE.x - 2.0, "{:?}", view_rect(&h));
}

/// Esc closes the topmost window, then the panels (floating ones first), before it cancels work.
#[test]
fn esc_closes_the_topmost_window_or_panel_first() {
    use vena_app::bindings::Action;
    use vena_app::panels::PanelId;
    let mut h = aneurysm();
    h.state_mut().push(Action::ShowPanel(PanelId::Groups));
    h.state_mut().push(Action::ShowPanel(PanelId::Clipping));
    h.state_mut().push(Action::Set(vena_app::edit::Edit::PanelFloats { panel: PanelId::Groups, floats: true }));
    h.state_mut().push(Action::ToggleHelp);
    settle(&mut h);
    let open = |h: &Harness<'_, VenaApp>| {
        (h.state().help_open, h.state().panel_open(PanelId::Groups), h.state().panel_open(PanelId::Clipping))
    };
    assert_eq!(open(&h), (true, true, true));
    for expected in [(false, true, true), (false, false, true), (false, false, false)] {
        h.key_press(Key::Escape);
        settle(&mut h);
        assert_eq!(open(&h), expected, "help, then the floating Groups, then the docked Clipping");
    }
    assert!(h.state().state.errors.is_empty(), "{:?}", h.state().state.errors);
}
