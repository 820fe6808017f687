//! Stage 5: the feature set, which effects the compiled scene needs, so the
//! kernel can run code specialised to exactly these.

use formats::{
    BsdfNode, ColorSource, FeatureSet, Intersector, Light, Material, ScalarSource, TriShading,
    SHADING_HAS_NORMALS, SHADING_HAS_UVS,
};

pub fn features(
    materials: &[Material],
    lights: &[Light],
    shading: &[TriShading],
    intersector: Intersector,
) -> FeatureSet {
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
    f
}
