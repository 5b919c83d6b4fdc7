//! Files written by the reference tools (nibabel, pynrrd, SimpleITK, VTK; see fixtures/expected.json
//! for the placement each tool gives them, in LPS): the same labels, in the same place.

use std::path::{Path, PathBuf};

use vena_volume::{ErrorKind, read};

/// Writes `bytes` to `dir/name`; its path.
fn write_in(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// A number array from the tiny JSON file without a JSON dependency: `"name": [[…], …]`.
fn expected(name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(fixture("expected.json")).unwrap();
    let at = text.find(&format!("\"{name}\"")).unwrap_or_else(|| panic!("{name} in expected.json"));
    let rest = &text[at + name.len() + 3..];
    let end = rest.find("]\n  ]").or_else(|| rest.find("]\n ]")).unwrap() + 1;
    rest[..end]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e' || c == 'E'))
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect()
}

#[test]
fn every_reference_file_reads_with_its_tools_placement() {
    let names = [
        "nibabel_sform.nii",
        "nibabel_qform.nii.gz",
        "nibabel_nifti2.nii.gz",
        "pynrrd_ras.nrrd",
        "simpleitk.mha",
        "vtk_zlib.vti",
        "vtk_ascii.vti",
    ];
    let mut first: Option<Vec<f32>> = None;
    for name in names {
        let v = read(&fixture(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(v.dims, [12, 10, 8], "{name}");
        // expected.json holds the matrix row by row.
        let rows = expected(name);
        assert_eq!(rows.len(), 16, "{name}");
        let m = v.ijk_to_lps.transpose().to_cols_array();
        let err = m.iter().zip(&rows).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-5, "{name}: placement off by {err}: {m:?} vs {rows:?}");
        let labels = v.labels();
        assert_eq!(labels, vec![(1, 76), (2, 36)], "{name}");
        match &first {
            None => first = Some(v.values.to_vec().clone()),
            Some(f) => assert!(*f == v.values.to_vec(), "{name}: the same voxels"),
        }
    }
}

#[test]
fn nifti_scaling_applies_to_every_voxel() {
    // scl_slope 2 and scl_inter 1 (bytes 112 and 116): background 1, labels 3 and 5.
    let mut bytes = std::fs::read(fixture("nibabel_sform.nii")).unwrap();
    bytes[112..116].copy_from_slice(&2f32.to_le_bytes());
    bytes[116..120].copy_from_slice(&1f32.to_le_bytes());
    let v = vena_volume::read_bytes(&bytes, Path::new("scaled.nii")).unwrap();
    assert_eq!(v.labels(), vec![(1, 12 * 10 * 8 - 112), (3, 76), (5, 36)]);
    // 36.8: a NaN slope is no scaling (as nibabel reads it): the uint8 label map stays one.
    let plain = read(&fixture("nibabel_sform.nii")).unwrap();
    for (slope, inter) in [(f32::NAN, 0.0), (f32::INFINITY, 5.0), (1.0, f32::NAN)] {
        bytes[112..116].copy_from_slice(&slope.to_le_bytes());
        bytes[116..120].copy_from_slice(&inter.to_le_bytes());
        let v = vena_volume::read_bytes(&bytes, Path::new("nan.nii")).unwrap();
        assert_eq!(
            (v.scalar, &v.values.to_vec()),
            (plain.scalar, &plain.values.to_vec()),
            "slope {slope}, intercept {inter}"
        );
    }
}

#[test]
fn bad_headers_are_one_line_errors_before_any_large_allocation() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| write_in(dir.path(), name, bytes);
    let nifti = std::fs::read(fixture("nibabel_sform.nii")).unwrap();
    // Absurd dimensions.
    let mut huge = nifti.clone();
    for k in 0..3 {
        huge[42 + 2 * k..44 + 2 * k].copy_from_slice(&30000i16.to_le_bytes());
    }
    let e = read(&write("huge.nii", &huge)).unwrap_err();
    assert!(e.to_string().contains("more than Vena opens"), "{e}");
    // Data shorter than the header says.
    let e = read(&write("short.nii", &nifti[..nifti.len() - 100])).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Truncated { .. }), "{e}");
    // An unsupported type (complex).
    let mut complex = nifti.clone();
    complex[70..72].copy_from_slice(&32i16.to_le_bytes());
    let e = read(&write("complex.nii", &complex)).unwrap_err();
    assert!(e.to_string().contains("complex"), "{e}");
    // Not a NIfTI at all; an empty file.
    let e = read(&write("text.nii", b"hello")).unwrap_err();
    assert!(e.to_string().contains("too short"), "{e}");
    // NRRD: a bad size, a missing field, a multi-layer segmentation.
    let e = read(&write("bad.nrrd", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 x 10\nencoding: raw\n\n"))
        .unwrap_err();
    assert!(e.to_string().contains("'x' is not a whole number"), "{e}");
    let e = read(&write("notype.nrrd", b"NRRD0004\ndimension: 3\nsizes: 2 2 2\n\n")).unwrap_err();
    assert!(e.to_string().contains("no 'type' field"), "{e}");
    let layers = b"NRRD0004\ntype: uint8\ndimension: 4\nsizes: 3 2 2 2\nspace: left-posterior-superior\nspace directions: none (1,0,0) (0,1,0) (0,0,1)\nencoding: raw\n\n";
    let e = read(&write("layers.seg.nrrd", layers)).unwrap_err();
    assert!(e.to_string().contains("multi-layer"), "{e}");
    let mut unended = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n".to_vec();
    unended.extend_from_slice(&[0xff, 0xfe, 0, 1, 2, 3, 4, 5]);
    let e = read(&write("unended.nrrd", &unended)).unwrap_err();
    assert!(e.to_string().contains("it must end with a blank line"), "{e}");
    let big = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n";
    let e = read(&write("big.nrrd", big)).unwrap_err();
    assert!(e.to_string().contains("more than Vena opens"), "{e}");
    // MetaImage: data short, a bad type.
    let mha = b"ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nabc";
    let e = read(&write("short.mha", mha)).unwrap_err();
    assert!(e.to_string().contains("shorter than the header says: 3 of 64 bytes"), "{e}");
    let e = read(&write("type.mha", b"NDims = 3\nDimSize = 1 1 1\nElementType = MET_FANCY\nElementDataFile = LOCAL\n"))
        .unwrap_err();
    assert!(e.to_string().contains("MET_FANCY"), "{e}");
    // Every error names the file, on one line.
    assert!(
        e.to_string().starts_with(&dir.path().join("type.mha").display().to_string()) && !e.to_string().contains('\n')
    );
}

#[test]
fn cut_and_damaged_reference_files_never_panic() {
    // Every reference file cut at many lengths and with bytes changed through its header: each
    // reads or gives an error, and what reads has a value per voxel and surfaces that hold.
    for entry in std::fs::read_dir(fixture("")).unwrap() {
        let path = entry.unwrap().path();
        if vena_volume::Format::from_path(&path).is_none() {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        let mut tries: Vec<Vec<u8>> =
            (0..bytes.len()).step_by(bytes.len() / 97 + 1).map(|n| bytes[..n].to_vec()).collect();
        for at in (0..bytes.len().min(700)).step_by(7) {
            for v in [0u8, 0xff, b'9', b'-'] {
                let mut damaged = bytes.clone();
                damaged[at] = v;
                tries.push(damaged);
            }
        }
        for t in &tries {
            if let Ok(v) = vena_volume::read_bytes(t, &path) {
                assert_eq!(v.values.len(), v.voxel_count(), "{}", path.display());
                if v.voxel_count() <= 1 << 16
                    && let Ok(made) =
                        vena_volume::surface(&v, &vena_volume::SurfaceOptions { smooth: 2, ..Default::default() })
                {
                    made.mesh.validate().unwrap();
                }
            }
        }
    }
}

/// A zlib bomb: a 1×1×1 VTI whose four compressed blocks claim 64 MiB of zeros each. It used to
/// be inflated whole and widened to float64 before the extent was checked (at 1 GiB a block, a
/// 4 MB file aborted vena asking for 32 GiB); the block table is now checked against the extent
/// first.
#[test]
fn a_vti_whose_blocks_claim_more_than_its_extent_is_refused_before_inflating() {
    use std::io::Write;
    let block = 64usize << 20;
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
    let zeros = vec![0u8; 1 << 20];
    for _ in 0..64 {
        z.write_all(&zeros).unwrap();
    }
    let packed = z.finish().unwrap();
    let mut data = Vec::new();
    for word in [4u32, block as u32, block as u32] {
        data.extend_from_slice(&word.to_le_bytes());
    }
    for _ in 0..4 {
        data.extend_from_slice(&(packed.len() as u32).to_le_bytes());
    }
    for _ in 0..4 {
        data.extend_from_slice(&packed);
    }
    let mut file = br#"<?xml version="1.0"?>
<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt32" compressor="vtkZLibDataCompressor">
  <ImageData WholeExtent="0 0 0 0 0 0" Origin="0 0 0" Spacing="1 1 1">
    <Piece Extent="0 0 0 0 0 0">
      <PointData Scalars="labels">
        <DataArray type="UInt8" Name="labels" format="appended" offset="0"/>
      </PointData>
    </Piece>
  </ImageData>
  <AppendedData encoding="raw">
   _"#
    .to_vec();
    file.extend_from_slice(&data);
    file.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    assert!(file.len() < 1 << 20, "the bomb is {} bytes", file.len());
    let e = vena_volume::read_bytes(&file, Path::new("bomb.vti")).unwrap_err().to_string();
    assert!(e.contains("268435456 uncompressed bytes") && e.contains("at most 1"), "{e}");
    assert!(!e.contains('\n'), "{e}");
}

/// Headers that point the reader at what never ends (devices, FIFOs), at a directory, or far past
/// the data end in a one-line error at once instead of hanging or reading until memory runs out.
#[cfg(unix)]
#[test]
fn data_that_is_not_a_regular_file_or_skips_past_the_end_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| write_in(dir.path(), name, text);
    let head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
    let fifo = dir.path().join("pipe.raw");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    std::fs::create_dir(dir.path().join("folder")).unwrap();
    for (data, says) in [
        ("/dev/zero", "a device, FIFO or socket, not a regular file"),
        ("pipe.raw", "a device, FIFO or socket, not a regular file"),
        ("folder", "a directory, not a regular file"),
    ] {
        let p = write("detached.nhdr", &format!("{head}data file: {data}\n\n"));
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains(says) && e.contains("the data file"), "{data}: {e}");
        let mhd = write(
            "detached.mhd",
            &format!("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = {data}\n"),
        );
        let e = read(&mhd).unwrap_err().to_string();
        assert!(e.contains(says), "{data}: {e}");
    }
    // The volume file itself a link to /dev/zero.
    let link = dir.path().join("zero.vti");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let e = read(&link).unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
    // Skips past the end of the data.
    let attached = |extra: &str| {
        let mut bytes = format!("{head}{extra}\n").into_bytes();
        bytes.extend_from_slice(&[0, 1, 2, 3, 4, 5, 6, 7]);
        let p = dir.path().join("skip.nrrd");
        std::fs::write(&p, bytes).unwrap();
        read(&p)
    };
    let e = attached("line skip: 1000000000000000000\n").unwrap_err().to_string();
    assert!(e.contains("line skip 1000000000000000000 passes the end of the data"), "{e}");
    let e = attached("byte skip: 9223372036854775807\n").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Truncated { .. }), "{e}");
    let e = attached("byte skip: -2\n").unwrap_err().to_string();
    assert!(e.contains("byte skip -2"), "{e}");
    assert_eq!(attached("").unwrap().values.to_vec(), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
}

