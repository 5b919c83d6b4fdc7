//! Volumes made in the tests: a ball and a tube of known size in a chosen grid, and writers for
//! each format (the headers written here the way the reference tools write them).

#![allow(dead_code)]

use std::io::Write;
use std::path::Path;

use glam::{DMat4, DVec3};

/// A grid: voxel (i, j, k) → LPS, and its size.
pub struct Grid {
    pub dims: [usize; 3],
    pub ijk_to_lps: DMat4,
}

impl Grid {
    /// An oblique, anisotropic, translated grid.
    pub fn oblique(dims: [usize; 3], spacing: [f64; 3]) -> Grid {
        let rotation = glam::DMat3::from_euler(glam::EulerRot::ZYX, 0.4, -0.25, 0.15);
        let m = DMat4::from_mat3(rotation * glam::DMat3::from_diagonal(DVec3::from(spacing)));
        Grid { dims, ijk_to_lps: DMat4::from_translation(DVec3::new(-80.0, 35.0, 120.0)) * m }
    }

    /// The spacing along each axis.
    pub fn spacing(&self) -> [f64; 3] {
        let m = self.ijk_to_lps;
        [m.x_axis.truncate().length(), m.y_axis.truncate().length(), m.z_axis.truncate().length()]
    }

    /// Each axis' unit direction.
    pub fn directions(&self) -> [DVec3; 3] {
        let (m, s) = (self.ijk_to_lps, self.spacing());
        [m.x_axis.truncate() / s[0], m.y_axis.truncate() / s[1], m.z_axis.truncate() / s[2]]
    }

    pub fn centre(&self) -> DVec3 {
        let c = DVec3::new(self.dims[0] as f64 - 1.0, self.dims[1] as f64 - 1.0, self.dims[2] as f64 - 1.0) / 2.0;
        self.ijk_to_lps.transform_point3(c)
    }

    /// Labels from a function of the LPS position of each voxel centre.
    pub fn labels(&self, f: impl Fn(DVec3) -> u8) -> Vec<u8> {
        let [nx, ny, nz] = self.dims;
        let mut out = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    out.push(f(self.ijk_to_lps.transform_point3(DVec3::new(i as f64, j as f64, k as f64))));
                }
            }
        }
        out
    }
}

/// NIfTI-1, one file, little endian, u8, with the grid in the sform (or the qform when `qform`);
/// NIfTI's space is RAS.
pub fn write_nifti(path: &Path, grid: &Grid, data: &[u8], qform: bool) {
    let mut h = vec![0u8; 352];
    let put_i16 = |h: &mut Vec<u8>, at: usize, v: i16| h[at..at + 2].copy_from_slice(&v.to_le_bytes());
    let put_f32 = |h: &mut Vec<u8>, at: usize, v: f64| h[at..at + 4].copy_from_slice(&(v as f32).to_le_bytes());
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    put_i16(&mut h, 40, 3);
    for k in 0..3 {
        put_i16(&mut h, 42 + 2 * k, grid.dims[k] as i16);
    }
    put_i16(&mut h, 70, 2);
    put_i16(&mut h, 72, 8);
    let ras = DMat4::from_scale(DVec3::new(-1.0, -1.0, 1.0)) * grid.ijk_to_lps;
    let spacing = [ras.x_axis.truncate().length(), ras.y_axis.truncate().length(), ras.z_axis.truncate().length()];
    let r = glam::DMat3::from_cols(
        ras.x_axis.truncate() / spacing[0],
        ras.y_axis.truncate() / spacing[1],
        ras.z_axis.truncate() / spacing[2],
    );
    let qfac = if r.determinant() < 0.0 { -1.0 } else { 1.0 };
    let r = if qfac < 0.0 { glam::DMat3::from_cols(r.x_axis, r.y_axis, -r.z_axis) } else { r };
    put_f32(&mut h, 76, qfac);
    for k in 0..3 {
        put_f32(&mut h, 80 + 4 * k, spacing[k]);
    }
    put_f32(&mut h, 108, 352.0);
    put_f32(&mut h, 112, 1.0);
    if qform {
        put_i16(&mut h, 252, 1);
        let q = glam::DQuat::from_mat3(&r);
        let q = if q.w < 0.0 { -q } else { q };
        put_f32(&mut h, 256, q.x);
        put_f32(&mut h, 260, q.y);
        put_f32(&mut h, 264, q.z);
        put_f32(&mut h, 268, ras.w_axis.x);
        put_f32(&mut h, 272, ras.w_axis.y);
        put_f32(&mut h, 276, ras.w_axis.z);
    } else {
        put_i16(&mut h, 254, 2);
        for row in 0..3 {
            let m = ras.transpose();
            let v = m.col(row);
            for c in 0..4 {
                put_f32(&mut h, 280 + 16 * row + 4 * c, v[c]);
            }
        }
    }
    h[344..348].copy_from_slice(b"n+1\0");
    let mut out = h;
    out.extend_from_slice(data);
    if path.to_string_lossy().ends_with(".gz") {
        let mut gz = flate2::write::GzEncoder::new(std::fs::File::create(path).unwrap(), flate2::Compression::fast());
        gz.write_all(&out).unwrap();
        gz.finish().unwrap();
    } else {
        std::fs::write(path, out).unwrap();
    }
}

