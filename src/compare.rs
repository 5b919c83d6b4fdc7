//! `vena compare A B`: the distance from each vertex of one model to the other's surface and
//! back, their statistics, and an alignment first where asked, through vena-measure's compare.

use std::path::Path;

use anyhow::{Context, Result, bail};
use glam::{DMat4, Vec3};
use serde_json::json;
use vena_measure::compare::{self, Alignment, DistanceStats, IcpOptions, Target};
use vena_mesh::{Cancel, Mesh};

use crate::cli::{Align, CompareArgs};
use crate::load::{late_progress_bar, load};
use crate::measure::significant;

pub fn run(args: &CompareArgs) -> Result<()> {
    for out in [&args.output, &args.output_b].into_iter().flatten() {
        if !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("vtp")) {
            bail!("{}: distances are written as point data of a .vtp file", out.display());
        }
    }
    if args.scale && args.align != Align::Icp {
        bail!("--scale goes with --align icp");
    }
    let a = load(&args.a, &args.load)?;
    let b = load(&args.b, &args.load)?;
    let (name_a, name_b) = (args.a.display(), args.b.display());
    let mut mesh_a = a.mesh;
    let mesh_b = b.mesh;
    let (bar, progress) = late_progress_bar();
    let cancel = Cancel::never();
    let target_b = Target::new(&mesh_b.positions, &mesh_b.triangles).with_context(|| format!("{name_b}"))?;
    let alignment = if args.align == Align::Icp {
        let options = IcpOptions { scale: args.scale, ..IcpOptions::default() };
        let found = compare::align(&mesh_a.positions, &target_b, &options, &progress, &cancel)
            .with_context(|| format!("{name_a}: cannot align it onto {name_b}"))?;
        move_mesh(&mut mesh_a, &found.transform());
        Some(found)
    } else {
        None
    };
    let target_a = Target::new(&mesh_a.positions, &mesh_a.triangles).with_context(|| format!("{name_a}"))?;
    let a_to_b = compare::distances(&mesh_a.positions, &target_b, args.signed, &progress, &cancel)?;
    let b_to_a = compare::distances(&mesh_b.positions, &target_a, args.signed, &progress, &cancel)?;
    bar.finish_and_clear();
    let stats = |mesh: &Mesh, d: &[f64], name: &dyn std::fmt::Display| {
        compare::statistics(d, &compare::vertex_areas(&mesh.positions, &mesh.triangles), args.signed)
            .with_context(|| format!("{name}: no vertex has a finite distance"))
    };
    let (s_ab, s_ba) = (stats(&mesh_a, &a_to_b, &name_a)?, stats(&mesh_b, &b_to_a, &name_b)?);
    let hausdorff = s_ab.max.max(s_ba.max);
    for (out, mesh, d) in [(&args.output, &mesh_a, &a_to_b), (&args.output_b, &mesh_b, &b_to_a)] {
        if let Some(out) = out {
            write_with_distance(out, mesh, d)?;
            eprintln!("wrote {} ({} vertices with their Distance)", out.display(), mesh.vertex_count());
        }
    }
    let units = a.units;
    if args.json {
        let out = json!({
            "units": units.name(),
            "signed": args.signed,
            "a": { "file": args.a, "vertices": mesh_a.vertex_count(), "triangles": mesh_a.triangle_count() },
            "b": { "file": args.b, "vertices": mesh_b.vertex_count(), "triangles": mesh_b.triangle_count() },
            "a_to_b": s_ab,
            "b_to_a": s_ba,
            "hausdorff": hausdorff,
            "alignment": alignment,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let mm = units.length();
    if let Some(found) = &alignment {
        print_alignment(found, args.scale, mm);
    }
    print_stats(&format!("{name_a} → {name_b}"), &s_ab, mm);
    print_stats(&format!("{name_b} → {name_a}"), &s_ba, mm);
    println!("Hausdorff distance {} {mm}", significant(hausdorff));
    if let Some(note) = units.unknown_note() {
        println!("({note})");
    }
    Ok(())
}

fn move_mesh(mesh: &mut Mesh, t: &DMat4) {
    for p in &mut mesh.positions {
        *p = t.transform_point3(Vec3::from(*p).as_dvec3()).as_vec3().to_array();
    }
    let turn = t.inverse().transpose();
    if let Some(normals) = &mut mesh.normals {
        for n in normals {
            *n = turn.transform_vector3(Vec3::from(*n).as_dvec3()).normalize_or_zero().as_vec3().to_array();
        }
    }
}

fn write_with_distance(out: &Path, mesh: &Mesh, distances: &[f64]) -> Result<()> {
    use vena_mesh::io::vtp_write::DataArray;
    let values = distances.iter().map(|&d| d as f32).collect();
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(out)?);
        vena_mesh::io::write::write_vtp(mesh, &[DataArray::f32("Distance", 1, values)], &mut w)?;
        std::io::Write::flush(&mut w)
    };
    write().with_context(|| format!("{}: cannot write", out.display()))
}

fn print_alignment(a: &Alignment, scaled: bool, mm: &str) {
    let [x, y, z] = a.translation.map(significant);
    println!(
        "aligned by iterative closest points ({}): turned {:.3}°, moved by {x}, {y}, {z} {mm}{}; RMS {} → {} {mm} in {} steps{}",
        if scaled { "rigid and scaled" } else { "rigid" },
        a.rotation_degrees,
        if scaled { format!(", scaled by {:.6}", a.scale) } else { String::new() },
        significant(a.rms_before),
        significant(a.rms_after),
        a.iterations,
        if a.converged { "" } else { " (not settled: the result may be off)" },
    );
    for row in a.matrix {
        println!("  [{}]", row.map(|v| format!("{v:>12.6}")).join(" "));
    }
}

fn print_stats(what: &str, s: &DistanceStats, mm: &str) {
    let f = significant;
    println!(
        "{what}: {} vertices; mean {} {mm} (over the area {} {mm}), RMS {} {mm}, median {} {mm}, 95th percentile {} {mm}, max {} {mm}",
        vena_mesh::stats::thousands(s.count as u64),
        f(s.mean),
        f(s.area_weighted_mean),
        f(s.rms),
        f(s.median),
        f(s.p95),
        f(s.max)
    );
    if let Some(signed) = &s.signed {
        println!(
            "  signed: mean {} {mm} (over the area {} {mm}); {} inside (deepest {} {mm}), {} outside (farthest {} {mm})",
            f(signed.mean),
            f(signed.area_weighted_mean),
            vena_mesh::stats::thousands(signed.inside as u64),
            f(signed.min),
            vena_mesh::stats::thousands(signed.outside as u64),
            f(signed.max)
        );
    }
}
