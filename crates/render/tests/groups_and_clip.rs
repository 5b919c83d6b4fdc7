//! Per-group styles and the clipping plane on lavapipe: hiding a group removes exactly its pixels,
//! a group's own colour shows on its pixels only, a cut closed sphere shows its filled cut, and a
//! plane past the model cuts all of it away.

mod common;

use vena_mesh::{Group, Mesh};
use vena_render::{AntiAliasing, ClipPlane, GroupStyle, RenderOptions, ShadingMode, Srgb};

/// Two spheres side by side, one group each.
fn two_spheres() -> Mesh {
    let sphere = vena_mesh::samples::icosphere(3);
    let mut mesh = Mesh::default();
    for (k, dx) in [-1.4f32, 1.4].into_iter().enumerate() {
        let base = mesh.positions.len() as u32;
        let start = mesh.triangles.len() as u32;
        mesh.positions.extend(sphere.positions.iter().map(|p| [p[0] + dx, p[1], p[2]]));
        mesh.triangles.extend(sphere.triangles.iter().map(|t| t.map(|v| v + base)));
        mesh.groups.push(Group::new(format!("sphere {k}"), start..mesh.triangles.len() as u32));
    }
    mesh.normals = Some(vena_mesh::compute_normals(&mesh.positions, &mesh.triangles));
    mesh
}

fn options() -> RenderOptions {
    // No anti-aliasing: each pixel is one triangle's or the background's, so sets compare exactly.
    RenderOptions { aa: AntiAliasing::Off, ..common::options(240, ShadingMode::Ambient) }
}

fn front(mesh: &Mesh, options: &RenderOptions) -> image::RgbaImage {
    common::render_oriented(mesh, options, vena_camera::StandardView::Front.orientation(), false)
}

fn lit(p: &image::Rgba<u8>) -> bool {
    p[0] > 0 || p[1] > 0 || p[2] > 0
}

#[test]
fn hiding_a_group_removes_exactly_its_pixels() {
    let mesh = two_spheres();
    let all = front(&mesh, &options());
    let hidden = GroupStyle { visible: false, ..GroupStyle::default() };
    let shown = GroupStyle::default();
    let without_1 = front(&mesh, &RenderOptions { groups: vec![shown, hidden], ..options() });
    let only_1 = front(&mesh, &RenderOptions { groups: vec![hidden, shown], ..options() });
    let (mut removed, mut of_1) = (0, 0);
    for ((a, w), o) in all.pixels().zip(without_1.pixels()).zip(only_1.pixels()) {
        if lit(o) {
            of_1 += 1;
            assert!(!lit(w), "a pixel of the hidden group is still drawn");
            assert_eq!(a, o, "the group alone looks as it does beside the other");
        } else {
            assert_eq!(a, w, "a pixel that is not the hidden group's changed");
        }
        removed += usize::from(a != w);
    }
    assert!(of_1 > 2000, "the second sphere covers {of_1} pixels");
    assert_eq!(removed, of_1, "exactly the hidden group's pixels went");
}

#[test]
fn a_group_in_its_own_colour_changes_only_its_pixels() {
    let mesh = two_spheres();
    let plain = front(&mesh, &options());
    let blue = GroupStyle { colour: Some(Srgb([0, 90, 255])), ..GroupStyle::default() };
    let styled = front(&mesh, &RenderOptions { groups: vec![GroupStyle::default(), blue], ..options() });
    let (w, h) = plain.dimensions();
    let left = styled.get_pixel(w / 4, h / 2);
    let right = styled.get_pixel(3 * w / 4, h / 2);
    assert_eq!(left, plain.get_pixel(w / 4, h / 2), "the first sphere keeps the material colour");
    assert!(left[0] > left[2], "the material is red: {left:?}");
    assert!(right[2] > right[0] + 60, "the second sphere is blue: {right:?}");
}

#[test]
fn a_cut_closed_sphere_shows_its_filled_cut() {
    let sphere = vena_mesh::samples::icosphere(4);
    let whole = render_closed(&sphere, &options());
    // The normal points away from the viewer: the near half is cut away.
    let cut = ClipPlane { point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, -1.0] };
    let clipped = render_closed(&sphere, &RenderOptions { clip: Some(cut), ..options() });
    let (w, h) = whole.dimensions();
    assert_ne!(whole, clipped, "the cut changes the picture");
    // The cut face is a flat disc facing the viewer: about the same colour across it, where the
    // whole sphere darkens towards its rim.
    let spread = |img: &image::RgbaImage| {
        let samples: Vec<i32> =
            [0.5f32, 0.62, 0.74].iter().map(|&x| i32::from(img.get_pixel((x * w as f32) as u32, h / 2)[0])).collect();
        samples.iter().max().unwrap() - samples.iter().min().unwrap()
    };
    assert!(lit(clipped.get_pixel(w / 2, h / 2)), "the middle of the cut is filled, not empty");
    assert!(spread(&clipped) + 10 < spread(&whole), "flat cut {} vs round sphere {}", spread(&clipped), spread(&whole));
    // The cut runs through the widest part: it covers a little less than the sphere's outline
    // (which, in perspective, is a circle nearer the camera).
    let covered = |img: &image::RgbaImage| img.pixels().filter(|p| lit(p)).count() as f32;
    let ratio = covered(&clipped) / covered(&whole);
    assert!((0.8..1.0).contains(&ratio), "the cut covers {ratio} of the sphere's pixels");

    // Kept on the other side, the near half is what the whole sphere shows.
    let near = ClipPlane { point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0] };
    let front_half = render_closed(&sphere, &RenderOptions { clip: Some(near), ..options() });
    assert_eq!(front_half.get_pixel(w / 2, h / 2), whole.get_pixel(w / 2, h / 2));

    // A plane past the model, facing away from it, cuts all of it away.
    let past = ClipPlane { point: [0.0, 0.0, 5.0], normal: [0.0, 0.0, 1.0] };
    let none = render_closed(&sphere, &RenderOptions { clip: Some(past), ..options() });
    assert!(!none.pixels().any(lit), "nothing is left");
}