/// NRRD in `space` ("left-posterior-superior" or "right-anterior-superior"), gzip data attached;
/// `extra` adds header lines.
pub fn write_nrrd(path: &Path, grid: &Grid, data: &[u8], space: &str, extra: &str) {
    let extra = if extra.is_empty() { String::new() } else { format!("{extra}\n") };
    let m = if space.starts_with("right") {
        DMat4::from_scale(DVec3::new(-1.0, -1.0, 1.0)) * grid.ijk_to_lps
    } else {
        grid.ijk_to_lps
    };
    let v = |c: glam::DVec4| format!("({},{},{})", c.x, c.y, c.z);
    let header = format!(
        "NRRD0004\n# made by the tests\ntype: uint8\ndimension: 3\nspace: {space}\nsizes: {} {} {}\nspace directions: {} {} {}\nkinds: domain domain domain\nendian: little\nencoding: gzip\nspace origin: {}\n{extra}\n",
        grid.dims[0],
        grid.dims[1],
        grid.dims[2],
        v(m.x_axis),
        v(m.y_axis),
        v(m.z_axis),
        v(m.w_axis)
    );
    let mut f = std::fs::File::create(path).unwrap();
    f.write_all(header.as_bytes()).unwrap();
    let mut gz = flate2::write::GzEncoder::new(f, flate2::Compression::fast());
    gz.write_all(data).unwrap();
    gz.finish().unwrap();
}

/// MetaImage (.mha), zlib data attached, as ITK writes it (LPS; TransformMatrix: first axis first).
pub fn write_mha(path: &Path, grid: &Grid, data: &[u8]) {
    let (m, s, d) = (grid.ijk_to_lps, grid.spacing(), grid.directions());
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    z.write_all(data).unwrap();
    let packed = z.finish().unwrap();
    let header = format!(
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = True\nCompressedDataSize = {}\nTransformMatrix = {} {} {} {} {} {} {} {} {}\nOffset = {} {} {}\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\nElementSpacing = {} {} {}\nDimSize = {} {} {}\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
        packed.len(),
        d[0].x,
        d[0].y,
        d[0].z,
        d[1].x,
        d[1].y,
        d[1].z,
        d[2].x,
        d[2].y,
        d[2].z,
        m.w_axis.x,
        m.w_axis.y,
        m.w_axis.z,
        s[0],
        s[1],
        s[2],
        grid.dims[0],
        grid.dims[1],
        grid.dims[2]
    );
    let mut out = header.into_bytes();
    out.extend_from_slice(&packed);
    std::fs::write(path, out).unwrap();
}

/// VTK ImageData, ascii, with a Direction (VTK 9 writes the matrix row by row; column a is axis
/// a's direction).
pub fn write_vti(path: &Path, grid: &Grid, data: &[u8]) {
    let (m, s, d) = (grid.ijk_to_lps, grid.spacing(), grid.directions());
    let direction: Vec<String> = (0..3).flat_map(|r| (0..3).map(move |c| d[c][r].to_string())).collect();
    let values: Vec<String> = data.iter().map(u8::to_string).collect();
    let [nx, ny, nz] = grid.dims;
    let text = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt32\">\n  <ImageData WholeExtent=\"0 {} 0 {} 0 {}\" Origin=\"{} {} {}\" Spacing=\"{} {} {}\" Direction=\"{}\">\n  <Piece Extent=\"0 {} 0 {} 0 {}\">\n    <PointData Scalars=\"labels\">\n      <DataArray type=\"UInt8\" Name=\"labels\" format=\"ascii\">\n{}\n      </DataArray>\n    </PointData>\n  </Piece>\n  </ImageData>\n</VTKFile>\n",
        nx - 1,
        ny - 1,
        nz - 1,
        m.w_axis.x,
        m.w_axis.y,
        m.w_axis.z,
        s[0],
        s[1],
        s[2],
        direction.join(" "),
        nx - 1,
        ny - 1,
        nz - 1,
        values.join(" ")
    );
    std::fs::write(path, text).unwrap();
}
