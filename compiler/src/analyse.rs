//! Stage 5: the feature set, which effects the compiled scene needs, so the
//! kernel can run code specialised to exactly these.

use formats::{
    BsdfNode, Camera, ColorSource, EmitterTri, FeatureSet, Intersector, Light, Material,
    ScalarSource, TriShading, Triangle, SHADING_HAS_NORMALS, SHADING_HAS_UVS,
};
use glam::DVec3;

/// What the analysis looks at: the scene as the blob will hold it.
pub struct Scene<'a> {
    pub materials: &'a [Material],
    pub lights: &'a [Light],
    pub triangles: &'a [Triangle],
    pub shading: &'a [TriShading],
    pub emitter_tris: &'a [EmitterTri],
    pub camera: &'a Camera,
    pub intersector: Intersector,
}

pub fn features(scene: &Scene) -> FeatureSet {
    let Scene {
        materials,
        lights,
        shading,
        intersector,
        ..
    } = *scene;
    let mut f = FeatureSet::EMPTY;
    for m in materials {
        for n in &m.nodes {
            match n {
                BsdfNode::Diffuse { albedo } => {
                    f.insert(FeatureSet::DIFFUSE);
                    if matches!(albedo, ColorSource::Texture { .. }) {
                        f.insert(FeatureSet::TEXTURE);
                    }
                }
                BsdfNode::Phong { albedo, sharpness } => {
                    f.insert(FeatureSet::PHONG);
                    if matches!(albedo, ColorSource::Texture { .. })
                        || matches!(sharpness, ScalarSource::Texture { .. })
                    {
                        f.insert(FeatureSet::TEXTURE);
                    }
                }
                BsdfNode::Sum(children) if children.is_empty() => {
                    f.insert(FeatureSet::NULL_MATERIAL)
                }
                BsdfNode::Sum(_) => f.insert(FeatureSet::SUM),
                BsdfNode::NormalMap { .. } => f.insert(FeatureSet::NORMAL_MAP),
                BsdfNode::BumpMap { .. } => f.insert(FeatureSet::BUMP_MAP),
            }
        }
    }
    for l in lights {
        f.insert(match l {
            Light::Point { .. } => FeatureSet::POINT_LIGHT,
            Light::Spot { .. } => FeatureSet::SPOT_LIGHT,
            Light::Directional { .. } => FeatureSet::DIRECTIONAL_LIGHT,
            Light::Area { .. } => FeatureSet::AREA_LIGHT,
        });
    }
    let flags = shading.iter().fold(0, |acc, s| acc | s.flags);
    if flags & SHADING_HAS_NORMALS != 0 {
        f.insert(FeatureSet::SHADING_NORMALS);
    }
    if flags & SHADING_HAS_UVS != 0 {
        f.insert(FeatureSet::UVS);
    }
    if intersector == Intersector::Bvh {
        f.insert(FeatureSet::BVH);
    }
    if may_shadow(scene.triangles, lights) {
        f.insert(FeatureSet::SHADOWS);
    }
    if emitter_seen(scene.triangles, scene.emitter_tris, scene.camera) {
        f.insert(FeatureSet::EMITTER_SEEN);
    }
    f
}

/// Whether some shadow ray may be blocked. Not when there is no light or
/// no triangle, nor when every vertex has the same coordinate on one axis:
/// a shadow ray leaves that plane toward a light on its side (light
/// sampling drops lights behind the surface) and cannot meet it again.
/// A point or spot light, or a directional light's direction, within a
/// rounding margin of the plane keeps the feature: there, which side the
/// light is on is decided by rounded hit points.
fn may_shadow(triangles: &[Triangle], lights: &[Light]) -> bool {
    let Some(first) = triangles.first() else {
        return false;
    };
    if lights.is_empty() {
        return false;
    }
    let plane = (0..3).find(|&a| {
        let c = first.v[0][a];
        triangles.iter().all(|t| t.v.iter().all(|v| v[a] == c))
    });
    let Some(a) = plane else {
        return true;
    };
    let scale = triangles
        .iter()
        .flat_map(|t| t.v.iter().flatten())
        .fold(0.0f64, |m, &c| m.max((c as f64).abs()));
    let c = first.v[0][a] as f64;
    lights.iter().any(|l| match *l {
        Light::Point { position, .. } | Light::Spot { position, .. } => {
            let margin = 1e-5 * (scale + (position[a] as f64).abs() + 1e-30);
            (position[a] as f64 - c).abs() <= margin
        }
        Light::Directional { direction, .. } => {
            let d = DVec3::from(direction.map(f64::from));
            d[a].abs() <= 1e-5 * d.length()
        }
        // Emitter triangles are among `triangles`, so in the plane: they
        // light nothing there.
        Light::Area { .. } => false,
    })
}

/// Whether the camera may see an area light's emitting face: one emitter
/// triangle faces the eye and is not wholly beyond one side of the view
/// frustum (occlusion is not considered, so this may say yes for a light
/// hidden behind something).
fn emitter_seen(triangles: &[Triangle], emitters: &[EmitterTri], cam: &Camera) -> bool {
    let v3 = |a: [f32; 3]| DVec3::from(a.map(f64::from));
    let (eye, fwd, right, up) = (v3(cam.eye), v3(cam.forward), v3(cam.right), v3(cam.up));
    let tan_y = (cam.fov_y_deg as f64).to_radians() * 0.5;
    let tan_y = tan_y.tan() * (1.0 + 1e-6);
    let tan_x = tan_y * cam.width as f64 / cam.height.max(1) as f64;
    emitters.iter().any(|e| {
        let Some(t) = triangles.get(e.triangle as usize) else {
            return true;
        };
        let v = t.v.map(v3);
        // Front faces emit.
        if (v[1] - v[0]).cross(v[2] - v[0]).dot(eye - v[0]) <= 0.0 {
            return false;
        }
        // Camera coordinates of the vertices.
        let c = v.map(|p| {
            let d = p - eye;
            (d.dot(right), d.dot(up), d.dot(fwd))
        });
        let outside = |f: &dyn Fn(&(f64, f64, f64)) -> bool| c.iter().all(f);
        !(outside(&|&(_, _, z)| z <= 0.0)
            || outside(&|&(x, _, z)| x > tan_x * z)
            || outside(&|&(x, _, z)| x < -tan_x * z)
            || outside(&|&(_, y, z)| y > tan_y * z)
            || outside(&|&(_, y, z)| y < -tan_y * z))
    })
}
