//! The case library end to end: cases, search, files by hash, migrations, damage, exchange, and
//! hostile imports.

use std::collections::BTreeMap;
use std::path::Path;

use vena_cases::exchange::{export, import};
use vena_cases::{
    Annotations, CaseError, CaseStore, Landmark, Library, Measurement, MeasurementKind, NewCase, NewFile,
    SCHEMA_VERSION, SavedView, Storage,
};

fn model(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const TRIANGLE: &str = "# SPACE=RAS\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

fn stored_files(lib: &Path) -> usize {
    walk(&lib.join("files")).into_iter().filter(|p| !p.to_string_lossy().contains("incoming")).count()
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = vec![];
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() { out.extend(walk(&p)) } else { out.push(p) }
        }
    }
    out
}

#[test]
fn cases_are_added_found_annotated_and_removed() {
    let tmp = tempfile::tempdir().unwrap();
    let lib_dir = tmp.path().join("lib");
    let mut lib = Library::open(&lib_dir).unwrap();
    let file = model(tmp.path(), "veins.obj", TRIANGLE);
    let fields = BTreeMap::from([
        ("patient".to_owned(), "P-0042".to_owned()),
        ("study-date".to_owned(), "2026-11-03".to_owned()),
    ]);
    let a = lib
        .add_case(&NewCase {
            name: "Left jugular stenosis".into(),
            fields: fields.clone(),
            notes: vec!["Narrowing below the bifurcation".into()],
            files: vec![NewFile::copy(file.clone())],
            ..Default::default()
        })
        .unwrap();
    let b = lib
        .add_case(&NewCase { name: "Control".into(), files: vec![NewFile::copy(file.clone())], ..Default::default() })
        .unwrap();
    // The same bytes are stored once.
    assert_eq!(stored_files(&lib_dir), 1);
    let case = lib.case(a).unwrap();
    assert_eq!(case.fields, fields);
    assert_eq!(case.files[0].name, "veins.obj");
    assert_eq!(case.files[0].storage, Storage::Copied);
    assert_eq!(case.files[0].space, vena_cases::space::Space::Ras);
    assert_eq!(std::fs::read_to_string(lib.open_file(&case.files[0]).unwrap()).unwrap(), TRIANGLE);

    // Search: any field, note or name, by word prefix, every word required.
    let ids = |lib: &Library, q: &str| lib.list(Some(q)).unwrap().into_iter().map(|c| c.id).collect::<Vec<_>>();
    assert_eq!(ids(&lib, "bifurc"), vec![a]);
    assert_eq!(ids(&lib, "P-0042"), vec![a]);
    assert_eq!(ids(&lib, "jugular narrowing"), vec![a]);
    assert_eq!(ids(&lib, "jugular control"), Vec::<i64>::new());
    assert_eq!(ids(&lib, "veins").len(), 2);
    assert_eq!(ids(&lib, "\"; DROP TABLE cases; --"), Vec::<i64>::new());
    assert_eq!(lib.list(None).unwrap().len(), 2);
    // Punctuation only separates words: a search of it alone has none and lists every case.
    for q in ["_", "--", ". _ -", "P_0042"] {
        let want = if q == "P_0042" { vec![a] } else { vec![b, a] };
        let mut got = ids(&lib, q);
        got.sort_unstable_by(|x, y| y.cmp(x));
        assert_eq!(got, want, "search '{q}'");
    }

    lib.add_note(b, "Re-read by a second observer").unwrap();
    lib.add_landmark(b, &Landmark { label: "L1".into(), comment: "valve".into(), position: [1.0, 2.0, 3.0], file: 0 })
        .unwrap();
    assert_eq!(ids(&lib, "observer valve"), vec![b]);
    assert_eq!(lib.list(None).unwrap()[0].id, b, "the newest change comes first");

    let annotations = Annotations {
        landmarks: vec![Landmark { label: "neck".into(), comment: "".into(), position: [0.5, 0.5, 0.0], file: 0 }],
        measurements: vec![Measurement {
            kind: MeasurementKind::SurfaceDistance,
            label: "along".into(),
            comment: "".into(),
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
            value: 1.0,
            unit: "mm".into(),
            file: 0,
        }],
        views: vec![SavedView {
            name: "anterior".into(),
            state: serde_json::json!({"azimuth": 30}),
            thumbnail: Some(vec![1, 2, 3]),
        }],
        thumbnail: Some(vec![9, 9]),
    };
    lib.save_annotations(a, &annotations).unwrap();
    let case = lib.case(a).unwrap();
    assert_eq!(
        (case.landmarks, case.measurements, case.views),
        (annotations.landmarks, annotations.measurements, annotations.views)
    );
    assert_eq!(case.thumbnail, Some(vec![9, 9]));
    assert_eq!(lib.thumbnail(a).unwrap(), Some(vec![9, 9]));
    assert_eq!(lib.thumbnail(b).unwrap(), None);

    // Removing one case keeps the file the other still uses; removing both lets it go.
    lib.remove(a).unwrap();
    assert!(matches!(lib.case(a), Err(CaseError::NoCase(_))));
    assert_eq!(stored_files(&lib_dir), 1);
    lib.remove(b).unwrap();
    assert_eq!(stored_files(&lib_dir), 0);
    assert!(lib.list(Some("veins")).unwrap().is_empty());
    assert!(lib.check().unwrap().problems.is_empty());
}

