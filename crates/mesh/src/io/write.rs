//! Writing meshes: OBJ (with groups, normals and colours), STL (binary or ASCII) and PLY (binary
//! little-endian or ASCII). Writers never panic on a valid [`Mesh`]; I/O errors are returned.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::mesh::Mesh;

/// Formats Vena writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteFormat {
    Obj,
    StlBinary,
    StlAscii,
    PlyBinary,
    PlyAscii,
    /// VTK XML PolyData: normals as point data, groups as cell data `GroupIds`.
    Vtp,
}

impl WriteFormat {
    /// From a file extension; `ascii` picks the text variant of STL and PLY.
    pub fn from_path(path: &Path, ascii: bool) -> Option<WriteFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match (ext.as_str(), ascii) {
            ("obj", _) => WriteFormat::Obj,
            ("stl", false) => WriteFormat::StlBinary,
            ("stl", true) => WriteFormat::StlAscii,
            ("ply", false) => WriteFormat::PlyBinary,
            ("ply", true) => WriteFormat::PlyAscii,
            ("vtp", _) => WriteFormat::Vtp,
            _ => return None,
        })
    }
}

/// Writes `mesh` to `path`, creating or replacing the file.
pub fn save(mesh: &Mesh, path: &Path, format: WriteFormat) -> io::Result<()> {
    let mut w = BufWriter::with_capacity(1 << 20, File::create(path)?);
    write(mesh, &mut w, format)?;
    w.flush()
}

pub fn write(mesh: &Mesh, w: &mut impl Write, format: WriteFormat) -> io::Result<()> {
    match format {
        WriteFormat::Obj => write_obj(mesh, w),
        WriteFormat::StlBinary => write_stl_binary(mesh, w),
        WriteFormat::StlAscii => write_stl_ascii(mesh, w),
        WriteFormat::PlyBinary => write_ply(mesh, w, false),
        WriteFormat::PlyAscii => write_ply(mesh, w, true),
        WriteFormat::Vtp => write_vtp(mesh, &[], w),
    }
}

/// Writes `mesh` as VTK XML PolyData: its normals and point-data arrays, and `fields` (one value
/// per vertex each) as point data too.
pub fn write_vtp(mesh: &Mesh, fields: &[super::vtp_write::DataArray], w: &mut impl Write) -> io::Result<()> {
    use super::vtp_write::{DataArray, PolyData, write_polydata};
    let mut data =
        PolyData { points: mesh.positions.clone(), triangles: mesh.triangles.clone(), ..PolyData::default() };
    if let Some(normals) = &mesh.normals {
        data.point_data.push(DataArray::f32("Normals", 3, normals.iter().flatten().copied().collect()));
    }
    // The file's own arrays, unless a computed field of the same name replaces one.
    let kept = mesh.point_data.iter().filter(|a| a.name != "Normals" && !fields.iter().any(|f| f.name == a.name));
    data.point_data.extend(kept.map(|a| DataArray::f32(&a.name, a.components, a.values.clone())));
    data.point_data.extend_from_slice(fields);
    data.cell_data.extend(mesh.cell_data.iter().map(|a| DataArray::f32(&a.name, a.components, a.values.clone())));
    if mesh.groups.len() > 1 && !mesh.cell_data.iter().any(|a| a.name == "GroupIds") {
        let mut ids = vec![0i32; mesh.triangles.len()];
        for (g, group) in mesh.groups.iter().enumerate() {
            ids[group.triangles.start as usize..group.triangles.end as usize].fill(g as i32);
        }
        data.cell_data.push(DataArray::i32("GroupIds", ids));
    }
    write_polydata(&data, w)
}

