//! `vena pick`, `vena measure` and `vena case` as a user runs them.

use std::path::Path;
use std::process::{Command, Output};

fn vena(args: &[&str], library: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vena")).args(args).env("VENA_LIBRARY", library).output().expect("run vena")
}

fn ok(out: &Output) -> String {
    assert!(out.status.success(), "vena failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A sphere of radius 10 around (1, 2, 3), as OBJ.
fn sphere(dir: &Path) -> std::path::PathBuf {
    sphere_of(dir, "sphere.obj", 10.0)
}

fn sphere_of(dir: &Path, name: &str, radius: f32) -> std::path::PathBuf {
    let m = vena_mesh::samples::icosphere(5);
    let mut text = String::new();
    for p in &m.positions {
        let q = glam::Vec3::from(*p).normalize() * radius + glam::Vec3::new(1.0, 2.0, 3.0);
        text += &format!("v {} {} {}\n", q.x, q.y, q.z);
    }
    for t in &m.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_str(&ok(out)).unwrap()
}

fn point(v: &serde_json::Value) -> glam::Vec3 {
    let a: Vec<f32> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect();
    glam::Vec3::new(a[0], a[1], a[2])
}

#[test]
fn the_centre_pixel_of_a_sphere_is_its_front_pole() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sphere(tmp.path());
    let f = file.to_str().unwrap();
    let centre = glam::Vec3::new(1.0, 2.0, 3.0);
    for extra in [&[][..], &["--ortho"][..], &["--view", "left", "--azimuth", "30"][..]] {
        let mut args = vec!["pick", f, "--size", "641x481", "--pixel", "320,240", "--json"];
        args.extend_from_slice(extra);
        let hit = json(&vena(&args, tmp.path()));
        assert_eq!(hit["hit"], true, "{extra:?}");
        let p = point(&hit["point"]);
        assert!(((p - centre).length() - 10.0).abs() < 0.05, "{p}");
        // The front pole: its normal points back along the ray, at the camera.
        let n = point(&hit["normal"]);
        let towards_camera = (p - centre).normalize();
        assert!(n.dot(towards_camera) > 0.99, "{extra:?}: {n} vs {towards_camera}");
    }
    // A corner of the picture shows the background; a pixel outside it is refused.
    let miss = json(&vena(&["pick", f, "--size", "641x481", "--pixel", "2,2", "--json"], tmp.path()));
    assert_eq!(miss["hit"], false);
    let outside = vena(&["pick", f, "--size", "641x481", "--pixel", "900,2"], tmp.path());
    assert!(!outside.status.success() && String::from_utf8_lossy(&outside.stderr).contains("outside"));
}

/// A pixel picks what the picture shows there: through a clipped part and past what is hidden
/// or fully transparent.
#[test]
fn picking_sees_what_is_drawn_through_clipping_and_opacity() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sphere(tmp.path());
    let f = file.to_str().unwrap();
    let pick = |extra: &[&str]| {
        let mut args = vec!["pick", f, "--size", "641x481", "--pixel", "320,240", "--json"];
        args.extend_from_slice(extra);
        json(&vena(&args, tmp.path()))
    };
    // Everything clipped away, or the model invisible: the pixel shows the background.
    assert_eq!(pick(&["--clip", "0,0,1000,0,0,1"])["hit"], false);
    assert_eq!(pick(&["--opacity", "0"])["hit"], false);
    // The near half clipped (keep z < 3): the ray goes on to the inside of the far half.
    let far = pick(&["--clip", "1,2,3,0,0,-1"]);
    assert_eq!(far["hit"], true);
    let p = point(&far["point"]);
    assert!((p.z - (3.0 - 10.0)).abs() < 0.05, "{p}: the far pole, not the clipped near one");
    // Half transparent is still drawn, so still picked.
    let p = point(&pick(&["--opacity", "0.5"])["point"]);
    assert!((p.z - 13.0).abs() < 0.05, "{p}");
}

#[test]
fn measuring_a_sphere_pole_to_pole() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sphere(tmp.path());
    let f = file.to_str().unwrap();
    let m = json(&vena(&["measure", f, "--from", "1,12.5,3", "--to", "1,-9,3", "--json"], tmp.path()));
    let along = m["along_surface"].as_f64().unwrap();
    let straight = m["straight"].as_f64().unwrap();
    let pi_r = std::f64::consts::PI * 10.0;
    assert!((along - pi_r).abs() / pi_r < 0.01, "{along}");
    assert!((straight - 20.0).abs() < 0.05, "{straight}");
    let angle =
        json(&vena(&["measure", f, "--from", "11,2,3", "--to", "1,12,3", "--third", "1,2,13", "--json"], tmp.path()));
    assert!((angle["angle_degrees"].as_f64().unwrap() - 60.0).abs() < 0.5);
    // The least-area section through a point of a sphere is a great circle's neighbour: the
    // section through the point itself is at most the great circle.
    let d = json(&vena(&["measure", f, "--at", "11,2,3", "--json"], tmp.path()));
    assert!(d["diameter"].as_f64().unwrap() <= 20.01);
    // How far each point moved onto the surface is reported exactly: (1, 12.5, 3) is 0.5 off.
    let moved = m["snapped_by"][0].as_f64().unwrap();
    assert!((moved - 0.5).abs() < 0.01, "{moved}");
}

