//! The case library under races, kills and hostile input: no write to the wrong case, nothing
//! reported saved lost, nothing stored unchecked. Races are made deterministic with
//! `vena_cases::hooks`, which let a test act at a named point between two steps of a change.
//! Every promise is checked through the `CaseStore` trait on each backend in [`BACKENDS`].

use std::path::{Path, PathBuf};
use std::time::Duration;

use vena_cases::exchange::{export, import};
use vena_cases::markups;
use vena_cases::space::Space;
use vena_cases::{
    Annotations, CaseError, CaseStore, Landmark, Library, Measurement, MeasurementKind, NewCase, NewFile, hooks,
};

fn model(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, text).unwrap();
    p
}

const RAS: &str = "# SPACE=RAS\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const LPS: &str = "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n";

fn landmark(label: &str) -> Landmark {
    Landmark { label: label.into(), comment: String::new(), position: [0.1, 0.2, 0.0], file: 0 }
}

fn line(label: &str, file: u32, to: [f64; 3]) -> Measurement {
    Measurement {
        kind: MeasurementKind::Distance,
        label: label.into(),
        comment: String::new(),
        points: vec![[0.0; 3], to],
        value: (to[0] * to[0] + to[1] * to[1] + to[2] * to[2]).sqrt(),
        unit: "mm".into(),
        file,
    }
}

/// Opens (or makes) a library of one backend in a directory.
type Open = fn(&Path) -> Box<dyn CaseStore>;

fn sqlite(dir: &Path) -> Box<dyn CaseStore> {
    Box::new(Library::open(dir).unwrap())
}

/// The backends every promise is checked on (the PostgreSQL library joins them with issue 31).
const BACKENDS: &[(&str, Open)] = &[("SQLite", sqlite)];

fn each_backend(test: impl Fn(Open)) {
    for (name, open) in BACKENDS {
        eprintln!("backend: {name}");
        test(*open);
    }
}

fn case_with(lib: &mut dyn CaseStore, name: &str, files: Vec<NewFile>) -> i64 {
    lib.add_case(&NewCase { name: name.into(), files, ..Default::default() }).unwrap()
}

/// The stored copies, not counting partial ones.
fn stored(dir: &Path) -> Vec<PathBuf> {
    let mut out = vec![];
    for sub in std::fs::read_dir(dir.join("files")).into_iter().flatten().flatten() {
        if sub.file_name() != "incoming" {
            out.extend(std::fs::read_dir(sub.path()).unwrap().flatten().map(|e| e.path()));
        }
    }
    out
}

fn incoming(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("files/incoming")).map(|d| d.count()).unwrap_or(0)
}

/// 35.2: a markups import appends in one change, so a landmark another command saved between
/// its read of the case and its write stays (it used to replace every landmark with its copy).
#[test]
fn a_markups_import_keeps_what_was_saved_meanwhile() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let mut lib = open(tmp.path());
        let id = case_with(&mut *lib, "A", vec![NewFile::copy(model(tmp.path(), "a.obj", LPS))]);
        lib.add_landmark(id, &landmark("before")).unwrap();
        // What `vena case markups` does: read the case (for its model's system) and the file...
        let case = lib.case(id).unwrap();
        let text = serde_json::to_string(&markups::landmarks_json(&[landmark("imported")], Space::Lps)).unwrap();
        let got = markups::parse(&text, case.files[0].space).unwrap();
        // ...another command saves a landmark...
        open(tmp.path()).add_landmark(id, &landmark("CONCURRENT")).unwrap();
        // ...then the import is saved.
        lib.add_annotations(id, &Annotations { landmarks: got.landmarks, ..Default::default() }).unwrap();
        let labels: Vec<String> = lib.case(id).unwrap().landmarks.into_iter().map(|l| l.label).collect();
        assert_eq!(labels, ["before", "CONCURRENT", "imported"]);
        // A case removed meanwhile is not written to.
        lib.remove(id).unwrap();
        assert!(matches!(lib.add_annotations(id, &Annotations::default()), Err(CaseError::NoCase(_))));
    });
}

