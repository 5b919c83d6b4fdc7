//! Times the case library: `cargo run --release -p vena-cases --example library MODEL`.
//! Makes 10,000 cases in a fresh library (seeded without waiting for the disk), then times a
//! search that finds 1 % of them, one that finds them all, and opening a case of MODEL with 100
//! landmarks (reading it and checking the stored model's hash), medians of 21 runs.
use std::time::Instant;

use vena_cases::{Annotations, CaseStore, Landmark, Library, NewCase};

fn median(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..21)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[10]
}

fn main() {
    let model = std::env::args().nth(1).expect("MODEL");
    let dir = tempfile::tempdir().unwrap();
    let mut lib = Library::open(dir.path()).unwrap();
    lib.execute_batch("PRAGMA synchronous = OFF").unwrap();
    let seed = Instant::now();
    for k in 0..10_000 {
        let new = NewCase {
            name: format!("Case {k}"),
            fields: [
                ("patient".to_owned(), format!("P-{k:05}")),
                ("tag".to_owned(), if k % 100 == 0 { "stenosis".into() } else { "routine".into() }),
            ]
            .into(),
            notes: vec![format!("Jugular veins reviewed, note {k}").into()],
            ..Default::default()
        };
        lib.add_case(&new).unwrap();
    }
    println!("made 10,000 cases in {:.1} s", seed.elapsed().as_secs_f64());
    let mut found = 0;
    let rare = median(|| found = lib.list(Some("stenosis")).unwrap().len());
    println!("case list --search stenosis: {found} cases in {rare:.2} ms");
    let all = median(|| found = lib.list(Some("jugular")).unwrap().len());
    println!("case list --search jugular: {found} cases in {all:.2} ms");
    let landmarks = (0..100)
        .map(|k| Landmark {
            label: format!("L{k}"),
            comment: format!("landmark {k}"),
            position: [k as f64, 0.0, 1.0],
            file: 0,
        })
        .collect();
    let id = lib
        .add_case(&NewCase {
            name: "with landmarks".into(),
            files: vec![vena_cases::NewFile::copy(&model)],
            annotations: Annotations { landmarks, ..Default::default() },
            ..Default::default()
        })
        .unwrap();
    let read = median(|| {
        let case = lib.case(id).unwrap();
        assert_eq!(case.landmarks.len(), 100);
    });
    let case = lib.case(id).unwrap();
    let check = median(|| {
        lib.open_file(&case.files[0]).unwrap();
    });
    println!(
        "opening a case with 100 landmarks: reading it {read:.2} ms, checking the model's hash {check:.2} ms ({model})"
    );
}
