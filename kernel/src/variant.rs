//! Code specialised to a scene's features (DESIGN "Specialisation").
//!
//! The compiler's `analyse` stage stores the scene's [`FeatureSet`] in the
//! blob header. Shading, light sampling and the renderers are generic over
//! a [`Variant`], whose constants say which features its code handles;
//! every branch on a feature the variant lacks is removed when the generic
//! code is monomorphised, and so is the work behind it (texture
//! coordinates and their derivatives, shading-normal interpolation, normal
//! and bump map chains, lobe selection and mixture densities of sums,
//! phong lobes, multiple importance sampling where no area light exists).
//!
//! [`pick`] chooses the narrowest variant that handles every feature of the
//! scene; `--stats` names it, and `--variant general` forces the fully
//! general one (for benchmarks). The images agree within noise, not bit
//! for bit: the specialised code rounds differently (a diffuse lobe's
//! sampling weight is its albedo exactly), and a different last bit can
//! flip a Russian roulette decision and so change a path.

use formats::FeatureSet;

/// A set of features compiled into the render code.
pub trait Variant: Copy + Default + Send + Sync + 'static {
    /// The name `--stats` prints.
    const NAME: &'static str;
    /// The features this variant's code handles.
    const HANDLES: FeatureSet;

    const PHONG: bool = Self::HANDLES.contains(FeatureSet::PHONG);
    const SUM: bool = Self::HANDLES.contains(FeatureSet::SUM);
    const TEXTURE: bool = Self::HANDLES.contains(FeatureSet::TEXTURE);
    const NORMAL_MAP: bool = Self::HANDLES.contains(FeatureSet::NORMAL_MAP);
    const BUMP_MAP: bool = Self::HANDLES.contains(FeatureSet::BUMP_MAP);
    const MAPS: bool = Self::NORMAL_MAP || Self::BUMP_MAP;
    const SHADING_NORMALS: bool = Self::HANDLES.contains(FeatureSet::SHADING_NORMALS);
    /// Texture coordinates are needed (textures or maps).
    const UVS: bool = Self::TEXTURE || Self::MAPS;
    const AREA_LIGHT: bool = Self::HANDLES.contains(FeatureSet::AREA_LIGHT);
    /// Every material is one diffuse lobe (or nothing).
    const SINGLE_DIFFUSE: bool = !Self::PHONG && !Self::SUM;
}

/// Features no variant needs to specialise on: they only say which
/// branches of a `match` are taken, or are handled outside shading.
const ALWAYS: FeatureSet = FeatureSet(
    FeatureSet::DIFFUSE.0
        | FeatureSet::NULL_MATERIAL.0
        | FeatureSet::POINT_LIGHT.0
        | FeatureSet::SPOT_LIGHT.0
        | FeatureSet::DIRECTIONAL_LIGHT.0
        | FeatureSet::BVH.0
        | FeatureSet::UVS.0
        // Decided at run time (`Lights::shadows`), or not used by the kernel.
        | FeatureSet::SHADOWS.0
        | FeatureSet::EMITTER_SEEN.0,
);

macro_rules! variants {
    ($($(#[$doc:meta])* $ty:ident = $name:literal, $handles:expr;)*) => {
        $(
            $(#[$doc])*
            #[derive(Clone, Copy, Debug, Default)]
            pub struct $ty;
            impl Variant for $ty {
                const NAME: &'static str = $name;
                const HANDLES: FeatureSet = FeatureSet(ALWAYS.0 | $handles.0);
            }
        )*
        /// The variants, narrowest first.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum VariantId { $($ty),* }
        impl VariantId {
            pub const ALL: &'static [VariantId] = &[$(VariantId::$ty),*];
            pub fn name(self) -> &'static str {
                match self { $(VariantId::$ty => $ty::NAME),* }
            }
            pub fn handles(self) -> FeatureSet {
                match self { $(VariantId::$ty => $ty::HANDLES),* }
            }
        }
    };
}

variants! {
    /// Diffuse lobes only, flat shaded, delta lights.
    DiffuseDelta = "diffuse+delta-lights", FeatureSet::EMPTY;
    /// Diffuse lobes only, flat shaded, with area lights (MIS).
    Diffuse = "diffuse", FeatureSet::AREA_LIGHT;
    /// Diffuse and phong lobes and their sums, shading normals, any light;
    /// no textures or maps.
    Glossy = "glossy", FeatureSet(
        FeatureSet::PHONG.0 | FeatureSet::SUM.0 | FeatureSet::SHADING_NORMALS.0 | FeatureSet::AREA_LIGHT.0
    );
    /// Everything the format can express.
    General = "general", FeatureSet(u64::MAX);
}

/// Runs `$body` with the type alias `$v` bound to the variant `$id` names:
/// one monomorphised copy of `$body` per variant.
#[macro_export]
macro_rules! with_variant {
    ($id:expr, $v:ident => $body:expr) => {
        match $id {
            $crate::variant::VariantId::DiffuseDelta => {
                type $v = $crate::variant::DiffuseDelta;
                $body
            }
            $crate::variant::VariantId::Diffuse => {
                type $v = $crate::variant::Diffuse;
                $body
            }
            $crate::variant::VariantId::Glossy => {
                type $v = $crate::variant::Glossy;
                $body
            }
            $crate::variant::VariantId::General => {
                type $v = $crate::variant::General;
                $body
            }
        }
    };
}

/// The narrowest variant whose code handles every feature in `features`.
pub fn pick(features: FeatureSet) -> VariantId {
    VariantId::ALL
        .iter()
        .copied()
        .find(|v| v.handles().contains(features))
        .unwrap_or(VariantId::General)
}

/// A variant by its name (for `--variant`).
pub fn by_name(name: &str) -> Option<VariantId> {
    VariantId::ALL.iter().copied().find(|v| v.name() == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_narrowest_variant_is_picked() {
        let f = |fs: &[FeatureSet]| fs.iter().fold(FeatureSet::EMPTY, |a, b| a | *b);
        assert_eq!(
            pick(f(&[
                FeatureSet::DIFFUSE,
                FeatureSet::POINT_LIGHT,
                FeatureSet::BVH
            ])),
            VariantId::DiffuseDelta
        );
        assert_eq!(
            pick(f(&[FeatureSet::DIFFUSE, FeatureSet::AREA_LIGHT])),
            VariantId::Diffuse
        );
        assert_eq!(
            pick(f(&[
                FeatureSet::PHONG,
                FeatureSet::SUM,
                FeatureSet::SPOT_LIGHT
            ])),
            VariantId::Glossy
        );
        assert_eq!(
            pick(f(&[FeatureSet::DIFFUSE, FeatureSet::TEXTURE])),
            VariantId::General
        );
        assert_eq!(pick(FeatureSet(u64::MAX)), VariantId::General);
        assert_eq!(by_name("general"), Some(VariantId::General));
        assert_eq!(by_name("nope"), None);
        // Every variant handles the features that need no specialisation.
        for v in VariantId::ALL {
            assert!(v.handles().contains(ALWAYS));
        }
    }
}