/// 35.3: removing the last case of a file while another add of the same file is between its
/// copy and its commit must not delete the stored file the new case names.
#[test]
fn a_removal_racing_an_add_of_the_same_file_deletes_nothing_live() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("lib");
        let file = model(tmp.path(), "a.obj", LPS);
        let mut lib = open(&dir);
        let first = case_with(&mut *lib, "first", vec![NewFile::copy(&file)]);
        let remover_dir = dir.clone();
        hooks::set(move |point| {
            if point == "staged" {
                // The add has its copy; another process removes the only case that used the file.
                open(&remover_dir).remove(first).unwrap();
            }
        });
        let second = case_with(&mut *lib, "second", vec![NewFile::copy(&file)]);
        hooks::clear();
        assert!(matches!(lib.case(first), Err(CaseError::NoCase(_))));
        let case = lib.case(second).unwrap();
        lib.open_file(&case.files[0]).expect("the new case's stored file is there and whole");
        let report = lib.check().unwrap();
        assert!(report.problems.is_empty(), "{:?}", report.problems);
        assert_eq!(stored(&dir).len(), 1);
    });
}

/// 35.4: a model swapped for a symbolic link after the import checked its path is refused; the
/// copy is made and hashed from one handle that does not follow links, so nothing unverified
/// is stored.
#[test]
fn an_import_refuses_a_file_swapped_after_its_checks() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let mut one = open(&tmp.path().join("one"));
        let id = case_with(&mut *one, "exported", vec![NewFile::copy(model(tmp.path(), "vessel.obj", LPS))]);
        let out = tmp.path().join("out");
        export(&*one, id, &out).unwrap();
        let secret = model(tmp.path(), "secret.txt", "root:$6$not-for-you\n");
        let same = model(tmp.path(), "same.obj", LPS);
        let dir = tmp.path().join("two");
        let mut two = open(&dir);
        for target in [&secret, &same] {
            let victim = out.join("models/vessel.obj");
            let target = target.clone();
            hooks::set(move |point| {
                if point == "import-checked" {
                    std::fs::remove_file(&victim).unwrap();
                    std::os::unix::fs::symlink(&target, &victim).unwrap();
                }
            });
            let e = import(&mut *two, &out).unwrap_err();
            hooks::clear();
            assert!(matches!(e, CaseError::Import { .. }), "{e}");
            assert!(e.to_string().contains("symbolic link"), "{e}");
            // Put the real file back for the next round.
            std::fs::remove_file(out.join("models/vessel.obj")).unwrap();
            std::fs::write(out.join("models/vessel.obj"), LPS).unwrap();
        }
        // Swapped for other bytes (not a link): the copy's own hash does not match case.json.
        let victim = out.join("models/vessel.obj");
        hooks::set(move |point| {
            if point == "import-checked" {
                std::fs::write(&victim, "v 6 6 6\n").unwrap();
            }
        });
        let e = import(&mut *two, &out).unwrap_err();
        hooks::clear();
        assert!(e.to_string().contains("do not match case.json"), "{e}");
        assert!(two.list(None).unwrap().is_empty());
        assert!(stored(&dir).is_empty());
        assert_eq!(incoming(&dir), 0, "no partial copy is left");
    });
}

