//! A picture drawn in parts over several submissions (as the viewer does for large models, one
//! part a frame) is the picture drawn at once, pixel for pixel.

mod common;

use vena_render::{
    AntiAliasing, DrawProgress, GpuMesh, OffscreenTarget, PartBudget, RenderOptions, Renderer, StereoMode,
};

fn in_parts(budget: u64, options: &RenderOptions) -> (image::RgbaImage, usize) {
    let ctx = common::ctx();
    let mesh = common::aneurism();
    let mut gpu = GpuMesh::upload(ctx, &mesh).unwrap();
    gpu.prepare_wireframe(ctx, &mesh).unwrap();
    let (model, eyes) = common::eyes(&mesh, options, options.stereo.mode.eye_aspect(options.size));
    let samples = if options.stereo.mode.composites() { 1 } else { options.sample_count(ctx.is_software()) };
    let target = OffscreenTarget::new(ctx, options.size, samples).unwrap();
    let mut renderer = Renderer::new(ctx);
    let mut progress = DrawProgress::default();
    let mut parts = 0;
    while !progress.is_done() {
        let part = PartBudget::triangles(budget);
        let drawn = renderer.draw_stereo_part(ctx, &target, &gpu, model, &eyes, options, &mut progress, part).unwrap();
        // A part is at least one pass over the picture (and a triangle, to go on).
        let (cost, pass) = (drawn.cost(&part), part.pass(u64::from(options.size[0] * options.size[1]) * 4) + 1);
        assert!(cost <= budget.max(pass), "a part draws at most its budget: {cost} > {budget}");
        parts += 1;
        assert!(parts < 10_000, "the parts end");
    }
    (target.read(ctx).unwrap(), parts)
}

#[test]
fn a_picture_drawn_in_parts_is_the_picture_drawn_at_once() {
    // With MSAA (resolved in a part of its own) and with FXAA (the post-process a part of its own,
    // per eye before composing).
    let mut all = Vec::new();
    for aa in [AntiAliasing::Msaa, AntiAliasing::Fxaa] {
        let mono = RenderOptions { size: [160, 120], aa, msaa: 4, wireframe: true, ..RenderOptions::default() };
        let mut anaglyph = mono.clone();
        anaglyph.stereo.mode = StereoMode::AnaglyphDubois;
        anaglyph.stereo.rig.eye_separation = Some(2.0);
        all.extend([mono, anaglyph]);
    }
    for options in all {
        let (whole, one) = in_parts(u64::MAX, &options);
        assert_eq!(one, 1, "an unlimited budget draws the picture in one part");
        // Parts that end within the triangles, between the triangles and the lines, and between
        // the eyes.
        let triangles = common::aneurism().triangle_count() as u64;
        for budget in [997, triangles / 2 + 1, triangles] {
            let (parts, n) = in_parts(budget, &options);
            assert!(n > 2, "{budget}: {n} parts");
            assert!(
                parts == whole,
                "{:?}, {:?}, {budget} triangles a part: the picture differs",
                options.stereo.mode,
                options.aa
            );
        }
    }
}