fn render_closed(mesh: &Mesh, options: &RenderOptions) -> image::RgbaImage {
    let mut gpu = vena_render::GpuMesh::upload(common::ctx(), mesh).unwrap();
    gpu.closed = true;
    common::render_uploaded(mesh, &gpu, options)
}

#[test]
fn clipping_planes_parse_with_clear_errors() {
    let p = ClipPlane::parse("1,2,3,0,0,2").unwrap();
    assert_eq!(p.equation(), [0.0, 0.0, 1.0, -3.0]);
    assert!(ClipPlane::parse("1,2,3").unwrap_err().contains("six numbers"));
    assert!(ClipPlane::parse("0,0,0,0,0,0").unwrap_err().contains("normal"));
    assert!(ClipPlane::parse("a,0,0,0,0,1").unwrap_err().contains("'a'"));
}

/// Two overlapping spheres, the first nearer the camera, one group each, in the order given.
fn overlapping(order: [usize; 2]) -> Mesh {
    let sphere = vena_mesh::samples::icosphere(3);
    let centres = [[-0.5f32, 0.0, 1.0], [0.5, 0.0, -1.0]];
    let mut mesh = Mesh::default();
    for k in order {
        let c = centres[k];
        let base = mesh.positions.len() as u32;
        let start = mesh.triangles.len() as u32;
        mesh.positions.extend(sphere.positions.iter().map(|p| [p[0] + c[0], p[1] + c[1], p[2] + c[2]]));
        mesh.triangles.extend(sphere.triangles.iter().map(|t| t.map(|v| v + base)));
        mesh.groups.push(Group::new(format!("sphere {k}"), start..mesh.triangles.len() as u32));
    }
    mesh.normals = Some(vena_mesh::compute_normals(&mesh.positions, &mesh.triangles));
    mesh
}

#[test]
fn transparency_does_not_depend_on_the_draw_order() {
    let glass = |k: usize| GroupStyle {
        colour: Some(if k == 0 { Srgb([220, 40, 40]) } else { Srgb([40, 80, 230]) }),
        opacity: 0.5,
        ..GroupStyle::default()
    };
    let styles = |order: [usize; 2]| order.map(glass).to_vec();
    let a = front(&overlapping([0, 1]), &RenderOptions { groups: styles([0, 1]), ..options() });
    let b = front(&overlapping([1, 0]), &RenderOptions { groups: styles([1, 0]), ..options() });
    let worst = a.pixels().zip(b.pixels()).map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap()).max();
    assert!(worst <= Some(1), "the pictures differ by up to {worst:?} in a channel");
    // Where they overlap, both colours show: red over blue.
    let (w, h) = a.dimensions();
    let mid = a.get_pixel(w / 2, h / 2);
    assert!(mid[0] > 40 && mid[2] > 40, "red and blue mix where the spheres overlap: {mid:?}");
}

#[test]
fn a_transparent_surface_shows_what_is_behind_it() {
    let mesh = overlapping([0, 1]);
    let red = GroupStyle { colour: Some(Srgb([220, 40, 40])), ..GroupStyle::default() };
    let blue = GroupStyle { colour: Some(Srgb([40, 80, 230])), ..GroupStyle::default() };
    let opaque = front(&mesh, &RenderOptions { groups: vec![red, blue], ..options() });
    let glass = GroupStyle { opacity: 0.4, ..red };
    let seen_through = front(&mesh, &RenderOptions { groups: vec![glass, blue], ..options() });
    let (w, h) = opaque.dimensions();
    let (o, t) = (opaque.get_pixel(w / 2, h / 2), seen_through.get_pixel(w / 2, h / 2));
    assert!(o[2] < 60, "the opaque red sphere hides the blue one: {o:?}");
    assert!(t[2] > o[2] + 40, "through the glass the blue sphere shows: {t:?}");
    // The whole model at once: the background shows through it.
    let ghost = front(&mesh, &RenderOptions { opacity: 0.3, ..options() });
    let plain = front(&mesh, &options());
    // Where only the near sphere is: its two walls at 30 % let half the black through.
    let (g, p) = (ghost.get_pixel(w * 3 / 10, h / 2), plain.get_pixel(w * 3 / 10, h / 2));
    assert!(g[0] + 30 < p[0] && g[0] > 5, "a 30 % surface over black is darker: {g:?} vs {p:?}");
}
