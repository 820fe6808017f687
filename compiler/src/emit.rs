//! Stage 7: the baked scene to a blob. Materials are flattened into the
//! manifest's children-first arenas (shared sub-materials written once),
//! textures are deduplicated by (file, filter, repeat, colour space) and
//! their texels by (file, usage), lights get their emitter CDFs.

use crate::assets::{TextureImage, Usage};
use crate::bake::{Baked, MatKey};
use crate::diag::{Diagnostic, Diagnostics};
use crate::ir::*;
use crate::resolve::DEFAULT_DIFFUSE_ALBEDO;
use formats::{
    BsdfNode, ColorSource, ColorSpace, EmitterTri, Light, Material, ScalarSource, Texel,
    TextureDesc, TriInfo, NO_LIGHT,
};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Everything `emit` produces for the manifest and sections.
pub struct Emitted {
    pub materials: Vec<Material>,
    pub textures: Vec<TextureDesc>,
    pub lights: Vec<Light>,
    pub tri_info: Vec<TriInfo>,
    pub emitter_tris: Vec<EmitterTri>,
    pub texels: Vec<Texel>,
}

/// Image data for each texture use, loaded by the assets stage.
pub type Images = HashMap<(PathBuf, Usage), Arc<TextureImage>>;

pub fn usage_of(space: ColorSpace) -> Usage {
    match space {
        ColorSpace::Srgb => Usage::Albedo,
        ColorSpace::Linear => Usage::Data,
    }
}

/// Builds manifest materials, textures, lights and per-triangle info.
pub fn emit(ir: &Ir, baked: &Baked, images: &Images, diags: &mut Diagnostics) -> Emitted {
    let mut e = Emitter {
        ir,
        images,
        materials: Vec::new(),
        mat_index: HashMap::new(),
        textures: Vec::new(),
        tex_index: HashMap::new(),
        texels: Vec::new(),
        texel_offset: HashMap::new(),
        diags,
    };
    let mut tri_info = Vec::with_capacity(baked.keys.len());
    let mut last: Option<(MatKey, u32)> = None;
    for (source, &(key, light)) in (0u32..).zip(&baked.keys) {
        let m = match last {
            Some((k, m)) if k == key => m,
            _ => {
                let m = e.material(key);
                last = Some((key, m));
                m
            }
        };
        tri_info.push(TriInfo {
            material: m,
            light,
            source,
        });
    }
    let (lights, emitter_tris) = lights(ir, baked, &tri_info, e.diags);
    Emitted {
        materials: std::mem::take(&mut e.materials),
        textures: std::mem::take(&mut e.textures),
        texels: std::mem::take(&mut e.texels),
        lights,
        tri_info,
        emitter_tris,
    }
}

struct Emitter<'a, 'd> {
    ir: &'a Ir,
    images: &'a Images,
    materials: Vec<Material>,
    mat_index: HashMap<MatKey, u32>,
    textures: Vec<TextureDesc>,
    tex_index: HashMap<(PathBuf, formats::Filter, bool, ColorSpace), u32>,
    texels: Vec<Texel>,
    texel_offset: HashMap<(PathBuf, Usage), u64>,
    diags: &'d mut Diagnostics,
}

/// One manifest material being flattened.
struct Flat {
    nodes: Vec<BsdfNode>,
    memo: HashMap<(u8, u32), u32>,
}

impl Flat {
    fn push(&mut self, n: BsdfNode) -> u32 {
        self.nodes.push(n);
        (self.nodes.len() - 1) as u32
    }
}

impl Emitter<'_, '_> {
    /// The manifest index of a material, flattening it on first use.
    fn material(&mut self, key: MatKey) -> u32 {
        if let Some(&i) = self.mat_index.get(&key) {
            return i;
        }
        let mut flat = Flat {
            nodes: Vec::new(),
            memo: HashMap::new(),
        };
        let (name, root) = match key {
            MatKey::Default => (
                "default (diffuse 0.5)".to_string(),
                flat.push(BsdfNode::Diffuse {
                    albedo: ColorSource::Const([DEFAULT_DIFFUSE_ALBEDO as f32; 3]),
                }),
            ),
            MatKey::Null => (
                "none (area light reflects nothing)".to_string(),
                flat.push(BsdfNode::Sum(Vec::new())),
            ),
            MatKey::Bound(h) => {
                let m = &self.ir.materials[h];
                let name =
                    m.id.clone()
                        .unwrap_or_else(|| format!("anonymous material {}", h.index()));
                let root = self.flatten_material(h, &mut flat);
                let gain = self.max_albedo(&self.ir.materials[h].items);
                if gain > 1.0 + 1e-9 && lobe_count(self.ir, &self.ir.materials[h].items) > 1 {
                    self.diags.push(
                        Diagnostic::warning(format!("the lobes of material `{name}` can reflect up to {:.3} of the light they receive (energy gain)", gain))
                            .at(m.span, "albedos sum above 1")
                            .help("a material is the sum of its children; scale their albedos so they add up to at most 1"),
                    );
                }
                (name, root)
            }
        };
        let i = self.materials.len() as u32;
        self.materials.push(Material {
            name,
            nodes: flat.nodes,
            root,
        });
        self.mat_index.insert(key, i);
        i
    }

