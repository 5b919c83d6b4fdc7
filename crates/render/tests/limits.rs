//! What the renderer does at the device's limits instead of panicking or drawing less than asked:
//! models larger than one buffer go in chunks, and it refuses buffers no chunking can fit, sample
//! counts the adapter does not support, and a wireframe never prepared.

mod common;

use glam::Mat4;
use vena_render::{
    AntiAliasing, DrawProgress, FrameCamera, GpuContext, GpuMesh, OffscreenTarget, PartBudget, RenderError,
    RenderOptions, Renderer,
};

/// A device on the test adapter that allows buffers of at most `max_buffer_size` bytes.
fn small_device(max_buffer_size: u64) -> GpuContext {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN));
    let adapter = adapters
        .into_iter()
        .find(|a| a.get_info().device_type == wgpu::DeviceType::Cpu)
        .expect("the limits tests need lavapipe (mesa-vulkan-drivers)");
    let limits = wgpu::Limits { max_buffer_size, ..vena_render::device_limits(&adapter) };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("small device"),
        required_limits: limits,
        ..Default::default()
    }))
    .unwrap();
    GpuContext::from_device(device, queue, &adapter)
}

/// The picture of `mesh` (with its wireframe) on `ctx`, drawn at once and drawn in parts of
/// `budget` triangles, and the number of chunks the mesh was uploaded in.
fn draw_on(ctx: &GpuContext, mesh: &vena_mesh::Mesh, budget: u64) -> (image::RgbaImage, image::RgbaImage, usize) {
    // Small enough for the read-back buffer to fit the small device too.
    let options = RenderOptions {
        size: [120, 100],
        aa: AntiAliasing::Msaa,
        msaa: 4,
        wireframe: true,
        ..RenderOptions::default()
    };
    let mut gpu = GpuMesh::upload(ctx, mesh).unwrap();
    gpu.prepare_wireframe(ctx, mesh).unwrap();
    let (model, eyes) = common::eyes(mesh, &options, options.aspect());
    let mut renderer = Renderer::new(ctx);
    let whole = renderer.render_image(ctx, &gpu, model, &eyes[0], &options).unwrap();
    let target = OffscreenTarget::new(ctx, options.size, 4).unwrap();
    let mut progress = DrawProgress::default();
    while !progress.is_done() {
        renderer
            .draw_stereo_part(ctx, &target, &gpu, model, &eyes, &options, &mut progress, PartBudget::triangles(budget))
            .unwrap();
    }
    (whole, target.read(ctx).unwrap(), gpu.chunk_count())
}

#[test]
fn a_model_larger_than_one_buffer_is_drawn_in_chunks_as_in_one() {
    let mesh = common::aneurism();
    // 7,485 triangles: 89,820 bytes of indices, more than this device allows in one buffer.
    let small = small_device(64 * 1024);
    let (one, one_in_parts, chunks) = draw_on(common::ctx(), &mesh, 1000);
    assert_eq!(chunks, 1);
    let (chunked, chunked_in_parts, chunks) = draw_on(&small, &mesh, 1000);
    assert!(chunks >= 5, "{chunks} chunks of at most 1,820 triangles");
    assert!(one == chunked, "the chunked model draws another picture");
    assert!(one == one_in_parts && chunked == chunked_in_parts, "parts across chunks draw another picture");
    // The real limits of the adapter are far above wgpu's 256 MiB default.
    assert!(common::ctx().device.limits().max_buffer_size > 256 << 20);
}

#[test]
fn only_a_device_that_cannot_hold_one_triangle_per_buffer_refuses_a_model() {
    let ctx = small_device(32);
    match GpuMesh::upload(&ctx, &vena_mesh::samples::icosphere(2)) {
        Err(RenderError::TooLarge { what, bytes, max }) => assert_eq!((what, bytes, max), ("positions", 36, 32)),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("a 36-byte chunk was made on a device that allows 32 bytes"),
    }
    let message = GpuMesh::upload(&ctx, &vena_mesh::samples::icosphere(2)).err().unwrap().to_string();
    assert!(message.contains("too large for this graphics device"), "{message}");
}