/// A header line quoted back in an error cannot act on the terminal or bury the message: control
/// characters come out escaped, and the message is cut short.
#[test]
fn errors_quote_hostile_header_text_escaped_and_short() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| write_in(dir.path(), name, bytes);
    let escape = write("escape.nrrd", b"NRRD0004\n\x1b]0;owned\x07\x1b[2J\n\n");
    let e = read(&escape).unwrap_err().to_string();
    assert!(!e.chars().any(char::is_control), "{e:?}");
    assert!(e.contains("\\u{1b}]0;owned"), "{e}");
    let mut nul = b"NRRD0004\n".to_vec();
    nul.extend(std::iter::repeat_n(0u8, 32 * 1024));
    nul.extend_from_slice(b"\n\n");
    let e = read(&write("nul.nrrd", &nul)).unwrap_err().to_string();
    assert!(e.chars().count() <= 401 && !e.contains('\0'), "{} characters", e.chars().count());
    let e = read(&write("escape.mhd", b"NDims = 3\n\x1b[31mDimSize\n")).unwrap_err().to_string();
    assert!(!e.chars().any(char::is_control), "{e:?}");
}

/// 36.7: MetaImage `HeaderSize` skips bytes before the data (4096 junk bytes became a "label 7"
/// and shifted the volume); -1 means the data is at the end of the file, as ITK reads it.
#[test]
fn metaimage_header_size_skips_to_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0u8..8).collect();
    let mut raw = vec![7u8; 4096];
    raw.extend_from_slice(&data);
    write_in(dir.path(), "junk.raw", &raw);
    let head = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n";
    let want: Vec<f32> = data.iter().map(|&v| v as f32).collect();
    for size in ["4096", "-1"] {
        let mhd = write_in(dir.path(), "junk.mhd", format!("{head}HeaderSize = {size}\nElementDataFile = junk.raw\n"));
        assert_eq!(read(&mhd).unwrap().values.to_vec(), want, "HeaderSize {size}");
        let mut mha = format!("{head}HeaderSize = {size}\nElementDataFile = LOCAL\n").into_bytes();
        mha.extend_from_slice(&raw);
        let mha = write_in(dir.path(), "junk.mha", mha);
        assert_eq!(read(&mha).unwrap().values.to_vec(), want, "LOCAL, HeaderSize {size}");
    }
    for (size, says) in [("-2", "HeaderSize '-2'"), ("9000", "HeaderSize 9000 is more than")] {
        let mhd = write_in(dir.path(), "junk.mhd", format!("{head}HeaderSize = {size}\nElementDataFile = junk.raw\n"));
        let e = read(&mhd).unwrap_err().to_string();
        assert!(e.contains(says), "{size}: {e}");
    }
}

