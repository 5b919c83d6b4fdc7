//! The `vena` binary as a user runs it, on real files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vena(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vena")).args(args).output().expect("run vena")
}

fn corpus(rel: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(rel);
    assert!(p.is_file(), "missing {}", p.display());
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn info_json_reports_the_real_vessel() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let out = vena(&["info", "--json", s(&vtp)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &json[0];
    assert_eq!(r["format"], "VTK XML (VTP)");
    assert_eq!(r["vertices"], 3862);
    assert_eq!(r["triangles"], 7485);
    assert_eq!(r["boundary_edges"], 241);
    assert_eq!(r["non_manifold_edges"], 0);
    assert_eq!(r["components"], 1);
    assert_eq!(r["closed"], false);
    assert!(r["volume"].is_null(), "an open tube has no volume");
    assert!((r["area"].as_f64().unwrap() - 197.484).abs() < 0.01);
    assert!((r["radius"].as_f64().unwrap() - 9.921).abs() < 0.01);
}

#[test]
fn info_text_lists_groups_and_warnings() {
    let out = vena(&["info", s(&corpus("quirks/assimp/testmixed.obj"))]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("triangles    12"), "{text}");
    assert!(text.contains("line 15: line (l) elements are not surfaces and were skipped (6 times)"), "{text}");
    let sample = vena(&["info", "sample"]);
    let text = String::from_utf8(sample.stdout).unwrap();
    assert!(text.contains("right internal jugular vein") && text.contains("closed"), "{text}");
}

#[test]
fn errors_are_one_line_with_file_and_line_and_exit_2() {
    let bad = corpus("quirks/trimesh/notenoughindices.obj");
    let out = vena(&["info", s(&bad)]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("notenoughindices.obj:9: a face needs at least 3 vertices, this one has 2"), "{err}");
    // Several files: the good ones are still reported.
    let good = corpus("quirks/draco/octagon.obj");
    let out = vena(&["info", "--json", s(&good), s(&bad)]);
    assert_eq!(out.status.code(), Some(2));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json.as_array().unwrap().len(), 1);
    let missing = vena(&["info", "/no/such/file.obj"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/no/such/file.obj: cannot read the file"));
}

#[test]
fn convert_between_formats() {
    let dir = tempfile::tempdir().unwrap();
    let obj = corpus("vascular/aneurisk_C0015_ica_vampy.obj");
    for name in ["a.ply", "a.stl", "a.obj"] {
        let target = dir.path().join(name);
        let out = vena(&["convert", s(&obj), s(&target)]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let info = vena(&["info", "--json", s(&target)]);
        let json: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
        assert_eq!((json[0]["vertices"].as_u64(), json[0]["triangles"].as_u64()), (Some(3862), Some(7485)), "{name}");
    }
    let out = vena(&["convert", s(&obj), s(&dir.path().join("a.xyz"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot tell the output format"));
}

#[test]
fn render_writes_the_picture_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("aneurysm.png");
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let run = vena(&[
        "render",
        s(&vtp),
        "-o",
        s(&out),
        "--size",
        "320x200",
        "--shading",
        "gouraud",
        "--view",
        "iso",
        "--background",
        "#000000",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let image = image::open(&out).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), (320, 200));
    let lit = image.pixels().filter(|p| p[0] > 40).count();
    assert!(lit > 2000, "the vessel covers part of the picture: {lit} red pixels");
    assert_eq!(*image.get_pixel(0, 0), image::Rgb([0, 0, 0]), "the background asked for");
    // Without a file: the built-in sample.
    let sample = dir.path().join("sample.png");
    let run = vena(&["render", "-o", s(&sample), "--size", "64x64", "--msaa", "1"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let sample = image::open(&sample).unwrap().to_rgb8();
    assert_eq!(sample.dimensions(), (64, 64));
    // The neck veins are blood red over the dark default background.
    let red = sample.pixels().filter(|p| p[0] > 60 && u16::from(p[0]) > 2 * u16::from(p[1])).count();
    assert!(red > 200, "the built-in sample is in the picture: {red} red pixels");
    // `sample` names it too, in the one place every command resolves it.
    let named = dir.path().join("named.png");
    let run = vena(&["render", "sample", "-o", s(&named), "--size", "64x64", "--msaa", "1"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(image::open(&named).unwrap().to_rgb8(), sample, "`sample` is the built-in sample");
}

#[test]
fn msaa_takes_the_sample_counts_the_adapter_supports_and_names_them_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.png");
    for n in ["1", "4"] {
        let run = vena(&["render", "-o", s(&out), "--size", "32x32", "--msaa", n]);
        assert!(run.status.success(), "--msaa {n}: {}", String::from_utf8_lossy(&run.stderr));
    }
    for n in ["2", "3"] {
        let run = vena(&["render", "-o", s(&out), "--size", "32x32", "--msaa", n]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "--msaa {n} is refused: {err}");
        assert!(err.contains(&format!("{n}× MSAA is not supported")) && err.contains("use one of 1, 4"), "{err}");
        let ours: Vec<&str> = err.lines().filter(|l| l.starts_with("vena")).collect();
        assert_eq!(ours.len(), 1, "one line: {err}");
    }
}

#[test]
fn aa_chooses_the_anti_aliasing_and_auto_is_fxaa_on_a_software_renderer() {
    let dir = tempfile::tempdir().unwrap();
    let render = |aa: &[&str]| {
        let out = dir.path().join(format!("aa{}.png", aa.join("_")));
        let mut args = vec!["render", "-o", s(&out), "--size", "96x96"];
        args.extend_from_slice(aa);
        let run = vena(&args);
        let err = String::from_utf8_lossy(&run.stderr).into_owned();
        assert!(run.status.success(), "{aa:?}: {err}");
        (image::open(&out).unwrap().to_rgba8(), err)
    };
    let (auto, said) = render(&[]);
    assert!(said.contains("anti-aliasing FXAA"), "the default, on lavapipe: {said}");
    let (fxaa, _) = render(&["--aa", "fxaa"]);
    assert!(auto == fxaa, "auto is FXAA on a software renderer");
    let (off, said) = render(&["--aa", "off"]);
    assert!(said.contains("anti-aliasing Off"), "{said}");
    let (msaa, said) = render(&["--aa", "msaa4"]);
    assert!(said.contains("anti-aliasing 4× MSAA"), "{said}");
    assert!(off != fxaa && off != msaa && fxaa != msaa, "three different pictures");
    let (mean, said) = render(&["--aa", "accumulate"]);
    assert!(said.contains("anti-aliasing 8 jittered pictures"), "{said}");
    assert!(mean != off && mean != fxaa && mean != msaa, "accumulation draws its own picture");
    assert!(render(&["--msaa", "1"]).0 == off, "--msaa 1 is --aa off");
    assert!(render(&["--msaa", "4"]).0 == msaa, "--msaa 4 is --aa msaa4");
    let run = vena(&["render", "-o", s(&dir.path().join("x.png")), "--aa", "fxaa", "--msaa", "4"]);
    assert_eq!(run.status.code(), Some(2), "--aa and --msaa together are refused");
}

#[test]
fn lod_on_draws_a_level_of_detail_that_looks_as_the_model() {
    // The sample's neck veins subdivided once (775,080 triangles), at 1280×720.
    let dir = tempfile::tempdir().unwrap();
    let render = |lod: &str| {
        let out = dir.path().join(format!("lod_{lod}.png"));
        let args = ["render", "sample", "--subdivide", "1", "-o", s(&out), "--size", "1280x720", "--lod", lod];
        let run = vena(&args);
        let err = String::from_utf8_lossy(&run.stderr).into_owned();
        assert!(run.status.success(), "--lod {lod}: {err}");
        (image::open(&out).unwrap().to_rgba8(), err)
    };
    let (full, said) = render("off");
    assert!(!said.contains("level of detail"), "{said}");
    let (simpler, said) = render("on");
    assert!(said.contains("drawn as level of detail"), "{said}");
    let off = full.pixels().zip(simpler.pixels()).filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 32)).count();
    let share = off as f64 / f64::from(full.width() * full.height());
    assert!(share <= 0.005, "{:.3} % of pixels differ by more than 32", share * 100.0);
    let (_, said) = render("auto");
    assert!(!said.contains("level of detail"), "auto builds no levels for one picture: {said}");
}

#[test]
fn render_refuses_bad_requests_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    for args in [
        vec!["render", "--size", "0x10", "-o", s(&out)],
        vec!["render", "--shading", "7", "-o", s(&out)],
        vec!["render", "--view", "sideways", "-o", s(&out)],
        vec!["render", "--color", "red", "-o", s(&out)],
        vec!["render", "--adapter", "no-such-adapter", "-o", s(&out)],
        vec!["render", "/no/such.obj", "-o", s(&out)],
    ] {
        let run = vena(&args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        assert!(!run.stderr.is_empty(), "{args:?}");
    }
    let run = vena(&["render", "--adapter", "no-such-adapter", "-o", s(&out)]);
    assert!(String::from_utf8_lossy(&run.stderr).contains("no adapter's name contains 'no-such-adapter'; available:"));
    assert!(!out.exists());
}

#[test]
fn subdivide_writes_the_finer_model_with_exact_counts() {
    let dir = tempfile::tempdir().unwrap();
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let before: serde_json::Value = serde_json::from_slice(&vena(&["info", "--json", s(&vtp)]).stdout).unwrap();
    let count = |key: &str| before[0][key].as_u64().unwrap();
    let (v, f, b) = (count("vertices"), count("triangles"), count("boundary_edges"));
    // Every edge has two triangles but the boundary's one: E = (3F + B) / 2. Each level halves
    // the boundary edges.
    let e = (3 * f + b) / 2;
    let e1 = (3 * 4 * f + 2 * b) / 2;
    for (scheme, levels, name, vertices, triangles, boundary) in [
        ("loop", "1", "loop.ply", v + e, 4 * f, 2 * b),
        ("original", "1", "original.obj", v + e + f, 6 * f, 2 * b),
        ("loop", "2", "loop2.stl", v + e + e1, 16 * f, 4 * b),
    ] {
        let target = dir.path().join(name);
        let run = vena(&["subdivide", s(&vtp), "-o", s(&target), "--scheme", scheme, "--levels", levels]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let info: serde_json::Value = serde_json::from_slice(&vena(&["info", "--json", s(&target)]).stdout).unwrap();
        assert_eq!(info[0]["triangles"].as_u64(), Some(triangles), "{name}");
        assert_eq!(info[0]["vertices"].as_u64(), Some(vertices), "{name}");
        assert_eq!(info[0]["boundary_edges"].as_u64(), Some(boundary), "{name}");
        assert_eq!(info[0]["non_manifold_edges"].as_u64(), Some(0), "{name}");
    }
    // The textbook rule moves the vertices differently from the original rule.
    let textbook = dir.path().join("textbook.obj");
    let run = vena(&["subdivide", s(&vtp), "-o", s(&textbook), "--rule", "textbook"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let a = std::fs::read_to_string(dir.path().join("original.obj")).unwrap();
    let b = std::fs::read_to_string(&textbook).unwrap();
    assert_ne!(a, b);
    assert_eq!(a.lines().count(), b.lines().count());
    // Bad requests: exit 2 and a reason.
    for args in [
        vec!["subdivide", s(&vtp), "-o", s(&textbook), "--scheme", "butterfly"],
        vec!["subdivide", s(&vtp), "-o", s(&textbook), "--levels", "30"],
        vec!["subdivide", "/no/such.obj", "-o", s(&textbook)],
    ] {
        let run = vena(&args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        assert!(!run.stderr.is_empty(), "{args:?}");
    }
    let run = vena(&["subdivide", s(&vtp), "-o", s(&textbook), "--levels", "30"]);
    assert!(
        String::from_utf8_lossy(&run.stderr).contains("more than Vena can index"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn render_draws_the_subdivided_model() {
    let dir = tempfile::tempdir().unwrap();
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let picture = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["render", s(&vtp), "-o", s(&out), "--size", "96x96", "--shading", "flat"];
        args.extend_from_slice(extra);
        let run = vena(&args);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        image::open(&out).unwrap().to_rgb8()
    };
    let coarse = picture("coarse.png", &[]);
    let fine = picture("fine.png", &["--subdivide", "1", "--scheme", "loop"]);
    assert_eq!(fine.dimensions(), (96, 96));
    let changed = coarse.pixels().zip(fine.pixels()).filter(|(a, b)| a != b).count();
    assert!(changed > 100, "the subdivided render differs from the plain one in only {changed} pixels");
}

#[test]
fn render_stereo_interlaces_rows_from_the_screen_row() {
    let dir = tempfile::tempdir().unwrap();
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let picture = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["render", s(&vtp), "-o", s(&out), "--size", "90x70"];
        args.extend_from_slice(extra);
        if !extra.iter().any(|a| a.starts_with("--eye-separation")) {
            args.extend_from_slice(&["--eye-separation", "2"]);
        }
        let run = vena(&args);
        assert!(run.status.success(), "{args:?}: {}", String::from_utf8_lossy(&run.stderr));
        image::open(&out).unwrap().to_rgb8()
    };
    let left = picture("l.png", &["--stereo", "left"]);
    let right = picture("r.png", &["--stereo", "right"]);
    assert_ne!(left, right);
    let rows = picture("rows.png", &["--stereo", "row-interlaced"]);
    let shifted = picture("shifted.png", &["--stereo", "row-interlaced", "--screen-offset", "5,-3"]);
    let swapped = picture("swapped.png", &["--stereo", "row-interlaced", "--swap-eyes"]);
    let negative = picture("negative.png", &["--stereo", "row-interlaced", "--eye-separation=-2"]);
    for (x, y, p) in rows.enumerate_pixels() {
        let (even, odd) = (left.get_pixel(x, y), right.get_pixel(x, y));
        assert_eq!(p, if y % 2 == 0 { even } else { odd }, "({x}, {y})");
        // Starting on an odd screen row swaps which rows each eye gets.
        assert_eq!(shifted.get_pixel(x, y), if y % 2 == 0 { odd } else { even }, "({x}, {y})");
    }
    assert_eq!(swapped, shifted);
    assert_eq!(negative, swapped);
    // `vena info` tells the model units the separation is given in.
    let info: serde_json::Value = serde_json::from_slice(&vena(&["info", "--json", s(&vtp)]).stdout).unwrap();
    let (d, e) = (info[0]["framing_distance"].as_f64().unwrap(), info[0]["default_eye_separation"].as_f64().unwrap());
    assert!(d > info[0]["radius"].as_f64().unwrap() && (e * 30.0 - d).abs() < 1e-3, "{d} {e}");
    for args in [
        vec!["render", s(&vtp), "--stereo", "sideways"],
        vec!["render", s(&vtp), "--stereo", "left", "--convergence", "-1"],
        vec!["render", s(&vtp), "--stereo", "left", "--screen-offset", "3"],
        vec!["render", s(&vtp), "--stereo", "left", "--eye-separation", "inf"],
    ] {
        let run = vena(&args);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        assert!(!run.stderr.is_empty());
    }
}

#[test]
fn centreline_writes_vtp_and_json() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("cl.vtp");
    let out = vena(&["centerline", s(&vtp), "-o", s(&out_path), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["ends"].as_array().unwrap().len(), 3);
    assert_eq!(json["branches"].as_array().unwrap().len(), 3);
    let bif = &json["bifurcations"][0];
    assert_eq!(bif["daughters"].as_array().unwrap().len(), 2);
    assert!(bif["between_daughters"][0]["degrees"].as_f64().unwrap() > 10.0);
    for b in json["branches"].as_array().unwrap() {
        assert!(b["length"].as_f64().unwrap() > 1.0);
        assert!(b["inscribed_radius"]["mean"].as_f64().unwrap() > 0.5);
        assert!(
            b["equivalent_radius"]["mean"].as_f64().unwrap() >= b["inscribed_radius"]["mean"].as_f64().unwrap() * 0.9
        );
    }
    let text = std::fs::read_to_string(&out_path).unwrap();
    assert!(text.contains(r#"Name="MaximumInscribedSphereRadius""#) && text.contains(r#"Name="EquivalentRadius""#));
    // Text output, and given ends in the wrong form.
    let out = vena(&["centerline", s(&vtp)]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("3 ends (source: end 0), 3 branches, 1 bifurcations"));
    let out = vena(&["centerline", s(&vtp), "--ends", "1,2;3,4,5"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not x,y,z"));
    // A negative first coordinate is a point, not an option (only `--ends=` worked).
    let out = vena(&["centerline", s(&vtp), "--ends", "-37.5,28.7,29.8;31.5,31.7,41.0", "--source", "-37.5,28.7,29.8"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!said.contains("unexpected argument") && !said.contains("is not x,y,z"), "{said}");
}

/// Issue 34: the sample's branch radii leave out its tips and bifurcations. Counted, five
/// branches had a least inscribed radius of 0 to 1.5e-5 (the line running into a dome) and
/// several a greatest equivalent radius twice their mean (the section cutting two vessels).
#[test]
fn sample_branch_radii_leave_out_tips_and_bifurcations() {
    let out = vena(&["centerline", "sample", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (mut measured, mut too_short) = (0, 0);
    for (i, b) in json["branches"].as_array().unwrap().iter().enumerate() {
        if b["over"].is_null() {
            assert!(b["inscribed_radius"].is_null() && b["equivalent_radius"].is_null(), "branch {i}: {b}");
            too_short += 1;
            continue;
        }
        measured += 1;
        let (from, to) = (b["over"]["from"].as_f64().unwrap(), b["over"]["to"].as_f64().unwrap());
        assert!(from < to && to <= b["length"].as_f64().unwrap(), "branch {i}: over {from}-{to}");
        for name in ["inscribed_radius", "equivalent_radius"] {
            let r = &b[name];
            let (mean, min, max) =
                (r["mean"].as_f64().unwrap(), r["min"].as_f64().unwrap(), r["max"].as_f64().unwrap());
            assert!(min > 0.6 * mean, "branch {i}: {name} min {min}, mean {mean}");
            assert!(max < 1.4 * mean, "branch {i}: {name} max {max}, mean {mean}");
            for at in ["min_at", "max_at"] {
                let at = r[at].as_f64().unwrap();
                assert!(at >= from && at <= to, "branch {i}: {name} extreme at {at}, outside {from}-{to}");
            }
        }
    }
    assert!(measured >= 12 && too_short >= 1, "{measured} branches measured, {too_short} too short");
    // The text says the part and the places.
    let out = vena(&["centerline", "sample"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("over ") && text.contains(" at ") && text.contains("radii: none (too short"), "{text}");
}

/// Issue 34, item 3: every number says its unit: mm for the sample (made in millimetres) and a
/// volume's surfaces, "model units" (null in JSON) for a mesh file, which never says, unless
/// `--units mm` says so.
#[test]
fn numbers_carry_their_units() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let text = |args: &[&str]| {
        let out = vena(args);
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let json = |args: &[&str]| serde_json::from_str::<serde_json::Value>(&text(args)).unwrap();
    // vena info: the unit once, then on each length, area and volume.
    let info = text(&["info", s(&vtp)]);
    assert!(info.contains("units        model units: the file does not say"), "{info}");
    assert!(info.contains("model units²") && info.contains(") model units"), "{info}");
    assert_eq!(json(&["info", "--json", s(&vtp)])[0]["units"], serde_json::Value::Null);
    assert_eq!(json(&["info", "--json", "--units", "mm", s(&vtp)])[0]["units"], "mm");
    let sample = text(&["info", "sample"]);
    assert!(sample.contains("units        mm") && sample.contains(" mm²") && sample.contains(" mm³"), "{sample}");
    let bad = vena(&["info", "--units", "inch", s(&vtp)]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("mm or unknown"));
    // vena measure.
    let (from, to) = ("37.5,28.7,29.8", "31.5,31.7,41.0");
    let m = text(&["measure", s(&vtp), "--from", from, "--to", to]);
    assert!(m.contains("straight ") && m.matches(" model units").count() >= 3, "{m}");
    let m = text(&["measure", s(&vtp), "--units", "mm", "--from", from, "--to", to]);
    assert!(m.contains(" mm, along the surface ") && !m.contains("model units"), "{m}");
    assert_eq!(json(&["measure", s(&vtp), "--from", from, "--to", to, "--json"])["units"], serde_json::Value::Null);
    // vena centerline.
    assert_eq!(json(&["centerline", "sample", "--json"])["units"], "mm");
    let c = text(&["centerline", s(&vtp)]);
    assert!(c.contains("lengths in model units (the file does not say") && c.contains(" model units (min "), "{c}");
    // The legend's title (vena render prints it too).
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("c.png");
    for (file, unit) in [("sample", "mean curvature (1/mm)"), (s(&vtp), "mean curvature (1/model unit)")] {
        let out = text(&["render", file, "-o", s(&png), "--size", "160x120", "--colour-by", "curvature-mean"]);
        assert!(out.contains(&format!("coloured by {unit}")), "{out}");
    }
    let out = text(&["render", "sample", "-o", s(&png), "--size", "160x120", "--colour-by", "curvature-gaussian"]);
    assert!(out.contains("coloured by Gaussian curvature (1/mm²)"), "{out}");
}

/// Issue 28, item 3: the morphometry of a batch as two tables, one row per branch and one per
/// bifurcation, each with the file and its units; numbers as the JSON gives them.
#[test]
fn centreline_tables_of_a_batch() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("study.csv");
    let out = vena(&["centerline", "sample", s(&vtp), "--csv", s(&csv)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let read = |p: &Path| {
        let text = std::fs::read_to_string(p).unwrap();
        text.lines().map(|l| l.split(',').map(str::to_owned).collect::<Vec<_>>()).collect::<Vec<_>>()
    };
    let rows = read(&csv);
    let column = |name: &str| rows[0].iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"));
    let json: serde_json::Value = serde_json::from_slice(&vena(&["centerline", "sample", "--json"]).stdout).unwrap();
    let branches = json["branches"].as_array().unwrap();
    let sample: Vec<&Vec<String>> = rows[1..].iter().filter(|r| r[column("file")] == "sample").collect();
    let artery: Vec<&Vec<String>> = rows[1..].iter().filter(|r| r[column("file")] == s(&vtp)).collect();
    assert_eq!((sample.len(), artery.len()), (branches.len(), 3), "a row per branch of each file");
    assert!(
        sample.iter().all(|r| r[column("units")] == "mm") && artery.iter().all(|r| r[column("units")] == "model units")
    );
    for (r, b) in sample.iter().zip(branches) {
        let number = |name: &str| r[column(name)].parse::<f64>().ok();
        assert!((number("length").unwrap() - b["length"].as_f64().unwrap()).abs() < 1e-4);
        match b["inscribed_radius"]["min"].as_f64() {
            Some(min) => assert!((number("inscribed_min").unwrap() - min).abs() < 1e-4),
            // A branch too short for statistics has empty cells, not a number.
            None => assert!(r[column("inscribed_min")].is_empty() && r[column("over_from")].is_empty()),
        }
    }
    let forks = read(&dir.path().join("study-bifurcations.csv"));
    assert_eq!(forks.len(), 1 + json["bifurcations"].as_array().unwrap().len() + 1, "a row per bifurcation");
    // -o and --json are for one model; vena branches writes the same tables.
    let two = vena(&["centerline", "sample", s(&vtp), "--json"]);
    assert!(!two.status.success() && String::from_utf8_lossy(&two.stderr).contains("--csv"));
    let split = dir.path().join("split.vtp");
    let one = dir.path().join("one.csv");
    let out = vena(&["branches", s(&vtp), "-o", s(&split), "--csv", s(&one)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(read(&one).len(), 4);
    // A table that cannot be written is an error that names it, not a silent success.
    let nowhere = dir.path().join("no such folder").join("t.csv");
    let out = vena(&["centerline", s(&vtp), "--csv", s(&nowhere)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("t.csv: cannot write"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn branches_split_the_surface_into_groups() {
    let obj = corpus("vascular/aneurisk_C0015_ica_vampy.obj");
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("split.obj");
    let out = vena(&["branches", s(&obj), "-o", s(&out_path)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mesh = vena_mesh_groups(&out_path);
    assert_eq!(mesh, ["branch 0", "branch 1", "branch 2"]);
    let vtp_path = dir.path().join("split.vtp");
    let out = vena(&["branches", s(&obj), "-o", s(&vtp_path)]);
    assert!(out.status.success());
    let out = vena(&["info", "--json", s(&vtp_path)]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json[0]["triangles"], 7485);
}

/// The group names of an OBJ file, read the way a user's tool would: its `g` lines.
fn vena_mesh_groups(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path).unwrap().lines().filter_map(|l| l.strip_prefix("g ")).map(str::to_owned).collect()
}

#[test]
fn convert_writes_computed_fields_as_point_data() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("fields.vtp");
    let out = vena(&["convert", s(&vtp), s(&out_path), "--fields", "curvature-mean,curvature-gaussian,radius,branch"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&out_path).unwrap();
    for name in ["Normals", "Mean_Curvature", "Gauss_Curvature", "Radius", "BranchId"] {
        assert!(text.contains(&format!(r#"Name="{name}""#)), "{name} missing");
    }
    // Our own reader reads the file back.
    let out = vena(&["info", "--json", s(&out_path)]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json[0]["triangles"], 7485);
    // Fields only go to .vtp.
    let out = vena(&["convert", s(&vtp), s(&dir.path().join("f.ply")), "--fields", "radius"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("point data of a .vtp file"));
}

#[test]
fn render_colours_by_the_vessel_radius() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("radius.png");
    let out = vena(&["render", s(&vtp), "-o", s(&png), "--size", "400x300", "--color-by", "radius"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("coloured by radius (distance to the centreline) (model units) (viridis"), "{said}");
    let plain = dir.path().join("plain.png");
    assert!(vena(&["render", s(&vtp), "-o", s(&plain), "--size", "400x300"]).status.success());
    let (a, b) = (image::open(&png).unwrap().to_rgb8(), image::open(&plain).unwrap().to_rgb8());
    // The red vessel turns viridis: some pixels green or purple, where it was red.
    let greenish_of = |img: &image::RgbImage| img.pixels().filter(|p| u16::from(p[1]) > u16::from(p[0]) + 30).count();
    let greenish = greenish_of(&a);
    assert!(greenish > 1000 && greenish_of(&b) < 50, "{greenish}");
    // Unknown names list the known ones.
    let out = vena(&["render", s(&vtp), "-o", s(&png), "--color-by", "pressure"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("curvature-mean, curvature-gaussian, radius, branch"));
    let out = vena(&["render", s(&vtp), "-o", s(&png), "--color-by", "radius", "--colormap", "rainbow"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("viridis, cividis"));
}

#[test]
fn info_lists_and_render_colours_by_the_files_arrays() {
    let vtp = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/mesh/tests/fixtures/sphere_arrays_binary.vtp");
    let out = vena(&["info", "--json", s(&vtp)]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let arrays = json[0]["point_data"].as_array().unwrap();
    let names: Vec<&str> = arrays.iter().map(|a| a["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["Pressure", "Velocity", "Label"]);
    assert_eq!(arrays[1]["components"], 3);
    assert_eq!(arrays[0]["range"], serde_json::json!([-20.0, 20.0]));
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("v.png");
    // Velocity's y component is -y: blue (negative) at the top, red at the bottom.
    let out =
        vena(&["render", s(&vtp), "-o", s(&png), "--size", "200x200", "--color-by", "Velocity:y", "--shading", "3"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("coloured by Velocity [1] (coolwarm"));
    let img = image::open(&png).unwrap().to_rgb8();
    let (top, bottom) = (img.get_pixel(100, 60), img.get_pixel(100, 140));
    assert!(top[2] > top[0] + 40, "top {top:?} is not blue");
    assert!(bottom[0] > bottom[2] + 40, "bottom {bottom:?} is not red");
    let out = vena(&["render", s(&vtp), "-o", s(&png), "--color-by", "Speed"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("use one of Pressure, Velocity, Label, curvature-mean"));
}

#[test]
fn render_colours_hides_and_cuts_groups() {
    let dir = tempfile::tempdir().unwrap();
    let png = |name: &str| dir.path().join(name);
    let render = |out: &Path, extra: &[&str]| {
        let mut args = vec!["render", "sample", "-o", s(out), "--size", "320x240"];
        args.extend_from_slice(extra);
        let o = vena(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(out).unwrap().to_rgb8()
    };
    let plain = render(&png("plain.png"), &[]);
    let grouped = render(&png("grouped.png"), &["--color-by", "group"]);
    // Red vessels turn many colours: count the pixels whose blue or green beats red.
    let not_red = |img: &image::RgbImage| img.pixels().filter(|p| p[1].max(p[2]) > p[0].saturating_add(30)).count();
    // The key of names in the top left corner: white text there, none in the plain picture.
    let white = |img: &image::RgbImage| {
        (0..120).flat_map(|y| (0..120).map(move |x| (x, y))).filter(|&(x, y)| img.get_pixel(x, y)[1] > 200).count()
    };
    assert!(white(&grouped) > 30 && white(&plain) == 0, "{} white pixels of the key", white(&grouped));
    let away = |img: &image::RgbImage| {
        img.pixels().skip(240 * 320 / 2).filter(|p| p[1].max(p[2]) > p[0].saturating_add(30)).count()
    };
    assert!(away(&grouped) > 1000 && away(&plain) < 100, "{} of the vessel pixels", away(&grouped));
    let hidden = render(&png("hidden.png"), &["--hide-group", "superior vena cava"]);
    let changed = plain.pixels().zip(hidden.pixels()).filter(|(a, b)| a != b).count();
    assert!(changed > 500, "hiding the superior vena cava changed {changed} pixels");
    let blue = render(&png("blue.png"), &["--group-color", "superior vena cava=#0050ff"]);
    assert!(not_red(&blue) > 300 && not_red(&blue) < not_red(&grouped));
    let cut = render(&png("cut.png"), &["--clip", "0,0,0,0,0,-1"]);
    assert!(cut != plain, "the cut changes the picture");
    // Transparent, all or one vessel; bad opacities say what an opacity is.
    let glass = render(&png("glass.png"), &["--opacity", "0.4"]);
    let one = render(&png("one.png"), &["--opacity", "superior vena cava=0.2"]);
    assert!(glass != plain && one != plain && one != glass);
    let out = vena(&["render", "sample", "-o", s(&png("x.png")), "--opacity", "2"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("from 0 (invisible) to 1 (opaque)"));
    // Unknown groups list the known ones; a bad plane says what a plane is.
    let out = vena(&["render", "sample", "-o", s(&png("x.png")), "--hide-group", "aorta"]);
    assert!(!out.status.success());
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("no group is called 'aorta'") && said.contains("superior vena cava"), "{said}");
    let out = vena(&["render", "sample", "-o", s(&png("x.png")), "--clip", "0,0,1"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("six numbers"));
}

#[test]
fn render_takes_groups_from_the_branches_or_the_connected_parts() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let dir = tempfile::tempdir().unwrap();
    let png = |name: &str| dir.path().join(name);
    let render = |out: &Path, extra: &[&str]| {
        let mut args = vec!["render", s(&vtp), "-o", s(out), "--size", "320x240", "--no-legend"];
        args.extend_from_slice(extra);
        let o = vena(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(out).unwrap().to_rgb8()
    };
    let hues = |img: &image::RgbImage| {
        let lit = img.pixels().filter(|p| p[0].max(p[1]).max(p[2]) > 80);
        lit.map(|p| (p[0] / 64, p[1] / 64, p[2] / 64)).collect::<std::collections::BTreeSet<_>>().len()
    };
    let plain = render(&png("plain.png"), &["--color-by", "group"]);
    let branches = render(&png("branches.png"), &["--groups", "branches", "--color-by", "group"]);
    assert!(
        hues(&branches) > hues(&plain) + 1,
        "{} coarse colours by branch, {} by the file's one group",
        hues(&branches),
        hues(&plain)
    );
    let hidden = render(&png("hidden.png"), &["--groups", "branches", "--hide-group", "branch 1"]);
    let changed = plain.pixels().zip(hidden.pixels()).filter(|(a, b)| a != b).count();
    assert!(changed > 500, "hiding branch 1 changed {changed} pixels");
    let parts = render(&png("parts.png"), &["--groups", "parts", "--color-by", "group"]);
    assert!(parts == plain, "the aneurysm is one connected part, as the file's one group");
    let out = vena(&["render", s(&vtp), "-o", s(&png("x.png")), "--groups", "parts", "--hide-group", "branch 0"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && said.contains("use one of part 1"), "{said}");
}

#[test]
fn render_draws_a_legend_unless_told_not_to() {
    let vtp = corpus("vascular/aneurisk_C0015_ica_vampy.vtp");
    let dir = tempfile::tempdir().unwrap();
    let (with, without) = (dir.path().join("with.png"), dir.path().join("without.png"));
    for (png, extra) in [(&with, None), (&without, Some("--no-legend"))] {
        let mut args = vec!["render", s(&vtp), "-o", s(png), "--size", "640x480", "--color-by", "curvature-mean"];
        args.extend(extra);
        let out = vena(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let (a, b) = (image::open(&with).unwrap().to_rgb8(), image::open(&without).unwrap().to_rgb8());
    // The legend's corner: the colour bar's ends (blue and red of coolwarm, for signed curvature)
    // and white text, none of which the background there has.
    let corner = |img: &image::RgbImage, f: &dyn Fn(&image::Rgb<u8>) -> bool| {
        (0..60).flat_map(|y| (0..200).map(move |x| (x, y))).filter(|&(x, y)| f(img.get_pixel(x, y))).count()
    };
    let blue = |p: &image::Rgb<u8>| p[2] > p[0].saturating_add(60);
    let white = |p: &image::Rgb<u8>| p[0] > 200 && p[1] > 200 && p[2] > 200;
    assert!(corner(&a, &blue) > 100 && corner(&b, &blue) == 0, "colour bar: {} blue pixels", corner(&a, &blue));
    assert!(corner(&a, &white) > 20 && corner(&b, &white) == 0, "text: {} white pixels", corner(&a, &white));
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed < 640 * 480 / 10, "only the legend's corner differs: {changed} pixels");
}

#[test]
fn info_lists_and_render_colours_by_cell_data() {
    let vtp = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/mesh/tests/fixtures/quads_cell_data_binary.vtp");
    let out = vena(&["info", "--json", s(&vtp)]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cells = json[0]["cell_data"].as_array().unwrap();
    let names: Vec<&str> = cells.iter().map(|a| a["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["QuadId", "CentreX"]);
    assert_eq!(cells[0]["association"], "cell");
    assert_eq!(cells[0]["range"], serde_json::json!([0.0, 5.0]));
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("q.png");
    // Six quad ids are labels: the categorical map, six colours.
    let out = vena(&["render", s(&vtp), "-o", s(&png), "--size", "240x240", "--color-by", "QuadId", "--no-legend"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("coloured by QuadId (cell data) (categorical"));
    let img = image::open(&png).unwrap().to_rgb8();
    let mut colours: Vec<[u8; 3]> =
        img.pixels().filter(|p| p[0].max(p[1]).max(p[2]) > 90).map(|p| p.0.map(|c| c / 32)).collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() >= 5, "{} coarse colours for six quads", colours.len());
    let out = vena(&["render", s(&vtp), "-o", s(&png), "--color-by", "CentreX"]);
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("coloured by CentreX (cell data) (coolwarm"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn a_segmentation_volume_opens_as_one_surface_per_label_everywhere_a_mesh_goes() {
    let nii = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/volume/tests/fixtures/nibabel_sform.nii");
    let out = vena(&["info", s(&nii)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let said = String::from_utf8_lossy(&out.stdout);
    for part in [
        "NIfTI label map, 12 × 10 × 8 voxels of 0.8000 × 1.1000 × 1.7000 mm",
        "LPS",
        "label 1: 76 voxels",
        "label 2: 36 voxels",
        "read as a label map: 2 distinct whole values",
        "closed",
    ] {
        assert!(said.contains(part), "'{part}' in {said}");
    }
    // --grey reads the same file as an image: one surface at the level.
    let out = vena(&["info", s(&nii), "--grey"]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && said.contains("NIfTI image") && said.contains("read as a grey-level image, as asked"),
        "{said}"
    );
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("two.obj");
    let out = vena(&["convert", s(&nii), s(&obj), "--label", "2", "--smooth", "10"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(vena_mesh_groups(&obj), vec!["label 2".to_owned()]);
    let png = dir.path().join("labels.png");
    let out =
        vena(&["render", s(&nii), "-o", s(&png), "--size", "200x200", "--color-by", "group", "--decimate", "0.5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = vena(&["info", s(&nii), "--label", "9"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && said.contains("no voxel has label 9: the labels are 1, 2"), "{said}");
    // Values that would poison the surface are refused where they are given.
    for (args, says) in [
        (vec!["--level", "nan"], "is not a level"),
        (vec!["--level", "1e40"], "is not a level"),
        (vec!["--smooth", "1000000"], "1000000"),
    ] {
        let stl = dir.path().join("poisoned.stl");
        let mut all = vec!["convert", s(&nii), s(&stl)];
        all.extend(args.iter().copied());
        let out = vena(&all);
        let said = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {said}");
        assert!(said.contains(says), "{args:?}: {said}");
        assert!(!stl.exists(), "{args:?} wrote a file");
    }
}

/// A closed sphere as OBJ text, its faces wound outward, or inward where `inward(face)` says so
/// (corners 1 and 2 swapped: what turning it outward undoes exactly).
fn sphere_obj(inward: impl Fn(usize) -> bool) -> String {
    let (rings, segments) = (12, 24);
    let mut text = String::new();
    text.push_str("v 0 0 1\n");
    for r in 1..rings {
        let theta = std::f64::consts::PI * f64::from(r) / f64::from(rings);
        for k in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * f64::from(k) / f64::from(segments);
            text.push_str(&format!("v {} {} {}\n", theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()));
        }
    }
    text.push_str("v 0 0 -1\n");
    let ring = |r: u32, k: u32| 2 + (r - 1) * segments + k % segments;
    let south = 2 + (rings - 1) * segments;
    let mut faces = Vec::new();
    for k in 0..segments {
        faces.push([1, ring(1, k), ring(1, k + 1)]);
        faces.push([south, ring(rings - 1, k + 1), ring(rings - 1, k)]);
        for r in 1..rings - 1 {
            faces.push([ring(r, k), ring(r + 1, k), ring(r + 1, k + 1)]);
            faces.push([ring(r, k), ring(r + 1, k + 1), ring(r, k + 1)]);
        }
    }
    for (i, [a, b, c]) in faces.into_iter().enumerate() {
        let (b, c) = if inward(i) { (c, b) } else { (b, c) };
        text.push_str(&format!("f {a} {b} {c}\n"));
    }
    text
}

#[test]
fn render_draws_a_file_wound_inward_or_inconsistently_as_the_outward_one() {
    let dir = tempfile::tempdir().unwrap();
    let picture = |name: &str, inward: &dyn Fn(usize) -> bool| {
        let obj = dir.path().join(format!("{name}.obj"));
        std::fs::write(&obj, sphere_obj(inward)).unwrap();
        let png = dir.path().join(format!("{name}.png"));
        let run = vena(&["render", s(&obj), "-o", s(&png), "--size", "160x120", "--view", "iso"]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        image::open(&png).unwrap().to_rgb8()
    };
    let outward = picture("outward", &|_| false);
    let lit = outward.pixels().filter(|p| p[0] > 60).count();
    assert!(lit > 3000, "the sphere fills part of the picture: {lit} lit pixels");
    // Turned outward while it is uploaded: the triangles that flip reach the picture.
    assert!(picture("inward", &|_| true) == outward, "a sphere wound inward is drawn as the outward one");
    assert!(
        picture("mixed", &|i| i % 7 == 3) == outward,
        "a sphere with some faces wound against the rest is drawn as the outward one"
    );
}

/// A headless command on a machine without a desktop session prints nothing of Wayland's: Mesa's
/// device-select layer used to make libwayland print "XDG_RUNTIME_DIR is invalid" twice.
#[test]
fn headless_commands_say_nothing_of_a_missing_desktop_session() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sample.png");
    let run = Command::new(env!("CARGO_BIN_EXE_vena"))
        .args(["render", "--size", "64x48", "-o", s(&out)])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line, the picture written: {err}");
}

/// A segment name from a file cannot act on the terminal: `vena info` escapes it.
#[test]
fn info_escapes_names_from_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let seg = dir.path().join("hostile.seg.nrrd");
    let mut bytes = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\
        Segment0_Name:=vein\x1b]0;owned\x07\x1b[2J\nSegment0_LabelValue:=1\n\n"
        .to_vec();
    bytes.extend_from_slice(&[1, 1, 1, 1, 1, 1, 1, 1]);
    std::fs::write(&seg, bytes).unwrap();
    let out = vena(&["info", s(&seg)]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("vein\\u{1b}]0;owned"), "{said}");
    assert!(!said.chars().any(|c| c.is_control() && c != '\n'), "{said:?}");
}

/// A model clipped away entirely gives a picture of the background only, and says so.
#[test]
fn a_picture_of_nothing_is_said_to_be_one() {
    let sphere = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/mesh/tests/fixtures/sphere_binary.stl");
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("x.png");
    for (clip, warned) in [("0,0,1000,0,0,1", true), ("0,0,0,0,0,1", false)] {
        let out = vena(&["render", s(&sphere), "-o", s(&png), "--size", "64x64", "--clip", clip]);
        let said = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{said}");
        assert_eq!(
            said.contains("the picture shows none of the model: the clipping plane keeps none"),
            warned,
            "{clip}: {said}"
        );
    }
}

/// 37.12: a model scaled by 1e-6 keeps its digits in `vena info` (every number printed 0.0000).
#[test]
fn info_of_a_tiny_model_keeps_its_digits() {
    let obj = std::fs::read_to_string(corpus("vascular/aneurisk_C0015_ica_vampy.obj")).unwrap();
    let tiny: Vec<String> = obj
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(xyz) => {
                let v: Vec<f64> = xyz.split_whitespace().map(|x| x.parse::<f64>().unwrap() * 1e-6).collect();
                format!("v {:e} {:e} {:e}", v[0], v[1], v[2])
            }
            None => l.to_owned(),
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tiny.obj");
    std::fs::write(&path, tiny.join("\n")).unwrap();
    let out = vena(&["info", s(&path)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let line = |key: &str| text.lines().find(|l| l.trim_start().starts_with(key)).unwrap().to_owned();
    // The radius is 9.921e-6 and the area 1.97484e-10, as for the model in mm scaled.
    assert!(line("size").contains("(bounding sphere radius 0.0000099"), "{text}");
    assert!(line("area").contains("0.000000000197"), "{text}");
}

/// An open tube along z of diameter 4, narrowed to 2 at z = 20 (a 50 % diameter stenosis), as OBJ.
fn stenosed_tube(dir: &Path) -> PathBuf {
    let r = |z: f32| 2.0 - (-((z - 20.0) / 2.0).powi(2)).exp();
    let (rings, around) = (200u32, 48u32);
    let mut text = String::new();
    for i in 0..=rings {
        let z = 40.0 * i as f32 / rings as f32;
        for j in 0..around {
            let a = std::f32::consts::TAU * j as f32 / around as f32;
            text += &format!("v {} {} {}\n", r(z) * a.cos(), r(z) * a.sin(), z);
        }
    }
    for i in 0..rings {
        for j in 0..around {
            let (a, b) = (i * around + j + 1, i * around + (j + 1) % around + 1);
            text += &format!("f {a} {b} {}\nf {a} {} {}\n", b + around, b + around, a + around);
        }
    }
    let path = dir.join("stenosis.obj");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn sections_along_a_stenosed_tube_give_its_degree() {
    let dir = tempfile::tempdir().unwrap();
    let tube = stenosed_tube(dir.path());
    let out = vena(&["sections", s(&tube), "--json", "--units", "mm"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["units"], "mm");
    let branches = json["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 1, "{json}");
    let b = &branches[0];
    let sections = b["sections"].as_array().unwrap();
    assert!(sections.len() > 80);
    // The numbers of each section, not its loop (the .vtp has that).
    assert!(sections[0]["area"].as_f64().unwrap() > 12.0 && sections[0].get("points").is_none(), "{}", sections[0]);
    let st = &b["stenosis"];
    assert!((st["at"].as_f64().unwrap() - 20.0).abs() < 0.5, "{st}");
    for reference in ["distal", "both_sides"] {
        let r = &st[reference];
        let (d, a) = (r["diameter_reduction_percent"].as_f64().unwrap(), r["area_reduction_percent"].as_f64().unwrap());
        assert!((d - 50.0).abs() < 3.0 && (a - 75.0).abs() < 3.0, "{reference}: {r}");
    }
    // The text says it; the table has a row per section with the units in its header.
    let text = String::from_utf8(vena(&["sections", s(&tube), "--units", "mm"]).stdout).unwrap();
    assert!(text.contains("% diameter") && text.contains("mm across"), "{text}");
    let csv = dir.path().join("sections.csv");
    assert!(vena(&["sections", s(&tube), "--units", "mm", "-o", s(&csv)]).status.success());
    let table = std::fs::read_to_string(&csv).unwrap();
    let header = table.lines().next().unwrap();
    assert!(header.contains("area (mm²)") && header.contains("equivalent_diameter (mm)"), "{header}");
    assert_eq!(table.lines().count(), 1 + b["sections"].as_array().unwrap().len());
    let vtp = dir.path().join("sections.vtp");
    assert!(vena(&["sections", s(&tube), "-o", s(&vtp)]).status.success());
    let xml = std::fs::read_to_string(&vtp).unwrap();
    assert!(xml.contains("Name=\"Area\"") && xml.contains("NumberOfLines=\""), "{}", &xml[..xml.len().min(600)]);
    let bad = vena(&["sections", s(&tube), "-o", "x.txt"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// Issue 27 (1): a DICOM folder is listed, read and drawn like any other volume.
#[test]
fn a_dicom_folder_lists_its_series_and_opens_the_one_chosen() {
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dicom/study");
    let out = vena(&["info", s(&study), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reports: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = &reports[0]["dicom"];
    assert_eq!(d["skipped_files"], 1);
    let series = d["series"].as_array().unwrap();
    assert_eq!(series.len(), 2);
    assert_eq!((series[0]["number"].as_i64(), series[0]["read"].as_bool()), (Some(3), Some(true)));
    assert_eq!(series[0]["size"], serde_json::json!([12, 10, 8]));
    assert!((series[0]["spacing_mm"][2].as_f64().unwrap() - 1.25).abs() < 1e-5);
    assert_eq!((series[1]["modality"].as_str(), series[1]["read"].as_bool()), (Some("MR"), Some(false)));
    assert!(reports[0]["format"].as_str().unwrap().contains("DICOM series 3 (CTA tilted)"));
    // --series picks the other; the text says which was read.
    let out = vena(&["info", s(&study), "--series", "5"]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && said.contains("DICOM series 5 (MR axial)"), "{said}");
    assert!(said.contains("* series   5"), "{said}");
    let out = vena(&["info", s(&study), "--series", "8"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{said}");
    assert!(said.contains("--series 8: no such series"), "{said}");
    // Rendered and converted as a volume's surface.
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("ct.png");
    let out = vena(&["render", s(&study), "-o", s(&png), "--size", "160x120"]);
    assert!(out.status.success() && png.is_file(), "{}", String::from_utf8_lossy(&out.stderr));
    let vtp = dir.path().join("ct.vtp");
    let out = vena(&["convert", s(&study), s(&vtp), "--series", "3"]);
    assert!(out.status.success() && vtp.is_file(), "{}", String::from_utf8_lossy(&out.stderr));
    // Issue 27 (4): the side of the level is said, and --inside turns it.
    let out = vena(&["info", s(&study)]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("at or above 72.5 (the side that does not touch the image's border"), "{said}");
    let out = vena(&["info", s(&study), "--inside", "below"]);
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("below 72.5 (as asked; --inside above for the other)"), "{said}");
    let out = vena(&["info", s(&study), "--inside", "sideways"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("'sideways' is not a side: above or below"));
    // Issue 27 (2): a slice picture, windowed; the tilted series' slice is grey inside, black
    // around.
    let png = dir.path().join("axial.png");
    let out =
        vena(&["render", s(&study), "--slice", "axial", "--window", "2000,-1000", "-o", s(&png), "--size", "200x150"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && said.contains("axial slice at S"), "{said}");
    let picture = image::open(&png).unwrap().to_rgba8();
    assert_eq!(picture.dimensions(), (200, 150));
    let centre = picture.get_pixel(100, 75);
    assert!(centre[0] > 40 && centre[0] == centre[1], "grey in the middle: {centre:?}");
    assert_eq!(picture.get_pixel(0, 0)[0], 0, "black outside the volume");
    for (args, says) in [
        (vec!["--slice", "oblique"], "is not a plane"),
        (vec!["--slice", "axial", "--window", "0,40"], "is not a window"),
    ] {
        let mut all = vec!["render", s(&study), "-o", s(&png)];
        all.extend(args.iter().copied());
        let out = vena(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(says), "{args:?}");
    }
    let out = vena(&["render", "sample", "--slice", "axial", "-o", s(&png)]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--slice takes a volume"));
}

/// Issue 27 (3): one seed in a synthetic CTA (tests/data/volumes/synthetic_cta.nii.gz, a Y of
/// contrast over soft tissue with noise and a bone touching a branch) gives the one closed vessel,
/// both branches, none of the bone, and its centrelines.
#[test]
fn segment_grows_the_vessel_from_a_seed_into_a_surface_and_centrelines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cta = root.join("tests/data/volumes/synthetic_cta.nii.gz");
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("tests/data/dicom/expected.json")).unwrap()).unwrap();
    let truth = expected["synthetic_cta"]["truth_voxels"].as_f64().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (vtp, lines) = (dir.path().join("vessel.vtp"), dir.path().join("lines.vtp"));
    let out = vena(&["segment", s(&cta), "--seed", "0,0,10", "-o", s(&vtp), "--centerlines", s(&lines), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["centerlines"], 3, "a trunk and two branches: {r}");
    let range = [r["range"][0].as_f64().unwrap(), r["range"][1].as_f64().unwrap()];
    assert!(range[0] > 150.0 && range[1] < 500.0, "contrast, not tissue or bone: {range:?}");
    let info = vena(&["info", s(&vtp), "--json"]);
    let i: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(i[0]["components"], 1);
    assert_eq!(i[0]["closed"], true);
    let volume = i[0]["volume"].as_f64().unwrap();
    assert!((volume / truth - 1.0).abs() < 0.15, "{volume} mm³ against {truth} voxels of 1 mm³");
    // A stopper on the left branch cuts it off; a seed outside the volume is refused.
    let cut = dir.path().join("cut.vtp");
    let out = vena(&[
        "segment",
        s(&cta),
        "--seed",
        "0,0,10",
        "--stop",
        "-6,0,36",
        "--stop-radius",
        "4",
        "-o",
        s(&cut),
        "--json",
    ]);
    let stopped: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(stopped["voxels"].as_u64().unwrap() < r["voxels"].as_u64().unwrap() * 9 / 10, "{stopped}");
    let out = vena(&["segment", s(&cta), "--seed", "500,0,10", "-o", s(&cut)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside the volume"));
    let out = vena(&["segment", s(&cta), "--seed", "0,0,10", "-o", s(&dir.path().join("x.png"))]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("written as .vtp, .stl, .obj or .ply"));
}
