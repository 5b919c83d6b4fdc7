//! Every WGSL shader, as the renderer compiles it, parses and validates with naga (no GPU
//! needed), and the Rust side of the uniform block has the WGSL side's layout.

#[test]
fn every_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/shaders");
    let files = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "wgsl"))
        .count();
    let shaders = vena_render::shaders::all();
    // Every file is a shader (oit.wgsl in two variants, "oit.wgsl, …") or one of the two shared
    // parts put before them (uniforms.wgsl, full_screen.wgsl).
    let used: std::collections::BTreeSet<&str> = shaders.iter().filter_map(|(n, _)| n.split(',').next()).collect();
    assert_eq!(used.len() + 2, files, "a .wgsl file in {} that no shader uses", dir.display());
    for (name, source) in &shaders {
        let module =
            naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    }
}

#[test]
fn the_uniform_block_has_the_same_layout_in_rust_and_wgsl() {
    use std::mem::offset_of;
    use vena_render::gpu_types::Uniforms;
    let module = naga::front::wgsl::parse_str(vena_render::shaders::UNIFORMS).unwrap();
    let (members, span) = module
        .types
        .iter()
        .find_map(|(_, t)| match (&t.name, &t.inner) {
            (Some(n), naga::TypeInner::Struct { members, span }) if n == "Uniforms" => Some((members.clone(), *span)),
            _ => None,
        })
        .expect("struct Uniforms in uniforms.wgsl");
    assert_eq!(span as usize, size_of::<Uniforms>(), "size");
    let rust = [
        ("model_view", offset_of!(Uniforms, model_view)),
        ("projection", offset_of!(Uniforms, projection)),
        ("normal_matrix", offset_of!(Uniforms, normal_matrix)),
        ("colour", offset_of!(Uniforms, colour)),
        ("light", offset_of!(Uniforms, light)),
        ("params", offset_of!(Uniforms, params)),
        ("wire_colour", offset_of!(Uniforms, wire_colour)),
        ("background_top", offset_of!(Uniforms, background_top)),
        ("background_bottom", offset_of!(Uniforms, background_bottom)),
        ("mode", offset_of!(Uniforms, mode)),
        ("scalar", offset_of!(Uniforms, scalar)),
        ("clip", offset_of!(Uniforms, clip)),
    ];
    assert_eq!(members.len(), rust.len(), "every member is on both sides");
    for (m, (name, offset)) in members.iter().zip(rust) {
        assert_eq!((m.name.as_deref(), m.offset as usize), (Some(name), offset), "member {name}");
    }
}
