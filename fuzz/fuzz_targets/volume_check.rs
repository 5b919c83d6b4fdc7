//! What every volume target checks: any bytes give a volume and closed surfaces or an error,
//! never a panic or a hang.

pub fn check(data: &[u8], extension: &str) {
    let name = format!("fuzz.{extension}");
    if let Ok(volume) = vena_volume::read_bytes(data, std::path::Path::new(&name)) {
        assert_eq!(volume.values.len(), volume.voxel_count(), "a value per voxel");
        if volume.voxel_count() <= 1 << 16 {
            let options = vena_volume::SurfaceOptions { smooth: 2, ..Default::default() };
            if let Ok(made) = vena_volume::surface(&volume, &options) {
                made.mesh.validate().expect("a surface keeps the mesh invariants");
            }
        }
    }
}