    fn flatten_material(&mut self, h: Handle<MaterialIr>, flat: &mut Flat) -> u32 {
        if let Some(&i) = flat.memo.get(&(0, h.index() as u32)) {
            return i;
        }
        let items = &self.ir.materials[h].items;
        let i = self.flatten_items(items, flat);
        flat.memo.insert((0, h.index() as u32), i);
        i
    }

    fn flatten_items(&mut self, items: &[BsdfIr], flat: &mut Flat) -> u32 {
        let children: Vec<u32> = items.iter().map(|it| self.flatten_item(it, flat)).collect();
        if children.len() == 1 {
            children[0]
        } else {
            flat.push(BsdfNode::Sum(children))
        }
    }

    fn flatten_item(&mut self, item: &BsdfIr, flat: &mut Flat) -> u32 {
        match item {
            BsdfIr::Diffuse(h) => {
                if let Some(&i) = flat.memo.get(&(1, h.index() as u32)) {
                    return i;
                }
                let albedo = self.color(self.ir.diffuse[*h].albedo);
                let i = flat.push(BsdfNode::Diffuse { albedo });
                flat.memo.insert((1, h.index() as u32), i);
                i
            }
            BsdfIr::Phong(h) => {
                if let Some(&i) = flat.memo.get(&(2, h.index() as u32)) {
                    return i;
                }
                let p = &self.ir.phong[*h];
                let albedo = self.color(p.albedo);
                let sharpness = match p.sharpness {
                    ScalarIr::Const(v) => ScalarSource::Const(v as f32),
                    ScalarIr::Texture {
                        texture,
                        channel,
                        scale,
                    } => ScalarSource::Texture {
                        texture: self.texture(texture),
                        channel,
                        scale: scale as f32,
                    },
                };
                let i = flat.push(BsdfNode::Phong { albedo, sharpness });
                flat.memo.insert((2, h.index() as u32), i);
                i
            }
            BsdfIr::Material(h) => self.flatten_material(*h, flat),
            BsdfIr::Frame { frame, items, .. } => {
                let inner = self.flatten_items(items, flat);
                match frame {
                    FrameIr::NormalMap { texture } => {
                        let texture = self.texture(*texture);
                        flat.push(BsdfNode::NormalMap { texture, inner })
                    }
                    FrameIr::BumpMap {
                        texture,
                        scale,
                        channel,
                    } => {
                        let texture = self.texture(*texture);
                        flat.push(BsdfNode::BumpMap {
                            texture,
                            scale: *scale as f32,
                            channel: *channel,
                            inner,
                        })
                    }
                }
            }
        }
    }

    fn color(&mut self, c: ColorIr) -> ColorSource {
        match c {
            ColorIr::Const(v) => ColorSource::Const(v.as_vec3().to_array()),
            ColorIr::Texture(t) => ColorSource::Texture {
                texture: self.texture(t),
            },
        }
    }

    /// The manifest index of a texture use, writing its texels on first use.
    fn texture(&mut self, h: Handle<TextureIr>) -> u32 {
        let t = &self.ir.textures[h];
        let key = (t.path.clone(), t.filter, t.repeat, t.color_space);
        if let Some(&i) = self.tex_index.get(&key) {
            return i;
        }
        let usage = usage_of(t.color_space);
        // The assets stage loaded every used texture; a missing one was
        // reported there and no blob is written.
        let img = self.images.get(&(t.path.clone(), usage));
        let (width, height) = img.map_or((1, 1), |i| (i.width, i.height));
        let first_texel = match self.texel_offset.get(&(t.path.clone(), usage)) {
            Some(&o) => o,
            None => {
                let o = self.texels.len() as u64;
                match img {
                    Some(i) => self
                        .texels
                        .extend(i.texels.iter().map(|&rgba| Texel { rgba })),
                    None => self.texels.push(Texel { rgba: [0.0; 4] }),
                }
                self.texel_offset.insert((t.path.clone(), usage), o);
                o
            }
        };
        let i = self.textures.len() as u32;
        self.textures.push(TextureDesc {
            name: t.name.clone(),
            width,
            height,
            filter: t.filter,
            repeat: t.repeat,
            color_space: t.color_space,
            first_texel,
        });
        self.tex_index.insert(key, i);
        i
    }