/// 36.10: a VTI in two pieces (as VTK writes large images) reads whole; extents of inf or NaN and
/// a negative offset are refused by name instead of giving nonsense sizes or offset 0.
#[test]
fn vti_pieces_are_put_together_and_bad_extents_refused() {
    let dir = tempfile::tempdir().unwrap();
    let vti = |whole: &str, pieces: &[(&str, &str)], offset: &str| {
        let mut text = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\">\n\
             <ImageData WholeExtent=\"{whole}\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n"
        );
        for (extent, values) in pieces {
            text.push_str(&format!(
                "<Piece Extent=\"{extent}\"><PointData Scalars=\"v\">\
                 <DataArray type=\"UInt8\" Name=\"v\" format=\"ascii\"{offset}>{values}</DataArray>\
                 </PointData></Piece>\n"
            ));
        }
        text.push_str("</ImageData>\n</VTKFile>\n");
        write_in(dir.path(), "pieces.vti", text)
    };
    let two = vti("0 1 0 1 0 1", &[("0 1 0 1 0 0", "1 2 3 4"), ("0 1 0 1 1 1", "5 6 7 8")], "");
    assert_eq!(read(&two).unwrap().values.to_vec(), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    // Split along x instead: each piece's rows land in their place.
    let across = vti("0 1 0 1 0 1", &[("0 0 0 1 0 1", "1 3 5 7"), ("1 1 0 1 0 1", "2 4 6 8")], "");
    assert_eq!(read(&across).unwrap().values.to_vec(), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    let half = vti("0 1 0 1 0 1", &[("0 1 0 1 0 0", "1 2 3 4")], "");
    assert!(matches!(read(&half).unwrap_err().kind, ErrorKind::Truncated { .. }));
    for (whole, says) in
        [("0 inf 0 1 0 1", "'inf' is not a whole number"), ("0 nan 0 1 0 1", "'nan'"), ("0 1 0 1 3 1", "no range")]
    {
        let p = vti(whole, &[("0 1 0 1 0 1", "1 2 3 4 5 6 7 8")], "");
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains(says), "{whole}: {e}");
    }
    let outside = vti("0 1 0 1 0 1", &[("0 1 0 1 0 2", "1 2 3 4 5 6 7 8 9 10 11 12")], "");
    assert!(read(&outside).unwrap_err().to_string().contains("outside the WholeExtent"));
    let negative = vti("0 1 0 1 0 1", &[("0 1 0 1 0 1", "1 2 3 4 5 6 7 8")], " offset=\"-5\"");
    assert!(read(&negative).unwrap_err().to_string().contains("offset '-5'"));
}

