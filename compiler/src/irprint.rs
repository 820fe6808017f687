//! `scenec --emit ir`: the compiled scene in a stable, readable text form
//! (the subject of the IR snapshots). Numbers are printed in their shortest
//! round-trip form, with values within 1e-6 of 0 (and `-0`) as `0`.

use crate::bake::{Baked, MatKey};
use formats::{BsdfNode, ColorSource, Light, Manifest, Material, Renderer, ScalarSource};
use std::fmt::Write;

/// Geometry of an instance is listed triangle by triangle up to this many.
const LIST_TRIANGLES: usize = 16;

pub fn num(x: f32) -> String {
    // Shortest round-trip form; values within 1e-6 of 0 print as 0.
    if x.abs() < 1e-6 {
        "0".into()
    } else {
        format!("{x}")
    }
}

fn v3(v: [f32; 3]) -> String {
    format!("({} {} {})", num(v[0]), num(v[1]), num(v[2]))
}

fn v2(v: [f32; 2]) -> String {
    format!("({} {})", num(v[0]), num(v[1]))
}

pub fn print(
    m: &Manifest,
    baked: &Baked,
    features: &formats::FeatureSet,
    mat_of: &dyn Fn(MatKey) -> u32,
    bvh: Option<&formats::blob::BvhStats>,
) -> String {
    let mut o = String::new();
    let c = &m.camera;
    let _ = writeln!(
        o,
        "features: {}",
        if features.names().is_empty() {
            "(none)".into()
        } else {
            features.names().join(", ")
        }
    );
    let _ = writeln!(
        o,
        "camera: eye {} forward {} right {} up {} fov {} size {}x{}",
        v3(c.eye),
        v3(c.forward),
        v3(c.right),
        v3(c.up),
        num(c.fov_y_deg),
        c.width,
        c.height
    );
    let _ = writeln!(
        o,
        "renderer: {}",
        match m.renderer {
            Renderer::Raycasting => "raycasting".to_string(),
            Renderer::RecursiveRaytracing {
                max_depth,
                samples_per_pixel,
            } => format!(
                "recursiveRaytracing maxDepth={max_depth} samplesPerPixel={samples_per_pixel}"
            ),
            Renderer::Pathtracing {
                samples_per_pixel,
                direct_only,
            } =>
                format!("pathtracing samplesPerPixel={samples_per_pixel} directOnly={direct_only}"),
        }
    );
    let _ = writeln!(o, "intersector: {:?}", m.intersector);
    let _ = writeln!(o, "materials: {}", m.materials.len());
    for (i, mat) in m.materials.iter().enumerate() {
        let _ = writeln!(o, "  m{i} `{}` = {}", mat.name, bsdf(mat, mat.root));
    }
    let _ = writeln!(o, "textures: {}", m.textures.len());
    for (i, t) in m.textures.iter().enumerate() {
        let _ = writeln!(
            o,
            "  t{i} `{}` {}x{} {:?} {} {:?} texels@{}",
            t.name,
            t.width,
            t.height,
            t.filter,
            if t.repeat { "repeat" } else { "clamp" },
            t.color_space,
            t.first_texel
        );
    }
    let _ = writeln!(o, "lights: {}", m.lights.len());
    for (i, l) in m.lights.iter().enumerate() {
        let s = match l {
            Light::Point {
                position,
                power,
                attenuation,
            } => format!(
                "point position {} power {} attenuation {}",
                v3(*position),
                v3(*power),
                v3(*attenuation)
            ),
            Light::Spot {
                position,
                direction,
                power,
                cutoff_deg,
                sharpness,
                attenuation,
            } => format!(
                "spot position {} direction {} power {} cutoff {} sharpness {} attenuation {}",
                v3(*position),
                v3(*direction),
                v3(*power),
                num(*cutoff_deg),
                num(*sharpness),
                v3(*attenuation)
            ),
            Light::Directional {
                direction,
                irradiance,
            } => format!(
                "directional direction {} irradiance {}",
                v3(*direction),
                v3(*irradiance)
            ),
            Light::Area {
                power,
                attenuation,
                radiance,
                area,
                first,
                count,
            } => format!(
                "area power {} attenuation {} area {} radiance {} emitters {}..{}",
                v3(*power),
                v3(*attenuation),
                num(*area),
                v3(*radiance),
                first,
                first + count
            ),
        };
        let _ = writeln!(o, "  l{i} {s}");
    }
    let _ = writeln!(o, "instances: {}", baked.instances.len());
    for (i, inst) in baked.instances.iter().enumerate() {
        let w = inst.world.to_cols_array();
        let is_identity = inst.world == glam::DMat4::IDENTITY;
        let _ = writeln!(
            o,
            "  i{i} {} material m{}{} triangles {}..{}",
            inst.path,
            mat_of(inst.material),
            inst.light.map_or(String::new(), |l| format!(" light l{l}")),
            inst.first,
            inst.first + inst.count
        );
        if !is_identity {
            // Row-major, so it reads as the matrix.
            let r = |k: usize| {
                format!(
                    "[{} {} {} {}]",
                    num(w[k] as f32),
                    num(w[4 + k] as f32),
                    num(w[8 + k] as f32),
                    num(w[12 + k] as f32)
                )
            };
            let _ = writeln!(o, "     world {} {} {} {}", r(0), r(1), r(2), r(3));
        }
        if inst.count <= LIST_TRIANGLES {
            for t in inst.first..inst.first + inst.count {
                let tri = &baked.triangles[t];
                let sh = &baked.shading[t];
                let mut line = format!("     {} {} {}", v3(tri.v[0]), v3(tri.v[1]), v3(tri.v[2]));
                if sh.flags & formats::SHADING_HAS_NORMALS != 0 {
                    let _ = write!(line, " n {} {} {}", v3(sh.n[0]), v3(sh.n[1]), v3(sh.n[2]));
                }
                if sh.flags & formats::SHADING_HAS_UVS != 0 {
                    let _ = write!(
                        line,
                        " t {} {} {}",
                        v2(sh.uv[0]),
                        v2(sh.uv[1]),
                        v2(sh.uv[2])
                    );
                }
                let _ = writeln!(o, "{line}");
            }
        } else {
            let bytes: &[u8] =
                bytemuck::cast_slice(&baked.triangles[inst.first..inst.first + inst.count]);
            let _ = writeln!(
                o,
                "     geometry blake3 {}",
                &blake3::hash(bytes).to_hex()[..16]
            );
        }
    }
    let b = &m.bounds;
    let _ = writeln!(
        o,
        "geometry: {} triangles, {} zero-area dropped, bounds {} .. {}",
        m.stats.triangles,
        m.stats.degenerate_dropped,
        v3(b.min),
        v3(b.max)
    );
    if let Some(s) = bvh.filter(|s| s.nodes > 0) {
        let _ = writeln!(
            o,
            "bvh: {} nodes, {} leaves, depth {}, SAH cost {:.2}",
            s.nodes, s.leaves, s.max_depth, s.sah_cost
        );
    }
    o
}