#[test]
fn a_point_absurdly_far_from_the_model_is_refused_not_measured() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sphere(tmp.path());
    let f = file.to_str().unwrap();
    for args in [
        vec!["measure", f, "--from", "0,0,0", "--to", "1e30,0,0"],
        vec!["measure", f, "--from", "1e20,0,5", "--to", "1,12,3"],
        vec!["measure", f, "--at", "0,-3e38,0"],
        vec!["measure", f, "--from", "11,2,3", "--to", "1,12,3", "--third", "1,2,1e9"],
    ] {
        let run = vena(&args, tmp.path());
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("from the model") && !err.contains("inf"), "{args:?}: {err}");
        assert!(run.stdout.is_empty(), "{args:?} printed a measurement");
    }
}

#[test]
fn a_case_from_the_command_line() {
    let tmp = tempfile::tempdir().unwrap();
    let lib = tmp.path().join("lib");
    let file = sphere(tmp.path());
    let f = file.to_str().unwrap();
    let id = ok(&vena(
        &["case", "add", f, "--name", "Sphere phantom", "--field", "patient=P-7", "--note", "made for a test"],
        &lib,
    ));
    let id = id.trim();
    ok(&vena(&["case", "note", id, "second reading"], &lib));
    let saved =
        ok(&vena(&["case", "landmark", id, "--at", "1,2,20", "--label", "top", "--comment", "north pole"], &lib));
    assert!(saved.contains("saved landmark top"), "{saved}");
    let shown = json(&vena(&["case", "show", id, "--json"], &lib));
    let top =
        shown["landmarks"][0]["position"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
    assert!((top[2] - 13.0).abs() < 0.05, "snapped onto the sphere: {top:?}");
    assert_eq!(shown["notes"].as_array().unwrap().len(), 2);
    let found = json(&vena(&["case", "list", "--search", "north", "--json"], &lib));
    assert_eq!(found.as_array().unwrap().len(), 1);
    let out = tmp.path().join("out");
    ok(&vena(&["case", "export", id, out.to_str().unwrap()], &lib));
    let id2 = ok(&vena(&["case", "import", out.to_str().unwrap()], &lib));
    ok(&vena(&["case", "markups", id2.trim(), out.join("landmarks.mrk.json").to_str().unwrap()], &lib));
    let again = json(&vena(&["case", "show", id2.trim(), "--json"], &lib));
    assert_eq!(again["landmarks"].as_array().unwrap().len(), 2);
    assert!(ok(&vena(&["case", "check"], &lib)).contains("sound"));
    ok(&vena(&["case", "remove", id], &lib));
    let missing = vena(&["case", "show", id], &lib);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no case"));
}

/// Names, notes and labels come from anywhere (an imported case.json): `case list` and `case show`
/// write their control characters escaped, so they cannot retitle the terminal or fake lines.
#[test]
fn case_text_is_printed_with_control_characters_escaped() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sphere(tmp.path());
    let f = file.to_str().unwrap();
    let hostile = "A\x1b]0;owned\x07\x1b[2J\n     2  fake line";
    let id = ok(&vena(&["case", "add", f, "--name", hostile, "--note", hostile], tmp.path())).trim().to_owned();
    ok(&vena(&["case", "landmark", &id, "--at", "1,12,3", "--label", hostile], tmp.path()));
    for args in [vec!["case", "list"], vec!["case", "show", &id]] {
        let out = ok(&vena(&args, tmp.path()));
        assert!(!out.contains('\x1b') && !out.contains('\x07'), "{args:?}: {out:?}");
        assert!(out.contains("A\\u{1b}]0;owned\\u{7}"), "{args:?}: {out}");
        assert!(!out.lines().any(|l| l.starts_with("     2  fake line")), "{args:?}: {out}");
    }
    // JSON keeps the text exact for scripts.
    let json = json(&vena(&["case", "show", &id, "--json"], tmp.path()));
    assert_eq!(json["name"], hostile);
}

