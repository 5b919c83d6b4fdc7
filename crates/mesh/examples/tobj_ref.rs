//! The reference reader for the benchmarks: loads an OBJ with the `tobj` crate (triangulated, one
//! index per vertex, as a viewer would) and prints what it got.
fn main() {
    let path = std::env::args().nth(1).expect("FILE");
    let opts = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let (models, _) = tobj::load_obj(&path, &opts).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (v, t): (usize, usize) =
        models.iter().fold((0, 0), |(v, t), m| (v + m.mesh.positions.len() / 3, t + m.mesh.indices.len() / 3));
    println!("tobj: {v} vertices, {t} triangles");
}
