//! `kernel info`: a readable summary of a blob.

use crate::render::renderer_name;
use formats::{Blob, BsdfNode, Intersector, Light, Renderer, SectionKind};
use std::fmt::Write;
use std::path::Path;

fn v3(v: [f32; 3]) -> String {
    format!("({} {} {})", v[0], v[1], v[2])
}

fn bytes(n: u64) -> String {
    match n {
        n if n >= 10 << 20 => format!("{:.1} MiB", n as f64 / (1 << 20) as f64),
        n if n >= 10 << 10 => format!("{:.1} KiB", n as f64 / 1024.0),
        n => format!("{n} B"),
    }
}

fn material_kinds(m: &formats::Material) -> String {
    let mut kinds: Vec<&str> = m
        .nodes
        .iter()
        .map(|n| match n {
            BsdfNode::Diffuse { .. } => "diffuse",
            BsdfNode::Phong { .. } => "phong",
            BsdfNode::Sum(c) if c.is_empty() => "black",
            BsdfNode::Sum(_) => "sum",
            BsdfNode::NormalMap { .. } => "normal-map",
            BsdfNode::BumpMap { .. } => "bump-map",
        })
        .collect();
    kinds.sort_unstable();
    kinds.dedup();
    kinds.join(", ")
}

fn light(l: &Light) -> String {
    match l {
        Light::Point { position, power, attenuation } => {
            format!("point at {} power {} attenuation {}", v3(*position), v3(*power), v3(*attenuation))
        }
        Light::Spot { position, direction, power, cutoff_deg, sharpness, attenuation } => format!(
            "spot at {} toward {} power {} cutoff {cutoff_deg} deg sharpness {sharpness} attenuation {}",
            v3(*position),
            v3(*direction),
            v3(*power),
            v3(*attenuation)
        ),
        Light::Directional { direction, irradiance } => {
            format!("directional toward {} irradiance {}", v3(*direction), v3(*irradiance))
        }
        Light::Area { power, radiance, area, count, attenuation, .. } => format!(
            "area of {count} triangles, area {area}, power {} radiance {} attenuation {}",
            v3(*power),
            v3(*radiance),
            v3(*attenuation)
        ),
    }
}