/// 35.5: names that would collide under models/ (also where case is ignored) get names of their
/// own; nothing is overwritten, and the export imports.
#[test]
fn an_export_never_overwrites_a_model() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let mut lib = open(&tmp.path().join("lib"));
        let files = [
            model(tmp.path(), "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            model(tmp.path(), "sub/a.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n"),
            model(tmp.path(), "2-a.obj", "v 0 0 0\nv 3 0 0\nv 0 3 0\nf 1 2 3\n"),
            model(tmp.path(), "upper/A.OBJ", "v 0 0 0\nv 4 0 0\nv 0 4 0\nf 1 2 3\n"),
        ];
        let id = case_with(&mut *lib, "four", files.iter().map(NewFile::copy).collect());
        let out = tmp.path().join("out");
        export(&*lib, id, &out).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("case.json")).unwrap()).unwrap();
        let paths: Vec<String> =
            json["files"].as_array().unwrap().iter().map(|f| f["path"].as_str().unwrap().to_lowercase()).collect();
        let unique: std::collections::HashSet<&String> = paths.iter().collect();
        assert_eq!(unique.len(), 4, "{paths:?}");
        for (f, p) in json["files"].as_array().unwrap().iter().zip(&files) {
            let written = std::fs::read(out.join(f["path"].as_str().unwrap())).unwrap();
            assert_eq!(written, std::fs::read(p).unwrap(), "{f}");
        }
        let mut other = open(&tmp.path().join("other"));
        let imported = import(&mut *other, &out).unwrap();
        let back = other.case(imported).unwrap();
        let names: Vec<&str> = back.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["a.obj", "a.obj", "2-a.obj", "A.OBJ"], "the original names are kept");
    });
}

/// 35.7: a file truncated while it is hashed (for a copy or a link) is an error, never a crash
/// (a mapped file would kill the process with SIGBUS) and never a hash of half a file.
#[test]
fn a_file_truncated_while_it_is_read_is_an_error() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("lib");
        let mut lib = open(&dir);
        let big = tmp.path().join("big.stl");
        std::fs::write(&big, vec![7u8; 20 << 20]).unwrap();
        for link in [false, true] {
            let victim = big.clone();
            hooks::set(move |point| {
                if point == "hashed-block" {
                    std::fs::OpenOptions::new().write(true).open(&victim).unwrap().set_len(1000).unwrap();
                }
            });
            let e = lib
                .add_case(&NewCase {
                    name: "big".into(),
                    files: vec![NewFile { path: big.clone(), link, ..Default::default() }],
                    ..Default::default()
                })
                .unwrap_err();
            hooks::clear();
            assert!(e.to_string().contains("changed while it was read"), "{e}");
            std::fs::write(&big, vec![7u8; 20 << 20]).unwrap();
        }
        assert!(lib.list(None).unwrap().is_empty());
        assert_eq!(incoming(&dir), 0);
    });
}

/// 35.8: a linked file replaced by other bytes is refused when opened and not exported under the
/// old hash; the failed export leaves nothing behind. A link whose path is not UTF-8 is refused.
#[test]
fn a_replaced_linked_file_is_refused_and_a_failed_export_leaves_nothing() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let mut lib = open(&tmp.path().join("lib"));
        let linked = model(tmp.path(), "linked.obj", LPS);
        let id = case_with(&mut *lib, "linked", vec![NewFile::link(&linked)]);
        let case = lib.case(id).unwrap();
        lib.open_file(&case.files[0]).unwrap();
        std::fs::write(&linked, "v 5 5 5\nv 6 5 5\nv 5 6 5\nf 1 2 3\n").unwrap();
        let e = lib.open_file(&case.files[0]).unwrap_err();
        assert!(matches!(e, CaseError::Changed { .. }) && e.to_string().contains("changed since it was added"), "{e}");
        let out = tmp.path().join("out");
        assert!(export(&*lib, id, &out).is_err());
        assert!(!out.exists(), "a failed export leaves no directory");
        let leftovers: Vec<_> = std::fs::read_dir(tmp.path())
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().contains("partial"))
            .collect();
        assert!(leftovers.is_empty());
        // Put back, the export works into the same place.
        std::fs::write(&linked, LPS).unwrap();
        export(&*lib, id, &out).unwrap();

        use std::os::unix::ffi::OsStrExt;
        let odd = tmp.path().join(std::ffi::OsStr::from_bytes(b"caf\xe9.obj"));
        std::fs::write(&odd, LPS).unwrap();
        let e = lib
            .add_case(&NewCase { name: "odd".into(), files: vec![NewFile::link(&odd)], ..Default::default() })
            .unwrap_err();
        assert!(e.to_string().contains("not valid UTF-8"), "{e}");
    });
}

