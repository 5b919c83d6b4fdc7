//! A monkey in the real app state (egui_kittest, lavapipe): every file of the test corpus is
//! dropped on the viewer, each followed by random keys from the binding table, drags with every
//! button, wheel turns and menu clicks. Nothing may panic, every frame must come back, and after
//! each file the viewer shows a model or says why it could not.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui::{Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use vena_app::bindings::{Action, BINDINGS};
use vena_app::settings::SettingsStore;
use vena_app::{Startup, VenaApp};

/// A small, fixed pseudo-random sequence (xorshift), so a failure replays exactly.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn point(&mut self, size: Vec2) -> Pos2 {
        Pos2::new(self.below(size.x as usize) as f32, self.below(size.y as usize) as f32)
    }
}

fn corpus(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            corpus(&p, out);
        } else if p.extension().is_some_and(|e| ["obj", "stl", "ply", "vtk", "vtp"].contains(&e.to_str().unwrap_or("")))
        {
            out.push(p);
        }
    }
}

const SIZE: Vec2 = Vec2::new(640.0, 480.0);

/// Steps until the viewer has no job running (a frame that never comes back fails the test).
fn settle(h: &mut Harness<'_, VenaApp>) {
    let start = Instant::now();
    while h.state().state.models.busy() {
        assert!(start.elapsed() < Duration::from_secs(60), "the viewer did not finish its work in a minute");
        h.step();
        std::thread::sleep(Duration::from_millis(2));
    }
    h.step();
}

#[test]
fn random_input_over_every_file_of_the_corpus_never_panics_or_hangs() {
    let data = common::corpus_dir();
    let mut files = Vec::new();
    corpus(&data, &mut files);
    files.sort();
    assert!(files.len() >= 30, "the test corpus is missing: {} files under {}", files.len(), data.display());
    let library = tempfile::tempdir().unwrap();
    let library_dir = library.path().to_owned();
    let mut h = Harness::builder().wgpu().with_size(SIZE).build_eframe(move |cc| {
        let mut app = VenaApp::new(cc, Startup::new(SettingsStore::none(), Some(PathBuf::from("sample"))));
        // Ctrl+S would make cases: in a library of the test's own.
        app.features.cases.dir = Some(library_dir.clone());
        app
    });
    settle(&mut h);
    // Keys that would leave the test (quit), open a native dialog or write into the user's
    // pictures are left out; everything else in the table is fair game.
    let keys: Vec<_> =
        BINDINGS.iter().filter(|b| !matches!(b.action, Action::Quit | Action::Open | Action::SaveImage)).collect();
    let menus = ["File", "View", "Subdivide", "Stereo", "Help"];
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    let (mut shown, mut refused) = (0, 0);
    for file in &files {
        common::drop_file(&mut h, file);
        settle(&mut h);
        // The dropped file is shown, or the viewer says why not.
        let app = h.state();
        if app.state.models.base.as_ref().is_some_and(|m| m.path.as_deref() == Some(file.as_path())) {
            shown += 1;
        } else {
            assert!(!app.state.errors.is_empty(), "{}: neither shown nor refused with a message", file.display());
            refused += 1;
        }
        for _ in 0..40 {
            match rng.below(5) {
                0 | 1 => {
                    let b = keys[rng.below(keys.len())];
                    h.key_press_modifiers(b.modifiers, b.key);
                }
                2 => {
                    let button =
                        [egui::PointerButton::Primary, egui::PointerButton::Middle, egui::PointerButton::Secondary]
                            [rng.below(3)];
                    let (from, to) = (rng.point(SIZE), rng.point(SIZE));
                    h.event(egui::Event::PointerMoved(from));
                    h.event(egui::Event::PointerButton {
                        pos: from,
                        button,
                        pressed: true,
                        modifiers: Default::default(),
                    });
                    h.step();
                    h.event(egui::Event::PointerMoved(to));
                    h.step();
                    h.event(egui::Event::PointerButton {
                        pos: to,
                        button,
                        pressed: false,
                        modifiers: Default::default(),
                    });
                }
                3 => {
                    let at = rng.point(SIZE);
                    h.event(egui::Event::PointerMoved(at));
                    h.event(egui::Event::MouseWheel {
                        unit: egui::MouseWheelUnit::Line,
                        delta: Vec2::new(0.0, rng.below(7) as f32 - 3.0),
                        phase: egui::TouchPhase::Move,
                        modifiers: Default::default(),
                        source: egui::MouseWheelSource::Wheel,
                    });
                }
                _ => {
                    // Open a menu and click somewhere in it (or anywhere else, which closes it).
                    let name = menus[rng.below(menus.len())];
                    let found = h.query_all_by_label(name).next().map(|menu| menu.click()).is_some();
                    if found {
                        h.step();
                        let at = Pos2::new(rng.below(300) as f32, 20.0 + rng.below(320) as f32);
                        h.event(egui::Event::PointerMoved(at));
                        h.event(egui::Event::PointerButton {
                            pos: at,
                            button: egui::PointerButton::Primary,
                            pressed: true,
                            modifiers: Default::default(),
                        });
                        h.event(egui::Event::PointerButton {
                            pos: at,
                            button: egui::PointerButton::Primary,
                            pressed: false,
                            modifiers: Default::default(),
                        });
                    }
                }
            }
            h.step();
            // Subdividing the larger files again and again is not what this test is after.
            if h.state().state.models.level > 1 {
                h.state_mut().state.models.subdivide_less();
            }
        }
        settle(&mut h);
        // The input may have opened another model (reload, recent files, the sample): whatever
        // it did, a model is on screen or a message says why not, and frames keep coming.
        let app = h.state();
        assert!(
            app.state.models.base.is_some() || !app.state.errors.is_empty(),
            "{}: no model and no message",
            file.display()
        );
        let drawn = app.frames_drawn;
        h.state_mut().state.errors.clear();
        h.step();
        h.step();
        assert!(
            h.state().state.models.base.is_none() || h.state().frames_drawn > drawn,
            "{}: the view stopped drawing",
            file.display()
        );
        h.step();
    }
    eprintln!("monkey: {shown} files shown, {refused} refused with a message, {} files", files.len());
    assert!(shown >= 30, "only {shown} files were shown");
}