/// The summary `kernel info` prints.
pub fn summary(path: &Path, blob: &Blob) -> String {
    let m = &blob.manifest;
    let mut s = String::new();
    let hash: String = blob
        .header
        .content_hash
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let features = blob.features.names();
    let _ = writeln!(s, "{}", path.display());
    let _ = writeln!(
        s,
        "  format       kiln blob version {}, {} bytes",
        blob.header.version, blob.header.file_len
    );
    let _ = writeln!(
        s,
        "  compiled     from {} by {}",
        m.source, m.compiler_version
    );
    let _ = writeln!(s, "  content hash {hash}");
    if m.inputs.is_empty() {
        let _ = writeln!(s, "  inputs       the scene file only");
    } else {
        let _ = writeln!(s, "  inputs       the scene file and");
        for f in &m.inputs {
            let h: String = f.hash[..8].iter().map(|b| format!("{b:02x}")).collect();
            let _ = writeln!(s, "    {} ({}, blake3 {h}...)", f.path, bytes(f.size));
        }
    }
    let _ = writeln!(
        s,
        "  features     {}",
        if features.is_empty() {
            "(none)".into()
        } else {
            features.join(", ")
        }
    );
    let _ = writeln!(s, "  sections");
    for e in &blob.sections {
        let name = SectionKind::from_u32(e.kind).map_or("?", |k| k.name());
        let records = if e.elem_size > 1 {
            format!(" ({} records)", e.len / e.elem_size as u64)
        } else {
            String::new()
        };
        let _ = writeln!(s, "    {name:<13}{:>12}{records}", bytes(e.len));
    }
    let st = &m.stats;
    let _ = writeln!(
        s,
        "  triangles    {} ({} degenerate dropped, {} instances, {} compile warnings)",
        blob.triangles.len(),
        st.degenerate_dropped,
        st.instances,
        st.warnings
    );
    let _ = writeln!(s, "  materials    {}", m.materials.len());
    for (i, mat) in m.materials.iter().enumerate() {
        let _ = writeln!(
            s,
            "    {i}: `{}` ({}, {} nodes)",
            mat.name,
            material_kinds(mat),
            mat.nodes.len()
        );
    }
    let _ = writeln!(s, "  lights       {}", m.lights.len());
    for (i, l) in m.lights.iter().enumerate() {
        let _ = writeln!(s, "    {i}: {}", light(l));
    }
    let _ = writeln!(
        s,
        "  textures     {} ({} texels)",
        m.textures.len(),
        blob.texels.len()
    );
    for (i, t) in m.textures.iter().enumerate() {
        let _ = writeln!(
            s,
            "    {i}: `{}` {}x{} {:?} {} {:?}",
            t.name,
            t.width,
            t.height,
            t.filter,
            if t.repeat { "repeat" } else { "clamp" },
            t.color_space
        );
    }
    let c = &m.camera;
    let _ = writeln!(
        s,
        "  camera       {}x{}, fov {} deg, eye {}, forward {}, up {}",
        c.width,
        c.height,
        c.fov_y_deg,
        v3(c.eye),
        v3(c.forward),
        v3(c.up)
    );
    let renderer = match m.renderer {
        Renderer::Raycasting => "raycasting".to_string(),
        Renderer::RecursiveRaytracing {
            max_depth,
            samples_per_pixel,
        } => {
            format!(
                "{} (maxDepth {max_depth}, {samples_per_pixel} spp)",
                renderer_name(&m.renderer)
            )
        }
        Renderer::Pathtracing {
            samples_per_pixel,
            direct_only,
        } => {
            format!(
                "{} ({samples_per_pixel} spp, directOnly {direct_only})",
                renderer_name(&m.renderer)
            )
        }
    };
    let _ = writeln!(s, "  renderer     {renderer}");
    let intersector = match m.intersector {
        Intersector::Linear => "linear",
        Intersector::Bvh if blob.triangles.is_empty() => "bvh (no triangles, no BVH)",
        Intersector::Bvh => "bvh",
    };
    let _ = writeln!(s, "  intersector  {intersector}");
    if !blob.bvh_nodes.is_empty() {
        bvh_line(&mut s, "bvh ", &formats::blob::bvh_stats(blob.bvh_nodes));
    }
    if !blob.bvh4_nodes.is_empty() {
        bvh_line(&mut s, "bvh4", &formats::blob::bvh4_stats(blob.bvh4_nodes));
    }
    if !blob.bvh4q_nodes.is_empty() {
        let _ = writeln!(
            s,
            "  bvh4q        {} quantised nodes ({})",
            blob.bvh4q_nodes.len(),
            bytes(std::mem::size_of_val(blob.bvh4q_nodes) as u64),
        );
    }
    if !blob.bvh8q_nodes.is_empty() {
        bvh_line(
            &mut s,
            "bvh8q",
            &formats::blob::bvh8q_stats(blob.bvh8q_nodes),
        );
    }
    let b = &m.bounds;
    if b.min.iter().zip(&b.max).any(|(lo, hi)| lo > hi) {
        let _ = writeln!(s, "  bounds       (empty)");
    } else {
        let _ = writeln!(s, "  bounds       {} - {}", v3(b.min), v3(b.max));
    }
    s
}

/// One `kernel info` line describing a BVH section.
fn bvh_line(s: &mut String, label: &str, b: &formats::blob::BvhStats) {
    let _ = writeln!(
        s,
        "  {label:<13}{} nodes ({}), {} leaves of up to {} triangles, max depth {}, SAH cost {:.2}",
        b.nodes,
        bytes(b.bytes),
        b.leaves,
        b.max_leaf,
        b.max_depth,
        b.sah_cost
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;

    #[test]
    fn summary_names_everything() {
        let bytes = testutil::quad_with_point_light().finish();
        let buf = formats::AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let s = summary(Path::new("scene.bin"), &blob);
        let version = format!("kiln blob version {}", formats::VERSION);
        for want in [
            "scene.bin",
            &version,
            "0707070707",
            "diffuse, point-light",
            "triangles    2",
            "manifest",
            "0: `default` (diffuse, 1 nodes)",
            "point at (0 0 5) power (100 100 100)",
            "33x33, fov 60 deg",
            "renderer     raycasting",
            "intersector  linear",
            "bounds       (-2 -2 0) - (2 2 0)",
        ] {
            assert!(s.contains(want), "missing {want:?} in\n{s}");
        }
        assert!(!s.contains("  bvh  "), "{s}");
    }

    #[test]
    fn summary_describes_the_bvh() {
        let mut b = testutil::quad_with_point_light();
        b.bvh = true;
        let bytes = b.finish();
        let buf = formats::AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let s = summary(Path::new("scene.bin"), &blob);
        // Two triangles, one per leaf under a root.
        for want in [
            "intersector  bvh\n",
            "bvh          3 nodes (96 B), 2 leaves of up to 1 triangles, max depth 1, SAH cost",
        ] {
            assert!(s.contains(want), "missing {want:?} in\n{s}");
        }
    }
}
