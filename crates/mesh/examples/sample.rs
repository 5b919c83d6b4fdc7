//! Writes the built-in sample model as OBJ: `cargo run -p vena-mesh --example sample -- OUT.obj [VOXEL_MM]`.
//! The test fixtures in tests/fixtures were made from it (see tests/fixtures/README.md).

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "sample.obj".to_owned());
    let voxel = args.next().and_then(|v| v.parse().ok()).unwrap_or(1.5);
    let mesh = vena_mesh::samples::neck_veins_with_voxel(voxel);
    vena_mesh::save(&mesh, std::path::Path::new(&out), vena_mesh::WriteFormat::Obj)?;
    eprintln!("{out}: {} vertices, {} triangles", mesh.vertex_count(), mesh.triangle_count());
    Ok(())
}