fn color(c: &ColorSource) -> String {
    match c {
        ColorSource::Const(v) => v3(*v),
        ColorSource::Texture { texture } => format!("t{texture}"),
    }
}

fn bsdf(m: &Material, i: u32) -> String {
    match &m.nodes[i as usize] {
        BsdfNode::Diffuse { albedo } => format!("diffuse(albedo {})", color(albedo)),
        BsdfNode::Phong { albedo, sharpness } => format!(
            "phong(albedo {}, sharpness {})",
            color(albedo),
            match sharpness {
                ScalarSource::Const(s) => num(*s),
                ScalarSource::Texture {
                    texture,
                    channel,
                    scale,
                } => format!("t{texture}[{channel}] * {}", num(*scale)),
            }
        ),
        BsdfNode::Sum(c) if c.is_empty() => "nothing".into(),
        BsdfNode::Sum(c) => format!(
            "sum({})",
            c.iter().map(|&k| bsdf(m, k)).collect::<Vec<_>>().join(", ")
        ),
        BsdfNode::NormalMap { texture, inner } => {
            format!("normalMap(t{texture}, {})", bsdf(m, *inner))
        }
        BsdfNode::BumpMap {
            texture,
            scale,
            channel,
            inner,
        } => {
            format!(
                "bumpMap(t{texture}[{channel}] * {}, {})",
                num(*scale),
                bsdf(m, *inner)
            )
        }
    }
}