    /// Largest total albedo (over channels) the items can reach; a texture
    /// counts as up to 1.
    fn max_albedo(&self, items: &[BsdfIr]) -> f64 {
        let c = |c: &ColorIr| match c {
            ColorIr::Const(v) => v.max_element(),
            ColorIr::Texture(_) => 1.0,
        };
        items
            .iter()
            .map(|it| match it {
                BsdfIr::Diffuse(h) => c(&self.ir.diffuse[*h].albedo),
                BsdfIr::Phong(h) => c(&self.ir.phong[*h].albedo),
                BsdfIr::Material(h) => self.max_albedo(&self.ir.materials[*h].items),
                BsdfIr::Frame { items, .. } => self.max_albedo(items),
            })
            .sum()
    }
}

fn lobe_count(ir: &Ir, items: &[BsdfIr]) -> usize {
    items
        .iter()
        .map(|it| match it {
            BsdfIr::Diffuse(_) | BsdfIr::Phong(_) => 1,
            BsdfIr::Material(h) => lobe_count(ir, &ir.materials[*h].items),
            BsdfIr::Frame { items, .. } => lobe_count(ir, items),
        })
        .sum()
}

/// Manifest lights and the emitter CDF section.
fn lights(
    ir: &Ir,
    baked: &Baked,
    tri_info: &[TriInfo],
    diags: &mut Diagnostics,
) -> (Vec<Light>, Vec<EmitterTri>) {
    let f3 = |v: glam::DVec3| v.as_vec3().to_array();
    // Triangles of each area light, in order.
    let mut per_light: Vec<Vec<u32>> = vec![Vec::new(); ir.lights.len()];
    for (i, t) in tri_info.iter().enumerate() {
        if t.light != NO_LIGHT {
            per_light[t.light as usize].push(i as u32);
        }
    }
    let mut out = Vec::new();
    let mut emitters = Vec::new();
    for (li, l) in ir.lights.iter().enumerate() {
        out.push(match *l {
            LightIr::Point {
                position,
                power,
                attenuation,
                ..
            } => Light::Point {
                position: f3(position),
                power: f3(power),
                attenuation: f3(attenuation),
            },
            LightIr::Spot {
                position,
                direction,
                power,
                cutoff,
                sharpness,
                attenuation,
                ..
            } => Light::Spot {
                position: f3(position),
                direction: f3(direction),
                power: f3(power),
                cutoff_deg: cutoff as f32,
                sharpness: sharpness as f32,
                attenuation: f3(attenuation),
            },
            LightIr::Directional {
                direction, power, ..
            } => Light::Directional {
                direction: f3(direction),
                irradiance: f3(power),
            },
            LightIr::Area {
                power,
                attenuation,
                span,
                ..
            } => {
                let tris = &per_light[li];
                let areas: Vec<f64> = tris
                    .iter()
                    .map(|&t| {
                        let v = baked.triangles[t as usize]
                            .v
                            .map(|p| glam::DVec3::from(p.map(f64::from)));
                        0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length()
                    })
                    .collect();
                let total: f64 = areas.iter().sum();
                if tris.is_empty() || total.is_nan() || total <= 0.0 {
                    diags.push(
                        Diagnostic::error("this area light's geometry has no area")
                            .at(span, "no emitting surface")
                            .help("give the light at least one triangle of non-zero area"),
                    );
                }
                let first = emitters.len() as u32;
                let mut acc = 0.0;
                for (k, (&t, a)) in tris.iter().zip(&areas).enumerate() {
                    acc += a;
                    let cdf = if k + 1 == tris.len() {
                        1.0
                    } else {
                        (acc / total) as f32
                    };
                    emitters.push(EmitterTri { triangle: t, cdf });
                }
                let radiance = power / (std::f64::consts::PI * total.max(f64::MIN_POSITIVE));
                Light::Area {
                    power: f3(power),
                    attenuation: f3(attenuation),
                    radiance: f3(radiance),
                    area: total as f32,
                    first,
                    count: tris.len() as u32,
                }
            }
        });
    }
    (out, emitters)
}