/// 36.9–36.11: a gzip stream with a wrong checksum is an error; a NIfTI is read gzipped or not as
/// its bytes say, whatever its name; ASCII NRRD data may be spaced any way; a 2-D NRRD slice in
/// a coronal plane is placed (its third axis is its normal).
#[test]
fn files_other_tools_write_read_and_damaged_ones_do_not() {
    use std::io::Write as _;
    let dir = tempfile::tempdir().unwrap();
    let plain = std::fs::read(fixture("nibabel_sform.nii")).unwrap();
    let want = read(&fixture("nibabel_sform.nii")).unwrap().values.to_vec();
    let gzip = |bytes: &[u8]| {
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(bytes).unwrap();
        gz.finish().unwrap()
    };
    let zipped = gzip(&plain);
    assert_eq!(read(&write_in(dir.path(), "plain-named.nii.gz", &plain)).unwrap().values.to_vec(), want);
    assert_eq!(read(&write_in(dir.path(), "zipped-named.nii", &zipped)).unwrap().values.to_vec(), want);
    // The CRC-32 is the stream's last 8 bytes but 4: flip one bit of it.
    let mut damaged = zipped.clone();
    let at = damaged.len() - 8;
    damaged[at] ^= 1;
    let e = read(&write_in(dir.path(), "damaged.nii.gz", &damaged)).unwrap_err().to_string();
    assert!(e.contains("gzip data is damaged"), "{e}");
    let nrrd_head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n";
    let mut bytes = nrrd_head.as_bytes().to_vec();
    let mut stream = gzip(&[0, 1, 2, 3, 4, 5, 6, 7]);
    let at = stream.len() - 8;
    stream[at] ^= 1;
    bytes.extend_from_slice(&stream);
    let e = read(&write_in(dir.path(), "damaged.nrrd", &bytes)).unwrap_err().to_string();
    assert!(e.contains("gzip data is damaged"), "{e}");

    let ascii = "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n";
    let spaced = format!("{ascii}1{}2\t\t\t3\n\n\n\n4 {}5 6 7\r\n8\n", " ".repeat(500), " ".repeat(300));
    assert_eq!(
        read(&write_in(dir.path(), "spaced.nrrd", spaced)).unwrap().values.to_vec(),
        vec![1., 2., 3., 4., 5., 6., 7., 8.]
    );
    let long = format!("{ascii}{} 2 3 4 5 6 7 8\n", "1".repeat(100));
    assert!(
        read(&write_in(dir.path(), "long.nrrd", long)).unwrap_err().to_string().contains("more than 64 characters")
    );

    let coronal = write_in(
        dir.path(),
        "coronal.nrrd",
        "NRRD0004\ntype: uint8\ndimension: 2\nspace: left-posterior-superior\nsizes: 2 2\n\
         space directions: (0.5,0,0) (0,0,0.8)\nspace origin: (10,20,30)\nencoding: ascii\n\n1 2 3 4\n",
    );
    // Micro-CT voxels of 1e-4 mm (their determinant is 1e-12).
    let tiny = write_in(
        dir.path(),
        "tiny.mha",
        "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementSpacing = 1e-4 1e-4 1e-4\nElementDataFile = LOCAL\n\x00\x01\x02\x03\x04\x05\x06\x07",
    );
    assert!((read(&tiny).unwrap().spacing()[0] - 1e-4).abs() < 1e-12);
    let v = read(&coronal).unwrap();
    assert_eq!(v.dims, [2, 2, 1]);
    let p = v.position(glam::DVec3::new(1.0, 1.0, 0.0));
    assert!((p - glam::DVec3::new(10.5, 20.0, 30.8)).length() < 1e-9, "{p}");
    assert!((v.spacing()[2] - 0.5).abs() < 1e-9, "one pixel deep: {:?}", v.spacing());
}

/// 36.6: a data file outside the header's folder (`../…`, an absolute path) is read with a warning.
#[test]
fn a_data_file_outside_the_headers_folder_is_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("headers")).unwrap();
    let raw = write_in(dir.path(), "elsewhere.raw", [0u8, 1, 2, 3, 4, 5, 6, 7]);
    let head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
    for name in ["../elsewhere.raw".to_owned(), raw.display().to_string()] {
        let p = write_in(&dir.path().join("headers"), "h.nhdr", format!("{head}data file: {name}\n\n"));
        let v = read(&p).unwrap();
        assert_eq!(v.values.len(), 8);
        assert!(v.warnings.iter().any(|w| w.contains("outside the header's folder")), "{name}: {:?}", v.warnings);
    }
    write_in(&dir.path().join("headers"), "beside.raw", [0u8; 8]);
    let p = write_in(&dir.path().join("headers"), "h.nhdr", format!("{head}data file: beside.raw\n\n"));
    assert!(read(&p).unwrap().warnings.is_empty());
}