/// 35.9: adding the original file again repairs a damaged stored copy instead of pointing the
/// new case at the damaged bytes.
#[test]
fn adding_the_original_again_repairs_a_damaged_copy() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let mut lib = open(&tmp.path().join("lib"));
        let file = model(tmp.path(), "a.obj", LPS);
        let first = case_with(&mut *lib, "first", vec![NewFile::copy(&file)]);
        let case = lib.case(first).unwrap();
        let copy = lib.open_file(&case.files[0]).unwrap();
        std::fs::write(&copy, "damaged").unwrap();
        assert!(matches!(lib.open_file(&case.files[0]), Err(CaseError::Damaged { .. })));
        let second = case_with(&mut *lib, "second", vec![NewFile::copy(&file)]);
        for id in [first, second] {
            let case = lib.case(id).unwrap();
            lib.open_file(&case.files[0]).unwrap();
        }
        assert!(lib.check().unwrap().problems.is_empty());
    });
}

/// 35.10: each line is written in the coordinate system of the model it was measured on.
#[test]
fn lines_go_out_in_their_own_models_system() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let mut lib = open(&tmp.path().join("lib"));
        let id = lib
            .add_case(&NewCase {
                name: "mixed".into(),
                files: vec![
                    NewFile::copy(model(tmp.path(), "ras.obj", RAS)),
                    NewFile::copy(model(tmp.path(), "lps.obj", LPS)),
                ],
                annotations: Annotations {
                    measurements: vec![line("on-ras", 0, [1.0, 2.0, 2.0]), line("on-lps", 1, [3.0, 4.0, 0.0])],
                    ..Default::default()
                },
                ..Default::default()
            })
            .unwrap();
        let case = lib.case(id).unwrap();
        assert_eq!((case.files[0].space, case.files[1].space), (Space::Ras, Space::Lps));
        let out = tmp.path().join("out");
        export(&*lib, id, &out).unwrap();
        let text = std::fs::read_to_string(out.join("lines.mrk.json")).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let systems: Vec<(&str, &str)> = json["markups"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| (m["name"].as_str().unwrap(), m["coordinateSystem"].as_str().unwrap()))
            .collect();
        assert_eq!(systems, [("on-ras", "RAS"), ("on-lps", "LPS")]);
        // Read back into each model's own system, each line's points are where they were.
        let back = markups::parse(&text, Space::Lps).unwrap();
        assert_eq!(back.lines[1].points, case.measurements[1].points);
        assert_eq!(back.lines[0].points[1], Space::Ras.to(Space::Lps, case.measurements[0].points[1]));
    });
}

