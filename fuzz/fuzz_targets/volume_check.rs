//! What every volume target checks: any bytes give a volume and closed surfaces or an error,
//! never a panic, a hang or an allocation past the face budget.

pub fn check(data: &[u8], extension: &str) {
    let name = format!("fuzz.{extension}");
    if let Ok(volume) = vena_volume::read_bytes(data, std::path::Path::new(&name)) {
        assert_eq!(volume.values.len(), volume.voxel_count(), "a value per voxel");
        // The surface step too, its memory capped by the face budget (about 40 MB at 160 bytes a
        // face) on top of libFuzzer's -rss_limit_mb.
        if volume.voxel_count() <= 1 << 22 {
            let options = vena_volume::SurfaceOptions { smooth: 2, max_faces: Some(1 << 18), ..Default::default() };
            if let Ok(made) = vena_volume::surface(&volume, &options) {
                made.mesh.validate().expect("a surface keeps the mesh invariants");
            }
        }
    }
}
