//! A saved view as JSON: where the camera is (position, orientation, projection), how the model
//! is turned, and every display setting, so restoring it gives back the same picture. The case
//! library keeps it without reading it.

use glam::{Quat, Vec3};
use serde_json::{Value, json};
use vena_camera::Projection;
use vena_render::RenderOptions;

use crate::scene::Scene;

pub fn state(scene: &Scene, render: &RenderOptions) -> Value {
    let (fov_y, half_height) = match scene.camera.projection {
        Projection::Perspective { fov_y } => (Some(fov_y), None),
        Projection::Orthographic { half_height } => (None, Some(half_height)),
    };
    json!({
        "camera": {
            "position": scene.camera.position.to_array(),
            "orientation": scene.camera.orientation.to_array(),
            "orthographic": scene.orthographic,
            "fov_y": fov_y.unwrap_or(scene.fov_y),
            "half_height": half_height,
        },
        "model_rotation": scene.model_rotation.to_array(),
        "render": serde_json::to_value(render).unwrap_or(Value::Null),
    })
}

/// Puts a saved view back; a state that does not parse changes nothing.
pub fn apply(state: &Value, scene: &mut Scene, render: &mut RenderOptions) -> Result<(), String> {
    let floats =
        |v: &Value| -> Option<Vec<f32>> { v.as_array()?.iter().map(|x| x.as_f64().map(|f| f as f32)).collect() };
    let camera = &state["camera"];
    let position = floats(&camera["position"]).filter(|v| v.len() == 3).ok_or("the view has no camera position")?;
    let orientation =
        floats(&camera["orientation"]).filter(|v| v.len() == 4).ok_or("the view has no camera orientation")?;
    let rotation = floats(&state["model_rotation"]).filter(|v| v.len() == 4).ok_or("the view has no model rotation")?;
    let orthographic = camera["orthographic"].as_bool().unwrap_or(false);
    let new_render: Option<RenderOptions> = serde_json::from_value(state["render"].clone()).ok();
    let q = |v: &[f32]| Quat::from_xyzw(v[0], v[1], v[2], v[3]).normalize();
    scene.camera.position = Vec3::new(position[0], position[1], position[2]);
    scene.camera.orientation = q(&orientation);
    scene.model_rotation = q(&rotation);
    scene.orthographic = orthographic;
    scene.camera.projection = match camera["half_height"].as_f64() {
        Some(h) if orthographic => Projection::Orthographic { half_height: h as f32 },
        _ => Projection::Perspective { fov_y: camera["fov_y"].as_f64().map_or(scene.fov_y, |f| f as f32) },
    };
    if let Some(r) = new_render {
        *render = r;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_view_comes_back_exactly() {
        let b = vena_mesh::Bounds { min: Vec3::splat(-1.0), max: Vec3::new(2.0, 1.0, 3.0) };
        let mut scene = Scene::new(&b, 0.6, 1.5, false);
        scene.model_rotation = Quat::from_rotation_y(0.7) * Quat::from_rotation_x(-0.3);
        scene.camera.position = Vec3::new(0.3, -0.2, 7.5);
        scene.set_orthographic(true);
        let render = RenderOptions { wireframe: true, shading: vena_render::ShadingMode::Flat, ..Default::default() };
        let saved = state(&scene, &render);
        let text = serde_json::to_string(&saved).unwrap();
        let mut other = Scene::new(&b, 0.6, 1.5, false);
        let mut other_render = RenderOptions::default();
        apply(&serde_json::from_str(&text).unwrap(), &mut other, &mut other_render).unwrap();
        assert_eq!(other.camera, scene.camera);
        assert!(other.model_rotation.abs_diff_eq(scene.model_rotation, 1e-6));
        assert!(other.orthographic);
        assert_eq!(other_render, render);
        assert!(apply(&json!({}), &mut other, &mut other_render).is_err());
    }
}