/// 35.12: `check` finds partial copies, unused stored files, damage to a file shared by several
/// cases (under each of them), and a linked path that became a FIFO, without hanging; `clean`
/// removes what it may; an emptied database is refused rather than started again.
#[test]
fn check_finds_everything_and_never_hangs() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("lib");
        let mut lib = open(&dir);
        let shared = model(tmp.path(), "shared.obj", LPS);
        let a = case_with(&mut *lib, "a", vec![NewFile::copy(&shared)]);
        let b = case_with(&mut *lib, "b", vec![NewFile::copy(&shared)]);
        let linked = model(tmp.path(), "linked.obj", RAS);
        let c = case_with(&mut *lib, "c", vec![NewFile::link(&linked)]);
        assert!(lib.check().unwrap().problems.is_empty());

        // A partial copy of a dead process, a stored file no case uses.
        std::fs::write(dir.join("files/incoming/4000000000-1"), vec![0u8; 4096]).unwrap();
        let orphan = dir.join("files/ff/ff00");
        std::fs::create_dir_all(orphan.parent().unwrap()).unwrap();
        std::fs::write(&orphan, "left by a crash").unwrap();
        // Damage the shared copy; make the linked path a FIFO.
        std::fs::write(lib.open_file(&lib.case(a).unwrap().files[0]).unwrap(), "damaged").unwrap();
        std::fs::remove_file(&linked).unwrap();
        let fifo = std::process::Command::new("mkfifo").arg(&linked).status().unwrap();
        assert!(fifo.success());

        let (send, recv) = std::sync::mpsc::channel();
        let check_dir = dir.clone();
        std::thread::spawn(move || {
            let _ = send.send(open(&check_dir).check().unwrap());
        });
        let report = recv.recv_timeout(Duration::from_secs(60)).expect("check returns (a FIFO must not hang it)");
        let has = |what: &str| report.problems.iter().filter(|p| p.contains(what)).count();
        assert_eq!(has("is damaged"), 2, "{:?}", report.problems);
        assert!(report.problems.iter().any(|p| p.starts_with(&format!("case {a}:")) && p.contains("damaged")));
        assert!(report.problems.iter().any(|p| p.starts_with(&format!("case {b}:")) && p.contains("damaged")));
        assert!(
            report.problems.iter().any(|p| p.starts_with(&format!("case {c}:")) && p.contains("not a regular file"))
        );
        assert_eq!(has("no case uses"), 1, "{:?}", report.problems);
        assert_eq!(has("partial copy"), 1, "{:?}", report.problems);
        let e = lib.open_file(&lib.case(c).unwrap().files[0]).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");

        let cleaned = lib.clean().unwrap();
        assert_eq!(cleaned.len(), 2, "{cleaned:?}");
        assert!(!orphan.exists());
        assert_eq!(incoming(&dir), 0);
        let report = lib.check().unwrap();
        assert_eq!(report.problems.iter().filter(|p| p.contains("is damaged")).count(), 2, "{:?}", report.problems);
        assert!(!report.problems.iter().any(|p| p.contains("no case uses") || p.contains("partial copy")));

        // The SQLite database truncated to nothing beside stored models is refused, not made anew.
        drop(lib);
        for extra in ["cases.sqlite-wal", "cases.sqlite-shm"] {
            let _ = std::fs::remove_file(dir.join(extra));
        }
        std::fs::write(dir.join("cases.sqlite"), b"").unwrap();
        let e = Library::open(&dir).err().expect("an emptied library is refused");
        assert!(e.to_string().contains("missing or empty") && e.to_string().contains("backup"), "{e}");
        assert_eq!(std::fs::metadata(dir.join("cases.sqlite")).unwrap().len(), 0, "left untouched");
    });
}

/// 35.15: a long copy holds no lock: another process's note is saved while a big file is still
/// being copied in (it used to wait for the whole copy and fail after 30 s).
#[test]
fn a_long_add_blocks_no_other_writer() {
    each_backend(|open| {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("lib");
        let mut lib = open(&dir);
        let id = case_with(&mut *lib, "busy", vec![]);
        let big = tmp.path().join("big.stl");
        std::fs::write(&big, vec![3u8; 20 << 20]).unwrap();
        let note_dir = dir.clone();
        let noted = std::rc::Rc::new(std::cell::Cell::new(false));
        let seen = noted.clone();
        hooks::set(move |point| {
            if point == "hashed-block" && !seen.get() {
                let mut other = open(&note_dir);
                other.add_note(id, "saved during the copy").unwrap();
                seen.set(true);
            }
        });
        lib.add_file(id, &big, false).unwrap();
        hooks::clear();
        assert!(noted.get());
        assert_eq!(lib.case(id).unwrap().notes[0].text, "saved during the copy");
        assert_eq!(lib.case(id).unwrap().files.len(), 1);
    });
}