/// Two concentric spheres 1 apart: the inner one's vertices are 1 inside the outer one, the
/// outer's 1 outside the inner, and -o writes the distances as VTK's `Distance` point data.
#[test]
fn compare_measures_to_the_other_surface_with_its_side() {
    let tmp = tempfile::tempdir().unwrap();
    let (inner, outer) = (sphere_of(tmp.path(), "inner.obj", 10.0), sphere_of(tmp.path(), "outer.obj", 11.0));
    let out = tmp.path().join("inner_with_distance.vtp");
    let args = [
        "compare",
        inner.to_str().unwrap(),
        outer.to_str().unwrap(),
        "--signed",
        "--json",
        "-o",
        out.to_str().unwrap(),
    ];
    let said = json(&vena(&args, tmp.path()));
    let (ab, ba) = (&said["a_to_b"], &said["b_to_a"]);
    assert_eq!(ab["count"], 10242);
    for (stats, side) in [(ab, -1.0), (ba, 1.0)] {
        for key in ["mean", "area_weighted_mean", "rms", "median", "p95", "max"] {
            let d = stats[key].as_f64().unwrap();
            // The facets of a 10,242-vertex sphere of radius 11 sag by under 0.01 between vertices.
            assert!((d - 1.0).abs() < 0.01, "{key}: {d}");
        }
        let signed = &stats["signed"];
        assert!((signed["mean"].as_f64().unwrap() - side).abs() < 0.01, "{signed}");
        let (inside, outside) = (signed["inside"].as_u64().unwrap(), signed["outside"].as_u64().unwrap());
        assert_eq!(if side < 0.0 { (inside, outside) } else { (outside, inside) }, (10242, 0));
    }
    assert!((said["hausdorff"].as_f64().unwrap() - 1.0).abs() < 0.01);
    assert!(said["alignment"].is_null() && said["units"].is_null());
    let written = vena_mesh::load(&out).unwrap();
    let d = written.point_data.iter().find(|a| a.name == "Distance").expect("a Distance array");
    assert_eq!(d.values.len(), 10242);
    assert!(d.values.iter().all(|&v| (v + 1.0).abs() < 0.01));
    // Text names the direction and the unit it does not know.
    let text = ok(&vena(&["compare", inner.to_str().unwrap(), outer.to_str().unwrap()], tmp.path()));
    assert!(
        text.contains("inner.obj → ") && text.contains("model units") && text.contains("Hausdorff distance 1.0"),
        "{text}"
    );
    // Unsigned, there is no signed part; bad requests are refused before any work.
    let plain = json(&vena(&["compare", inner.to_str().unwrap(), outer.to_str().unwrap(), "--json"], tmp.path()));
    assert!(plain["a_to_b"]["signed"].is_null());
    let nowhere = tmp.path().join("no such folder").join("x.vtp");
    for (bad, why) in [
        (vec!["-o", nowhere.to_str().unwrap()], "x.vtp: cannot write"),
        (vec!["-o", "x.stl"], "point data of a .vtp"),
        (vec!["--scale"], "--scale goes with --align icp"),
    ] {
        let mut a = vec!["compare", inner.to_str().unwrap(), outer.to_str().unwrap()];
        a.extend(bad);
        let r = vena(&a, tmp.path());
        assert_eq!(r.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&r.stderr).contains(why), "{}", String::from_utf8_lossy(&r.stderr));
    }
}

/// The real artery turned by 8° and moved by a few mm is put back by --align icp: the matrix
/// is the move's inverse, and the distances after it are nothing.
#[test]
fn compare_aligns_a_moved_copy_of_the_real_artery() {
    let tmp = tempfile::tempdir().unwrap();
    let artery = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vascular/aneurisk_C0015_ica_vampy.vtp");
    let mut mesh = vena_mesh::load(&artery).unwrap();
    let truth = glam::DMat4::from_rotation_translation(
        glam::DQuat::from_axis_angle(glam::DVec3::new(0.3, 1.0, 0.2).normalize(), 8f64.to_radians()),
        glam::DVec3::new(2.0, -1.0, 3.0),
    );
    for p in &mut mesh.positions {
        *p = truth.transform_point3(glam::Vec3::from(*p).as_dvec3()).as_vec3().to_array();
    }
    let moved = tmp.path().join("moved.obj");
    vena_mesh::save(&mesh, &moved, vena_mesh::WriteFormat::Obj).unwrap();
    let args =
        ["compare", moved.to_str().unwrap(), artery.to_str().unwrap(), "--align", "icp", "--json", "--units", "mm"];
    let said = json(&vena(&args, tmp.path()));
    let a = &said["alignment"];
    let m: Vec<f64> = a["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()))
        .collect();
    let found = glam::DMat4::from_cols_slice(&m).transpose();
    let back = found * truth;
    assert!(back.abs_diff_eq(glam::DMat4::IDENTITY, 1e-3), "{a}");
    assert!((a["rotation_degrees"].as_f64().unwrap() - 8.0).abs() < 0.01 && a["converged"] == true, "{a}");
    assert!(a["rms_before"].as_f64().unwrap() > 2.0 && a["rms_after"].as_f64().unwrap() < 1e-3, "{a}");
    assert!(said["hausdorff"].as_f64().unwrap() < 1e-2, "{said}");
    assert_eq!(said["units"], "mm");
    let text = ok(&vena(&args[..5], tmp.path()));
    assert!(text.contains("aligned by iterative closest points (rigid): turned 8.0"), "{text}");
}
