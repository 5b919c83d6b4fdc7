//! The DICOM reader against what SimpleITK's ImageSeriesReader reads from the same files
//! (tests/data/dicom/expected.json, written with them by scripts/make_dicom_fixtures.py): the
//! placement within 1e-3 mm and every voxel's value.

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde_json::Value;
use vena_volume::dicom::{self, DicomOptions};
use vena_volume::{Format, Volume};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/dicom").join(rel)
}

fn expected() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data("expected.json")).unwrap()).unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn read(rel: &str, series: Option<&str>) -> Volume {
    let options = DicomOptions { series: series.map(str::to_owned), ..Default::default() };
    vena_volume::read_with(&data(rel), &options).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The volume is placed as ITK places it and holds ITK's values (within `tolerance`).
fn agrees(volume: &Volume, itk: &Value, tolerance: f32) {
    let size: Vec<usize> = numbers(&itk["size"]).iter().map(|&s| s as usize).collect();
    assert_eq!(volume.dims.to_vec(), size);
    let (origin, spacing, direction) = (numbers(&itk["origin"]), numbers(&itk["spacing"]), numbers(&itk["direction"]));
    let m = volume.ijk_to_lps;
    let at = m.w_axis.truncate();
    assert!((at - DVec3::from_slice(&origin)).length() < 1e-3, "origin {at} against ITK's {origin:?}");
    for (axis, column) in [m.x_axis, m.y_axis, m.z_axis].into_iter().enumerate() {
        let want = DVec3::new(direction[axis], direction[3 + axis], direction[6 + axis]) * spacing[axis];
        let got = column.truncate();
        assert!((got - want).length() < 1e-4, "axis {axis}: {got} against ITK's {want}");
    }
    let values = numbers(&itk["values"]);
    assert_eq!(volume.values.len(), values.len());
    let worst = (0..values.len()).map(|i| (volume.values.get(i) - values[i] as f32).abs()).fold(0.0f32, f32::max);
    assert!(worst <= tolerance, "a value differs from ITK's by {worst}");
}

#[test]
fn a_study_lists_its_series_and_reads_the_largest_as_itk_does() {
    let e = expected();
    let scan = dicom::scan(&data("study")).unwrap();
    assert_eq!(scan.series.len(), 2, "{:?}", scan.series);
    let (ct, mr) = (&scan.series[0], &scan.series[1]);
    assert_eq!((ct.number, ct.modality.as_str(), ct.slices, ct.columns, ct.rows), (Some(3), "CT", 8, 12, 10));
    assert_eq!((mr.number, mr.modality.as_str(), mr.slices, mr.files), (Some(5), "MR", 5, 5));
    assert_eq!(ct.description, "CTA tilted");
    assert!((ct.slice_spacing().unwrap() - 1.25).abs() < 1e-5, "from the positions, not SliceThickness 9.9");
    assert_eq!(ct.pixel_spacing, Some([0.7, 0.8]));
    assert_eq!(scan.skipped_count, 1, "notes.txt: {:?}", scan.skipped);
    // The largest series by default, said so; file names and instance numbers are shuffled.
    let v = read("study", None);
    assert_eq!(v.format, Format::Dicom);
    assert!(v.warnings[0].contains("series 3 (CTA tilted)") && v.warnings[0].contains("--series"), "{:?}", v.warnings);
    assert!(v.warnings.iter().any(|w| w.contains("1 files that are not DICOM")), "{:?}", v.warnings);
    agrees(&v, &e["study"]["3"], 0.0);
    // Hounsfield units: stored − 1024.
    assert_eq!(v.values.get(0), -500.0 - 1024.0);
    // --series by number or UID; the MR's slope 2 and intercept 10.
    let m = read("study", Some("5"));
    agrees(&m, &e["study"]["5"], 0.0);
    let by_uid = read("study", Some(&mr.uid));
    assert_eq!(by_uid.values, m.values);
    // A file of a series reads its own series.
    let one = std::fs::read_dir(data("study/mr")).unwrap().next().unwrap().unwrap().path();
    let own = vena_volume::read(&one).unwrap();
    assert_eq!(own.dims, m.dims);
    let missing =
        vena_volume::read_with(&data("study"), &DicomOptions { series: Some("4".into()), ..Default::default() });
    let why = missing.unwrap_err().to_string();
    assert!(why.contains("--series 4: no such series") && why.contains("series 3 (CTA tilted)"), "{why}");
}

#[test]
fn every_transfer_syntax_decodes_to_itks_values() {
    let e = expected();
    for name in ["implicit", "deflate", "rle", "jpeg-lossless", "jpeg2000-lossless", "jpeg-baseline"] {
        let v = read(&format!("syntax/{name}"), None);
        // JPEG baseline is lossy: two decoders may round its inverse DCT apart.
        let tolerance = if name == "jpeg-baseline" { 2.0 } else { 0.0 };
        agrees(&v, &e[&format!("syntax/{name}")]["11"], tolerance);
    }
    let scan = dicom::scan(&data("syntax/jpeg2000-lossless")).unwrap();
    assert_eq!(scan.series[0].transfer_syntaxes, vec!["JPEG 2000 Lossless".to_owned()]);
}

#[test]
fn a_missing_slice_is_named_and_the_gap_resampled() {
    let e = &expected()["gap"]["9"];
    let v = read("gap", None);
    // Positions 0, 1.25, 2.5, 5, 6.25: six slices 1.25 apart, the fourth halfway between the
    // third and fourth files.
    assert_eq!(v.dims, [12, 10, 6]);
    let w = v.warnings.iter().find(|w| w.contains("unevenly")).expect("a warning");
    assert!(w.contains("2.500 mm between") && w.contains("slice") && w.contains("resampled to 6 slices"), "{w}");
    assert!((v.ijk_to_lps.z_axis.truncate().length() - 1.25).abs() < 1e-6);
    let stored = numbers(&e["stored"]);
    let plane = 120;
    for (k, want) in [(0usize, 0.0f64), (2, 2.0), (4, 3.0), (5, 4.0)] {
        for i in [0, 17, 119] {
            assert_eq!(f64::from(v.values.get(k * plane + i)), stored[want as usize * plane + i], "slice {k}");
        }
    }
    let halfway = 0.5 * (stored[2 * plane + 5] + stored[3 * plane + 5]);
    assert!((f64::from(v.values.get(3 * plane + 5)) - halfway).abs() < 1e-3);
}

#[test]
fn an_enhanced_multi_frame_file_is_placed_by_its_frames_groups() {
    let e = &expected()["enhanced"]["7"];
    let v = read("enhanced", None);
    assert_eq!(v.dims, [8, 6, 5]);
    let (origin, spacing, direction) = (numbers(&e["origin"]), numbers(&e["spacing"]), numbers(&e["direction"]));
    assert!((v.ijk_to_lps.w_axis.truncate() - DVec3::from_slice(&origin)).length() < 1e-3);
    let m = v.ijk_to_lps;
    for (axis, column) in [m.x_axis, m.y_axis, m.z_axis].into_iter().enumerate() {
        let want = DVec3::new(direction[axis], direction[3 + axis], direction[6 + axis]) * spacing[axis];
        assert!((column.truncate() - want).length() < 1e-4, "axis {axis}");
    }
    // The frames were stored out of order; the shared rescale is 0.5 and −3.
    for (i, s) in numbers(&e["stored"]).iter().enumerate() {
        assert_eq!(f64::from(v.values.get(i)), s * 0.5 - 3.0, "voxel {i}");
    }
}

#[test]
fn bad_files_are_refused_with_the_file_and_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let study = data("syntax/implicit");
    let files: Vec<PathBuf> = std::fs::read_dir(&study).unwrap().map(|e| e.unwrap().path()).collect();
    // A slice cut short.
    for f in &files {
        std::fs::copy(f, dir.path().join(f.file_name().unwrap())).unwrap();
    }
    let cut = dir.path().join(files[0].file_name().unwrap());
    let bytes = std::fs::read(&cut).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() - 40]).unwrap();
    let why = vena_volume::read(dir.path()).unwrap_err().to_string();
    assert!(why.contains(&cut.display().to_string()), "{why}");
    // Two slices at one position.
    std::fs::write(&cut, &bytes).unwrap();
    let twin = dir.path().join("twin");
    let mut other = std::fs::read(&files[1]).unwrap();
    std::fs::copy(&files[1], &twin).unwrap();
    let why = vena_volume::read(dir.path()).unwrap_err().to_string();
    assert!(why.contains("same position"), "{why}");
    std::fs::remove_file(&twin).unwrap();
    // Noise after the preamble; an empty folder.
    other.truncate(200);
    other[132..].fill(0xff);
    std::fs::write(dir.path().join("noise.dcm"), &other).unwrap();
    let v = vena_volume::read(dir.path()).unwrap();
    assert!(v.warnings.iter().any(|w| w.contains("1 files that are not DICOM")), "{:?}", v.warnings);
    let empty = tempfile::tempdir().unwrap();
    let why = vena_volume::read(empty.path()).unwrap_err().to_string();
    assert!(why.contains("no DICOM image series"), "{why}");
}
