//! The feature set: which effects a compiled scene needs.
//!
//! The compiler's `analyse` stage computes it; it is stored in the blob
//! header so that the kernel can pick code specialised to exactly these
//! features.

use serde::{Deserialize, Serialize};

/// A set of scene features, stored as bits in the blob header.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct FeatureSet(pub u64);

macro_rules! features {
    ($($(#[$doc:meta])* $name:ident = $bit:expr, $label:literal;)*) => {
        impl FeatureSet {
            $($(#[$doc])* pub const $name: FeatureSet = FeatureSet(1 << $bit);)*
            /// Every feature with its display name, in bit order.
            pub const ALL: &'static [(FeatureSet, &'static str)] = &[$((FeatureSet::$name, $label)),*];
        }
    };
}

features! {
    /// Some material has a Lambertian lobe.
    DIFFUSE = 0, "diffuse";
    /// Some material has a Phong lobe.
    PHONG = 1, "phong";
    /// Some material sums two or more lobes.
    SUM = 2, "sum";
    /// Some albedo or sharpness is looked up in a texture.
    TEXTURE = 3, "texture";
    /// Some material has a normal map.
    NORMAL_MAP = 4, "normal-map";
    /// Some material has a bump map.
    BUMP_MAP = 5, "bump-map";
    /// Some face has per-vertex normals.
    SHADING_NORMALS = 6, "shading-normals";
    /// Some face has texture coordinates.
    UVS = 7, "uvs";
    /// A point light.
    POINT_LIGHT = 8, "point-light";
    /// A spot light.
    SPOT_LIGHT = 9, "spot-light";
    /// A directional light.
    DIRECTIONAL_LIGHT = 10, "directional-light";
    /// An area light.
    AREA_LIGHT = 11, "area-light";
    /// Some geometry reflects nothing (an area light without a material).
    NULL_MATERIAL = 12, "null-material";
    /// The scene uses the BVH intersector.
    BVH = 13, "bvh";
    /// A shadow ray may be blocked: the scene has a light and geometry that
    /// is not all in one axis-aligned plane (rays leaving such a plane
    /// toward a light never meet it again). Without it the kernel traces no
    /// shadow rays.
    SHADOWS = 14, "shadows";
    /// An area light may be seen directly by the camera: one of its
    /// triangles faces the eye and is not wholly outside the view frustum
    /// (occlusion is not considered).
    EMITTER_SEEN = 15, "emitter-seen";
}

impl FeatureSet {
    /// No features.
    pub const EMPTY: FeatureSet = FeatureSet(0);

    /// All bits that this format version defines.
    pub fn known_bits() -> u64 {
        Self::ALL.iter().fold(0, |acc, (f, _)| acc | f.0)
    }

    /// Whether every feature of `other` is in `self`.
    pub const fn contains(self, other: FeatureSet) -> bool {
        self.0 & other.0 == other.0
    }

    /// Adds the features of `other`.
    pub fn insert(&mut self, other: FeatureSet) {
        self.0 |= other.0;
    }

    /// The display names of the features in the set, in bit order.
    pub fn names(self) -> Vec<&'static str> {
        Self::ALL
            .iter()
            .filter(|(f, _)| self.contains(*f))
            .map(|(_, n)| *n)
            .collect()
    }
}

impl std::ops::BitOr for FeatureSet {
    type Output = FeatureSet;
    fn bitor(self, rhs: FeatureSet) -> FeatureSet {
        FeatureSet(self.0 | rhs.0)
    }
}

impl std::fmt::Debug for FeatureSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{{{}}}", self.names().join(", "))
    }
}