#[test]
fn libraries_of_every_older_version_are_brought_up_to_date() {
    for version in 0..SCHEMA_VERSION {
        let tmp = tempfile::tempdir().unwrap();
        let old = Library::open_at_version(tmp.path(), version).unwrap();
        if version >= 1 {
            old.execute_batch(
                "INSERT INTO cases (id, name) VALUES (7, 'Old carotid');
                 INSERT INTO fields VALUES (7, 'tag', 'archive');
                 INSERT INTO notes (case_id, text) VALUES (7, 'kept since version one');
                 INSERT INTO landmarks (case_id, label, x, y, z) VALUES (7, 'apex', 1, 2, 3);",
            )
            .unwrap();
        }
        if version >= 2 {
            // Since version 2 Vena indexes a case's text as it writes the case.
            old.execute_batch("INSERT INTO case_text (rowid, text) VALUES (7, 'Old carotid tag archive apex');")
                .unwrap();
        }
        drop(old);
        let lib = Library::open(tmp.path()).unwrap();
        if version >= 1 {
            let case = lib.case(7).unwrap();
            assert_eq!(case.notes[0].text, "kept since version one");
            assert_eq!(case.landmarks[0].position, [1.0, 2.0, 3.0]);
            assert_eq!(lib.list(Some("archive")).unwrap()[0].id, 7, "from version {version}");
        }
        assert!(lib.check().unwrap().problems.is_empty());
        // Ids go on past the largest one the old library held.
        let mut lib = lib;
        let next = lib.add_case(&NewCase { name: "new".into(), ..Default::default() }).unwrap();
        assert_eq!(next, if version >= 1 { 8 } else { 1 }, "from version {version}");
    }
    // A library from a newer Vena is not touched.
    let tmp = tempfile::tempdir().unwrap();
    let lib = Library::open(tmp.path()).unwrap();
    lib.execute_batch(&format!("PRAGMA user_version = {}", SCHEMA_VERSION + 1)).unwrap();
    drop(lib);
    assert!(matches!(Library::open(tmp.path()), Err(CaseError::Newer { .. })));
}

#[test]
fn damaged_and_moved_files_are_reported_and_annotations_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let mut lib = Library::open(&tmp.path().join("lib")).unwrap();
    let copied = model(tmp.path(), "a.obj", TRIANGLE);
    let linked = model(tmp.path(), "b.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n");
    let id = lib
        .add_case(&NewCase {
            name: "two".into(),
            files: vec![NewFile::copy(copied), NewFile::link(linked.clone())],
            ..Default::default()
        })
        .unwrap();
    lib.add_landmark(id, &Landmark { label: "kept".into(), comment: "".into(), position: [0.0; 3], file: 1 }).unwrap();
    let case = lib.case(id).unwrap();
    assert!(matches!(&case.files[1].storage, Storage::Linked(p) if p.is_absolute()));
    assert!(lib.check().unwrap().problems.is_empty());
    // Damage the stored copy and move the linked file away.
    let stored = lib.open_file(&case.files[0]).unwrap();
    std::fs::write(&stored, "v 9 9 9\n").unwrap();
    std::fs::rename(&linked, tmp.path().join("moved.obj")).unwrap();
    assert!(matches!(lib.open_file(&case.files[0]), Err(CaseError::Damaged { .. })));
    let e = lib.open_file(&case.files[1]).unwrap_err();
    assert!(e.to_string().contains("missing or moved") && e.to_string().contains("annotations are kept"), "{e}");
    let report = lib.check().unwrap();
    assert_eq!(report.problems.len(), 2, "{:?}", report.problems);
    assert_eq!(lib.case(id).unwrap().landmarks[0].label, "kept");
}