#[test]
fn sample_counts_the_adapter_lacks_are_refused_with_the_ones_it_has() {
    let ctx = common::ctx();
    assert!(ctx.sample_counts.contains(&1) && ctx.sample_counts.contains(&4), "{:?}", ctx.sample_counts);
    for n in [2, 3, 5] {
        if ctx.sample_counts.contains(&n) {
            continue;
        }
        let e = OffscreenTarget::new(ctx, [8, 8], n).err().expect("refused");
        assert!(
            matches!(&e, RenderError::Msaa { samples, allowed, .. } if *samples == n && *allowed == ctx.sample_counts),
            "{e}"
        );
        assert!(e.to_string().contains("use one of 1, 4"), "{e}");
    }
}

#[test]
fn a_wireframe_asked_for_but_not_prepared_is_an_error_not_a_bare_surface() {
    let ctx = common::ctx();
    let mesh = vena_mesh::samples::icosphere(2);
    let mut gpu = GpuMesh::upload(ctx, &mesh).unwrap();
    let options = RenderOptions { size: [32, 32], aa: AntiAliasing::Off, wireframe: true, ..RenderOptions::default() };
    let fov = vena_camera::DEFAULT_FOV_Y_DEGREES.to_radians();
    let b = mesh.bounds();
    let framing = vena_camera::Framing::for_box(b.min, b.max, fov, 1.0);
    let eye = framing.camera(vena_camera::StandardView::Front.orientation(), false, fov, 1.0);
    let camera = FrameCamera {
        view: eye.view_matrix(),
        projection: eye.projection_matrix(1.0, framing.radius),
        orthographic: false,
    };
    let mut renderer = Renderer::new(ctx);
    let e = renderer
        .render_image(ctx, &gpu, Mat4::from_translation(framing.model_offset), &camera, &options)
        .expect_err("refused");
    assert!(matches!(e, RenderError::WireframeNotPrepared), "{e}");
    gpu.prepare_wireframe(ctx, &mesh).unwrap();
    let with =
        renderer.render_image(ctx, &gpu, Mat4::from_translation(framing.model_offset), &camera, &options).unwrap();
    let without = renderer
        .render_image(
            ctx,
            &gpu,
            Mat4::from_translation(framing.model_offset),
            &camera,
            &RenderOptions { wireframe: false, ..options },
        )
        .unwrap();
    assert_ne!(with, without, "the prepared wireframe is drawn");
}

/// A picture drawn while the device reported an error is refused, not returned blank: `vena render`
/// once printed "graphics error: Out of Memory", then "wrote x.png" with exit 0.
#[test]
fn a_device_error_fails_the_picture_instead_of_returning_a_blank_one() {
    let ctx = small_device(1 << 30);
    let mesh = common::aneurism();
    let options = RenderOptions { size: [64, 48], ..RenderOptions::default() };
    let gpu = GpuMesh::upload(&ctx, &mesh).unwrap();
    let (model, eyes) = common::eyes(&mesh, &options, options.aspect());
    let mut renderer = Renderer::new(&ctx);
    let good = renderer.render_image(&ctx, &gpu, model, &eyes[0], &options).unwrap();
    // A texture with no pixels is invalid: the device reports it through its error handler.
    let _bad = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("forced error"),
        size: wgpu::Extent3d { width: 0, height: 0, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    match renderer.render_image(&ctx, &gpu, model, &eyes[0], &options) {
        Err(RenderError::Failed(why)) => assert!(why.contains("forced error") || why.contains("zero"), "{why}"),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("a picture drawn after a device error was returned as good"),
    }
    // The error is reported once: the next picture is good again.
    assert!(renderer.render_image(&ctx, &gpu, model, &eyes[0], &options).unwrap() == good);
}
