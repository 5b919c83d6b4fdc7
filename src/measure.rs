//! `vena pick` and `vena measure`: the surface point under a pixel, and distances, diameters and
//! angles on the surface, through vena-measure.

use anyhow::{Context, Result, bail};
use glam::Vec3;
use serde_json::json;
use vena_measure::{Picker, Ray, Surface, SurfacePoint};

use crate::cli::{MeasureArgs, PickArgs};
use crate::load::{SAMPLE, load};

fn v(p: Vec3) -> [f32; 3] {
    p.to_array()
}

/// Refuses a point given on the command line that lies absurdly far from the model: more than a
/// thousand times the model's size from its box. Such a point is a typo or a unit mix-up, and
/// snapping it in float32 would report a distance of inf (or the point itself) instead of a
/// measurement.
pub fn near_model(what: &str, given: [f32; 3], bounds: &vena_mesh::Bounds) -> Result<()> {
    let p = Vec3::from(given).as_dvec3();
    let (min, max) = (bounds.min.as_dvec3(), bounds.max.as_dvec3());
    let size = (max - min).length().max(f64::MIN_POSITIVE);
    let away = (p.clamp(min, max) - p).length();
    // NaN (a point of NaN or inf coordinates) is refused too.
    if away.is_nan() || away > 1000.0 * size {
        let [x, y, z] = given;
        bail!(
            "{what} {x:?},{y:?},{z:?} is {} from the model, which is {} across: give a point on or near the surface",
            significant(away),
            significant(size)
        );
    }
    Ok(())
}

/// `x` to four significant digits: 12.35, 0.001235, 1.235e-7; NaN as "nan".
pub(crate) fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if (-4..6).contains(&magnitude) {
        format!("{x:.*}", vena_mesh::stats::decimals(x, 4, 0, 20))
    } else {
        format!("{x:.3e}")
    }
}

/// Where a point moved when it was snapped onto the surface, computed in float64.
fn moved_by(given: [f32; 3], onto: Vec3) -> f64 {
    (Vec3::from(given).as_dvec3() - onto.as_dvec3()).length()
}