#[test]
fn two_processes_write_at_once_without_locking_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let mut lib = Library::open(tmp.path()).unwrap();
    let id = lib.add_case(&NewCase { name: "shared".into(), ..Default::default() }).unwrap();
    let writers: Vec<_> = (0..4)
        .map(|w| {
            let dir = tmp.path().to_owned();
            std::thread::spawn(move || {
                let mut lib = Library::open(&dir).unwrap();
                for k in 0..25 {
                    lib.add_note(id, &format!("writer {w} note {k}")).unwrap();
                }
            })
        })
        .collect();
    for w in writers {
        w.join().unwrap();
    }
    assert_eq!(lib.case(id).unwrap().notes.len(), 100);
}

#[test]
fn a_case_moves_between_libraries_and_hostile_directories_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut first = Library::open(&tmp.path().join("one")).unwrap();
    let file = model(tmp.path(), "vessel.obj", TRIANGLE);
    let id = first
        .add_case(&NewCase {
            name: "Exported".into(),
            fields: BTreeMap::from([("tag".into(), "teaching".into())]),
            notes: vec!["first note".into()],
            files: vec![NewFile::copy(file)],
            annotations: Annotations {
                landmarks: vec![Landmark {
                    label: "F-1".into(),
                    comment: "tip".into(),
                    position: [0.25, 0.5, 0.0],
                    file: 0,
                }],
                measurements: vec![Measurement {
                    kind: MeasurementKind::Distance,
                    label: "d".into(),
                    comment: "".into(),
                    points: vec![[0.0; 3], [1.0, 0.0, 0.0]],
                    value: 1.0,
                    unit: "mm".into(),
                    file: 0,
                }],
                ..Default::default()
            },
            created: Some("2020-05-01T10:00:00.000Z".into()),
        })
        .unwrap();
    assert_eq!(first.case(id).unwrap().created, "2020-05-01T10:00:00.000Z");
    let out = tmp.path().join("out");
    export(&first, id, &out).unwrap();
    for f in ["case.json", "models/vessel.obj", "landmarks.mrk.json", "lines.mrk.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The point list is in the file's own space (the model says SPACE=RAS).
    let mrk = std::fs::read_to_string(out.join("landmarks.mrk.json")).unwrap();
    assert!(mrk.contains("\"coordinateSystem\": \"RAS\""), "{mrk}");
    let mut second = Library::open(&tmp.path().join("two")).unwrap();
    let new = import(&mut second, &out).unwrap();
    let (a, b) = (first.case(id).unwrap(), second.case(new).unwrap());
    // Everything comes across, with the case's and the notes' own times and the files' names.
    assert_eq!(
        (a.name, a.fields, a.landmarks, a.measurements, a.created, a.notes),
        (b.name, b.fields, b.landmarks, b.measurements, b.created, b.notes)
    );
    assert_eq!(a.files[0].name, b.files[0].name);
    assert_eq!(a.files[0].hash, b.files[0].hash);
    assert!(export(&first, id, &out).is_err(), "export into a directory that is not empty");

    // Hostile directories: each refused with a reason, nothing written.
    let case_json = std::fs::read_to_string(out.join("case.json")).unwrap();
    let hostile = |name: &str, json: &str, extra: &dyn Fn(&Path)| {
        let d = tmp.path().join(name);
        std::fs::create_dir_all(d.join("models")).unwrap();
        std::fs::copy(out.join("models/vessel.obj"), d.join("models/vessel.obj")).unwrap();
        std::fs::write(d.join("case.json"), json).unwrap();
        extra(&d);
        d
    };
    let secret = model(tmp.path(), "secret.obj", TRIANGLE);
    let cases = [
        ("dotdot", case_json.replace("models/vessel.obj", "../secret.obj")),
        ("absolute", case_json.replace("models/vessel.obj", &secret.display().to_string())),
        ("mismatch", case_json.replace("\"size\": ", "\"size\": 1")),
        ("malformed", case_json[..case_json.len() / 2].to_owned()),
        ("wrong-format", case_json.replace("vena-case", "something-else")),
        ("symlink", case_json.replace("models/vessel.obj", "models/link.obj")),
        ("huge", format!("{{\"pad\": \"{}\"}}", "x".repeat(17 << 20))),
    ];
    let before = second.list(None).unwrap().len();
    let files_before = stored_files(&tmp.path().join("two"));
    for (name, json) in &cases {
        let d = hostile(name, json, &|d: &Path| {
            if *name == "symlink" {
                std::os::unix::fs::symlink(&secret, d.join("models/link.obj")).unwrap();
            }
        });
        let e = import(&mut second, &d).unwrap_err();
        assert!(matches!(e, CaseError::Import { .. }), "{name}: {e}");
    }
    // A symbolic link as the directory's case.json itself.
    let d = tmp.path().join("linked-json");
    std::fs::create_dir_all(&d).unwrap();
    std::os::unix::fs::symlink(out.join("case.json"), d.join("case.json")).unwrap();
    assert!(import(&mut second, &d).is_err());
    assert_eq!(second.list(None).unwrap().len(), before);
    assert_eq!(stored_files(&tmp.path().join("two")), files_before);
}

