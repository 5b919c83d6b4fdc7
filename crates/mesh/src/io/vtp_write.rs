//! VTK XML PolyData (`.vtp`) output: points, polylines and triangles with point and cell data
//! arrays, each inline base64 (`format="binary"`, UInt64 headers), which VTK, ParaView, 3D Slicer and
//! VMTK read, and which keeps NaN (a value that could not be measured) exactly.

use std::io::{self, Write};

use base64::Engine;

/// The values of one data array.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    F32(Vec<f32>),
    I32(Vec<i32>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::I32(v) => v.len(),
        }
    }
}

/// A named point or cell data array with `components` values per point or cell.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    pub name: String,
    pub components: usize,
    pub values: Values,
}

impl DataArray {
    pub fn f32(name: &str, components: usize, values: Vec<f32>) -> Self {
        Self { name: name.to_owned(), components, values: Values::F32(values) }
    }

    pub fn i32(name: &str, values: Vec<i32>) -> Self {
        Self { name: name.to_owned(), components: 1, values: Values::I32(values) }
    }
}

/// What a `.vtp` file holds. Cells are numbered lines first, then triangles (VTK's order), and
/// `cell_data` arrays have one tuple per cell in that order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PolyData {
    pub points: Vec<[f32; 3]>,
    /// Each polyline as point indices.
    pub lines: Vec<Vec<u32>>,
    pub triangles: Vec<[u32; 3]>,
    pub point_data: Vec<DataArray>,
    pub cell_data: Vec<DataArray>,
}

impl PolyData {
    fn check(&self) -> io::Result<()> {
        let n = self.points.len();
        let cells = self.lines.len() + self.triangles.len();
        let bad_index = self.lines.iter().flatten().chain(self.triangles.iter().flatten()).any(|&i| i as usize >= n);
        if bad_index {
            return Err(io::Error::other("a cell refers to a point past the points"));
        }
        for (what, arrays, count) in [("point", &self.point_data, n), ("cell", &self.cell_data, cells)] {
            for a in arrays.iter() {
                if a.components == 0 || a.values.len() != a.components * count {
                    return Err(io::Error::other(format!(
                        "{what} data '{}' has {} values for {count} {what}s of {} components",
                        a.name,
                        a.values.len(),
                        a.components
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Writes `data` as a `.vtp` file.
pub fn write_polydata(data: &PolyData, w: &mut impl Write) -> io::Result<()> {
    data.check()?;
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(w, r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#)?;
    writeln!(w, "  <PolyData>")?;
    writeln!(
        w,
        r#"    <Piece NumberOfPoints="{}" NumberOfVerts="0" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="{}">"#,
        data.points.len(),
        data.lines.len(),
        data.triangles.len()
    )?;
    for (tag, arrays) in [("PointData", &data.point_data), ("CellData", &data.cell_data)] {
        // The normals are marked as the normals, so that readers (ours, VTK's) take them as such.
        let normals = tag == "PointData" && arrays.iter().any(|a| a.name == "Normals" && a.components == 3);
        writeln!(w, "      <{tag}{}>", if normals { r#" Normals="Normals""# } else { "" })?;
        for a in arrays.iter() {
            match &a.values {
                Values::F32(v) => array(w, "Float32", &a.name, a.components, bytemuck::cast_slice(v))?,
                Values::I32(v) => array(w, "Int32", &a.name, a.components, bytemuck::cast_slice(v))?,
            }
        }
        writeln!(w, "      </{tag}>")?;
    }
    writeln!(w, "      <Points>")?;
    array(w, "Float32", "Points", 3, bytemuck::cast_slice(&data.points))?;
    writeln!(w, "      </Points>")?;
    let line_cells: Vec<&[u32]> = data.lines.iter().map(Vec::as_slice).collect();
    let tri_cells: Vec<&[u32]> = data.triangles.iter().map(|t| t.as_slice()).collect();
    for (tag, cells) in [("Lines", line_cells), ("Polys", tri_cells)] {
        let connectivity: Vec<i64> = cells.iter().flat_map(|c| c.iter().map(|&i| i64::from(i))).collect();
        let offsets: Vec<i64> = cells
            .iter()
            .scan(0i64, |end, c| {
                *end += c.len() as i64;
                Some(*end)
            })
            .collect();
        writeln!(w, "      <{tag}>")?;
        array(w, "Int64", "connectivity", 1, bytemuck::cast_slice(&connectivity))?;
        array(w, "Int64", "offsets", 1, bytemuck::cast_slice(&offsets))?;
        writeln!(w, "      </{tag}>")?;
    }
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </PolyData>")?;
    writeln!(w, "</VTKFile>")
}

/// One inline binary array: base64 of a UInt64 byte count followed by the little-endian values.
fn array(w: &mut impl Write, ty: &str, name: &str, components: usize, bytes: &[u8]) -> io::Result<()> {
    let mut block = Vec::with_capacity(8 + bytes.len());
    block.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
    block.extend_from_slice(bytes);
    let name = name.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;");
    writeln!(
        w,
        r#"        <DataArray type="{ty}" Name="{name}" NumberOfComponents="{components}" format="binary">{}</DataArray>"#,
        base64::engine::general_purpose::STANDARD.encode(&block)
    )
}