fn write_obj(mesh: &Mesh, w: &mut impl Write) -> io::Result<()> {
    writeln!(w, "# written by Vena {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(w, "# {} vertices, {} triangles", mesh.vertex_count(), mesh.triangle_count())?;
    for (i, p) in mesh.positions.iter().enumerate() {
        match &mesh.colours {
            Some(c) => writeln!(w, "v {} {} {} {} {} {}", p[0], p[1], p[2], c[i][0], c[i][1], c[i][2])?,
            None => writeln!(w, "v {} {} {}", p[0], p[1], p[2])?,
        }
    }
    if let Some(normals) = &mesh.normals {
        for n in normals {
            writeln!(w, "vn {} {} {}", n[0], n[1], n[2])?;
        }
    }
    let with_normals = mesh.normals.is_some();
    let one_group = mesh.groups.len() <= 1 && mesh.groups.first().is_none_or(|g| g.name == "default");
    for (gi, g) in mesh.groups.iter().enumerate() {
        if !one_group {
            writeln!(w, "g {}", g.name.replace(['\n', '\r'], " "))?;
        }
        let _ = gi;
        for t in &mesh.triangles[g.triangles.start as usize..g.triangles.end as usize] {
            let [a, b, c] = t.map(|i| i + 1);
            if with_normals {
                writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
            } else {
                writeln!(w, "f {a} {b} {c}")?;
            }
        }
    }
    Ok(())
}

fn face_normal(mesh: &Mesh, t: &[u32; 3]) -> [f32; 3] {
    crate::normals::normalize_or_zero(mesh.triangle_cross(t)).to_array()
}

fn write_stl_binary(mesh: &Mesh, w: &mut impl Write) -> io::Result<()> {
    let mut header = [b' '; 80];
    let text = b"binary STL written by Vena";
    header[..text.len()].copy_from_slice(text);
    w.write_all(&header)?;
    let count = u32::try_from(mesh.triangles.len()).map_err(|_| io::Error::other("too many triangles for STL"))?;
    w.write_all(&count.to_le_bytes())?;
    for t in &mesh.triangles {
        let mut rec = [0u8; 50];
        let n = face_normal(mesh, t);
        let vals = std::iter::once(n).chain(t.iter().map(|&i| mesh.positions[i as usize]));
        for (k, v) in vals.enumerate() {
            for (c, x) in v.iter().enumerate() {
                rec[(k * 3 + c) * 4..(k * 3 + c) * 4 + 4].copy_from_slice(&x.to_le_bytes());
            }
        }
        w.write_all(&rec)?;
    }
    Ok(())
}

fn write_stl_ascii(mesh: &Mesh, w: &mut impl Write) -> io::Result<()> {
    writeln!(w, "solid vena")?;
    for t in &mesh.triangles {
        let n = face_normal(mesh, t);
        writeln!(w, "  facet normal {} {} {}\n    outer loop", n[0], n[1], n[2])?;
        for &i in t {
            let p = mesh.positions[i as usize];
            writeln!(w, "      vertex {} {} {}", p[0], p[1], p[2])?;
        }
        writeln!(w, "    endloop\n  endfacet")?;
    }
    writeln!(w, "endsolid vena")
}

fn write_ply(mesh: &Mesh, w: &mut impl Write, ascii: bool) -> io::Result<()> {
    writeln!(w, "ply")?;
    writeln!(w, "format {} 1.0", if ascii { "ascii" } else { "binary_little_endian" })?;
    writeln!(w, "comment written by Vena {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(w, "element vertex {}", mesh.positions.len())?;
    writeln!(w, "property float x\nproperty float y\nproperty float z")?;
    if mesh.normals.is_some() {
        writeln!(w, "property float nx\nproperty float ny\nproperty float nz")?;
    }
    if mesh.colours.is_some() {
        writeln!(w, "property uchar red\nproperty uchar green\nproperty uchar blue")?;
    }
    // The file's arrays as float properties: a scalar by its name, a vector's components as
    // NAME_0, NAME_1, … (PLY has no vectors; names with spaces get underscores).
    let arrays: Vec<&crate::mesh::PointArray> =
        mesh.point_data.iter().filter(|a| a.values.len() == mesh.positions.len() * a.components.max(1)).collect();
    for a in &arrays {
        let name: String = a.name.chars().map(|c| if c.is_whitespace() { '_' } else { c }).collect();
        if a.components == 1 {
            writeln!(w, "property float {name}")?;
        } else {
            for k in 0..a.components {
                writeln!(w, "property float {name}_{k}")?;
            }
        }
    }
    writeln!(w, "element face {}", mesh.triangles.len())?;
    writeln!(w, "property list uchar uint vertex_indices")?;
    writeln!(w, "end_header")?;
    let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    for (i, p) in mesh.positions.iter().enumerate() {
        let n = mesh.normals.as_ref().map(|n| n[i]);
        let c = mesh.colours.as_ref().map(|c| c[i].map(byte));
        if ascii {
            write!(w, "{} {} {}", p[0], p[1], p[2])?;
            if let Some(n) = n {
                write!(w, " {} {} {}", n[0], n[1], n[2])?;
            }
            if let Some(c) = c {
                write!(w, " {} {} {}", c[0], c[1], c[2])?;
            }
            for a in &arrays {
                for x in &a.values[i * a.components..(i + 1) * a.components] {
                    write!(w, " {x}")?;
                }
            }
            writeln!(w)?;
        } else {
            for x in p.iter().chain(n.iter().flatten()) {
                w.write_all(&x.to_le_bytes())?;
            }
            if let Some(c) = c {
                w.write_all(&c)?;
            }
            for a in &arrays {
                for x in &a.values[i * a.components..(i + 1) * a.components] {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
        }
    }
    for t in &mesh.triangles {
        if ascii {
            writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
        } else {
            w.write_all(&[3])?;
            for i in t {
                w.write_all(&i.to_le_bytes())?;
            }
        }
    }
    Ok(())
}