/// A case removed gives its id to no later case, so a command still working on the removed case
/// (a landmark snapped to its mesh, a markups import) fails instead of writing to another patient.
#[test]
fn case_ids_are_never_reused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut lib = Library::open(tmp.path()).unwrap();
    let new = |name: &str| NewCase { name: name.into(), ..Default::default() };
    let a = lib.add_case(&new("patient A")).unwrap();
    let b = lib.add_case(&new("patient B")).unwrap();
    lib.remove(b).unwrap();
    let c = lib.add_case(&new("patient C")).unwrap();
    lib.remove(c).unwrap();
    lib.remove(a).unwrap();
    let d = lib.add_case(&new("patient D")).unwrap();
    assert!(d > c && c > b && b > a, "ids {a} {b} {c} {d}");
    // And across a reopening.
    drop(lib);
    let mut lib = Library::open(tmp.path()).unwrap();
    lib.remove(d).unwrap();
    let e = lib.add_case(&new("patient E")).unwrap();
    assert!(e > d, "{e} after {d}");
    // The landmark meant for a removed case is refused, not saved to another.
    let landmark = Landmark { label: "neck".into(), comment: String::new(), position: [0.0; 3], file: 0 };
    assert!(matches!(lib.add_landmark(d, &landmark), Err(CaseError::NoCase(_))));
    assert!(lib.case(e).unwrap().landmarks.is_empty());
}

/// What is not a case library of this Vena is refused before anything in it changes: an address
/// instead of a directory, a newer library, a negative schema version, another program's
/// database.
#[test]
fn foreign_newer_and_address_libraries_are_refused_untouched() {
    for address in ["file:mem?mode=memory&x=", "file:///data/lib", "postgresql://pacs/cases"] {
        match Library::open(Path::new(address)) {
            Err(CaseError::Invalid(why)) => assert!(why.contains("not a directory"), "{address}: {why}"),
            other => panic!("{address}: {:?}", other.map(|_| "opened")),
        }
        assert!(!Path::new(address.split(':').next().unwrap()).with_extension("").join("cases.sqlite").exists());
    }
    let tmp = tempfile::tempdir().unwrap();
    let db = tmp.path().join("cases.sqlite");
    let wal = tmp.path().join("cases.sqlite-wal");
    for (setup, says) in [
        ("PRAGMA user_version = -1;", "schema version is -1"),
        (&*format!("PRAGMA user_version = {};", SCHEMA_VERSION + 1), "newer"),
        ("CREATE TABLE patients (id INTEGER, name TEXT);", "another program's database"),
    ] {
        let _ = std::fs::remove_file(&db);
        let conn = rusqlite::Connection::open(&db).unwrap();
        conn.execute_batch(setup).unwrap();
        drop(conn);
        let before = std::fs::read(&db).unwrap();
        let e = Library::open(tmp.path()).err().unwrap_or_else(|| panic!("{setup} opened"));
        assert!(e.to_string().contains(says), "{setup}: {e}");
        assert_eq!(std::fs::read(&db).unwrap(), before, "{setup}: the file was changed");
        assert!(!wal.exists(), "{setup}: the journal was switched to WAL");
    }
}

/// A measurement of no finite value is refused at the door: stored, it was exported as `null` and
/// the export could not be imported.
#[test]
fn measurements_that_are_not_finite_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut lib = Library::open(tmp.path()).unwrap();
    for (value, end) in [(f64::INFINITY, 1.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)] {
        let m = Measurement {
            kind: MeasurementKind::Distance,
            label: "far".into(),
            comment: "".into(),
            points: vec![[0.0, 0.0, 0.0], [end, 0.0, 0.0]],
            value,
            unit: "mm".into(),
            file: 0,
        };
        let new = NewCase {
            name: "n".into(),
            annotations: Annotations { measurements: vec![m], ..Default::default() },
            ..Default::default()
        };
        assert!(matches!(lib.add_case(&new), Err(CaseError::Invalid(_))), "{value} {end}");
    }
    assert!(lib.list(None).unwrap().is_empty(), "nothing half-made");
}