pub fn pick(args: &PickArgs) -> Result<()> {
    let r = &args.render;
    let path = r.file.clone().unwrap_or_else(|| SAMPLE.into());
    let loaded = load(&path, &r.load)?;
    let subdivided;
    let mesh = if r.subdivide > 0 {
        subdivided = crate::load::subdivide_mesh(&loaded.mesh, r.subdivide, &r.how)?;
        &subdivided
    } else {
        &loaded.mesh
    };
    let options = crate::render::options(r);
    let [w, h] = options.size;
    let [x, y] = args.pixel;
    if !(0.0..w as f32).contains(&x) || !(0.0..h as f32).contains(&y) {
        bail!("pixel {x},{y} is outside the {w}×{h} picture");
    }
    let camera = crate::render::picture_camera(r, &options, &mesh.bounds());
    // Stereo pictures are picked through the centre camera (the eyes straddle it).
    let frame = if options.stereo.mode.is_stereo() { camera.centre } else { camera.eyes[0] };
    let clip = frame.projection * frame.view * camera.model;
    let ray = Ray::through_pixel(clip, args.pixel, options.size).context("that pixel has no ray through it")?;
    let picker = Picker::new(&mesh.positions, &mesh.triangles).with_context(|| format!("{}", path.display()))?;
    // Only what the picture shows can be picked: not the clipped side, nor a hidden or fully
    // transparent group, nor anything of a model of opacity 0.
    let mut drawn = options.clone();
    drawn.clip = r.clip;
    drawn.opacity = crate::render::model_opacity(r)?;
    drawn.groups = crate::render::group_styles(&path, mesh, r)?;
    let visible = vena_render::VisibleSurface::of(mesh, &drawn);
    let hit = picker.cast_where(&ray, |triangle, p| visible.shows(triangle, p));
    if args.json {
        let out = match hit {
            Some(h) => json!({
                "hit": true, "point": v(h.point), "triangle": h.triangle, "normal": v(h.normal),
                "distance": h.distance, "group": mesh.group_of_triangle(h.triangle).map(|g| mesh.groups[g].name.clone()),
            }),
            None => json!({ "hit": false }),
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        match hit {
            Some(h) => println!(
                "hit triangle {} at {:.4}, {:.4}, {:.4} (normal {:.3}, {:.3}, {:.3}), {:.4} from the camera",
                h.triangle, h.point.x, h.point.y, h.point.z, h.normal.x, h.normal.y, h.normal.z, h.distance
            ),
            None => println!("no surface under pixel {x},{y}"),
        }
    }
    Ok(())
}

pub fn measure(args: &MeasureArgs) -> Result<()> {
    let loaded = load(&args.file, &args.load)?;
    let mesh = &loaded.mesh;
    let (mm, mm2, units) = (loaded.units.length(), loaded.units.area(), loaded.units.name());
    let name = args.file.display();
    let picker = Picker::new(&mesh.positions, &mesh.triangles).with_context(|| format!("{name}"))?;
    let bounds = mesh.bounds();
    for (what, p) in [("--from", args.from), ("--to", args.to), ("--third", args.third), ("--at", args.at)] {
        if let Some(p) = p {
            near_model(&format!("{name}: {what}"), p, &bounds)?;
        }
    }
    let snap = |p: [f32; 3]| {
        let h = picker.closest(Vec3::from(p));
        (SurfacePoint { point: h.point, triangle: h.triangle }, moved_by(p, h.point))
    };
    let surface = || Surface::new(&mesh.positions, &mesh.triangles).with_context(|| format!("{name}"));
    if let Some(at) = args.at {
        let (point, moved) = snap(at);
        let surface = surface()?;
        let centre = crate::anatomy::compute(
            &args.file,
            mesh,
            &crate::cli::EndsArgs { ends: None, source: None, max_voxels: None },
        )
        .ok()
        .and_then(|c| c.tangent_near(point.point));
        let axis = centre.map(|(tangent, _)| tangent);
        let section = vena_measure::diameter_section(&surface, point, axis);
        let how = if axis.is_some() { "across the centreline" } else { "the least-area plane (no centreline)" };
        let s = section.with_context(|| format!("{name}: no diameter at {:?}", at))?;
        if args.json {
            println!(
                "{}",
                serde_json::to_string_pretty(&json!({
                    "units": units,
                    "point": v(point.point), "snapped_by": moved, "plane": how, "normal": v(s.normal), "centre": v(s.centre),
                    "diameter": s.diameter, "min_diameter": s.min_diameter, "max_diameter": s.max_diameter,
                    "area": s.area, "perimeter": s.perimeter,
                }))?
            );
        } else {
            println!(
                "diameter {} {mm} (circle of the same area; narrowest {} {mm}, widest {} {mm}), area {} {mm2}, perimeter {} {mm}; section {how}",
                significant(f64::from(s.diameter)),
                significant(f64::from(s.min_diameter)),
                significant(f64::from(s.max_diameter)),
                significant(f64::from(s.area)),
                significant(f64::from(s.perimeter))
            );
        }
        return Ok(());
    }
    let (Some(from), Some(to)) = (args.from, args.to) else {
        bail!("give --from and --to (distances, and with --third an angle), or --at (a diameter)");
    };
    let ((a, moved_a), (b, moved_b)) = (snap(from), snap(to));
    if let Some(third) = args.third {
        let (c, _) = snap(third);
        let angle = vena_measure::angle_degrees(a.point, b.point, c.point).context("two of the points are the same")?;
        if args.json {
            println!(
                "{}",
                serde_json::to_string_pretty(
                    &json!({ "angle_degrees": angle, "points": [v(a.point), v(b.point), v(c.point)] })
                )?
            );
        } else {
            println!("angle at the second point: {angle:.3}°");
        }
        return Ok(());
    }
    let straight = (b.point - a.point).length();
    let surface = surface()?;
    let (bar, report) = crate::load::late_progress_bar();
    let path = vena_measure::surface_distance(&surface, a, b, &vena_mesh::Cancel::never(), &report);
    bar.finish_and_clear();
    let path = path.with_context(|| format!("{name}"))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "units": units,
                "from": v(a.point), "to": v(b.point), "snapped_by": [moved_a, moved_b],
                "straight": straight, "along_surface": path.length, "path_points": path.points.len(),
            }))?
        );
    } else {
        println!(
            "straight {} {mm}, along the surface {} {mm} (points moved onto the surface by {} and {} {mm})",
            significant(f64::from(straight)),
            significant(f64::from(path.length)),
            significant(moved_a),
            significant(moved_b)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn four_significant_digits_at_any_scale() {
        assert_eq!(super::significant(12.3456), "12.35");
        assert_eq!(super::significant(0.00123456), "0.001235");
        assert_eq!(super::significant(1.23456e-7), "1.235e-7");
        assert_eq!(super::significant(123456.0), "123456");
        assert_eq!(super::significant(0.0), "0");
    }
}
