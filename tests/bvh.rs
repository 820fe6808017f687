//! The compiler's BVH end to end: every compiled scene with intersector
//! `bvh` carries a valid tree over its triangles in leaf order, moving the
//! triangles into leaf order loses or changes no record, the kernel's BVH
//! traversal gives the same closest hit as the linear test, and crafted
//! trees are rejected at load. (That the tree and the whole blob do not
//! depend on the thread count is tested in `compiler/src/accel.rs`, where
//! rayon is at hand.)

use formats::{
    AlignedBuf, Blob, BlobError, BlobWriter, BvhNode, FeatureSet, Intersector, SectionKind,
    Triangle,
};
use glam::Vec3;
use kernel::geometry::{BvhIntersector, Intersector as _, LinearIntersector, Ray};
use kiln_tests::{compile, compile_text, xml_files};
use std::fmt::Write;
use std::path::Path;

fn with_blob<R>(out: &scenec::Output, f: impl FnOnce(&Blob) -> R) -> R {
    let buf = AlignedBuf::new(&out.blob);
    let blob = Blob::parse(buf.as_bytes()).expect("the compiler writes valid blobs");
    f(&blob)
}

fn parse(bytes: &[u8]) -> Result<(), BlobError> {
    let buf = AlignedBuf::new(bytes);
    Blob::parse(buf.as_bytes()).map(|_| ())
}

/// xorshift64*: seeded test data.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn uniform(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn vec(&mut self) -> Vec3 {
        Vec3::new(self.uniform(), self.uniform(), self.uniform())
    }
}

/// The files of `scenes/assets`, as extra files for `compile_text`.
fn assets() -> Vec<(String, Vec<u8>)> {
    std::fs::read_dir("scenes/assets")
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .map(|p| {
            (
                format!("assets/{}", p.file_name().unwrap().to_string_lossy()),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

/// An example scene compiled with the given intersector (its own
/// `<intersector>` element, if any, replaced).
fn compile_scene_as(path: &str, intersector: &str) -> scenec::Output {
    let mut xml = std::fs::read_to_string(path).unwrap();
    if let Some(at) = xml.find("<intersector") {
        let end = at + xml[at..].find("/>").unwrap() + 2;
        xml.replace_range(at..end, "");
    }
    let at = xml.find("\n<scene>").unwrap() + "\n<scene>".len();
    xml.insert_str(at, &format!("<intersector type=\"{intersector}\"/>"));
    let extra = assets();
    let extra: Vec<(&str, &[u8])> = extra
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    let (d, out) = compile_text(&xml, &extra);
    out.unwrap_or_else(|| panic!("{path} should compile:\n{d}"))
}

/// A triangle soup as an OBJ: clusters of triangles of very different sizes
/// around `offset`, some repeated exactly (ties between triangles).
fn soup_obj(rng: &mut Rng, n: usize, scale: f32, offset: f32) -> String {
    let mut obj = String::new();
    let mut k = 0;
    while k < n {
        let c = rng.vec() * scale + Vec3::splat(offset);
        let size = scale * [0.002, 0.02, 0.2][(rng.next() % 3) as usize];
        let copies = if rng.next().is_multiple_of(10) { 2 } else { 1 };
        let v: [Vec3; 3] = std::array::from_fn(|_| c + (rng.vec() - 0.5) * size);
        for _ in 0..copies {
            for p in v {
                let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
            }
            let _ = writeln!(obj, "f {} {} {}", 3 * k + 1, 3 * k + 2, 3 * k + 3);
            k += 1;
        }
    }
    obj
}

fn compile_soup(
    rng: &mut Rng,
    n: usize,
    scale: f32,
    offset: f32,
    intersector: &str,
) -> scenec::Output {
    let obj = soup_obj(rng, n, scale, offset);
    let xml = format!(
        r#"<scene><intersector type="{intersector}"/><triangleMesh filename="soup.obj"/></scene>"#
    );
    let (d, out) = compile_text(&xml, &[("soup.obj", obj.as_bytes())]);
    out.unwrap_or_else(|| panic!("the soup should compile:\n{d}"))
}

#[test]
fn every_compiled_scene_has_a_valid_bvh_in_leaf_order() {
    let mut with_bvh = 0;
    for f in xml_files("scenes")
        .into_iter()
        .chain(xml_files("tests/in/ok"))
    {
        let (d, out) = compile(&f);
        let out = out.unwrap_or_else(|| panic!("{} should compile:\n{d}", f.display()));
        with_blob(&out, |b| {
            let name = f.display();
            let nodes = b.bvh_nodes;
            if b.manifest.intersector == Intersector::Linear || b.triangles.is_empty() {
                assert!(nodes.is_empty(), "{name}: unexpected BVH");
                assert!(!out.ir_text.contains("\nbvh: "), "{name}");
                return;
            }
            with_bvh += 1;
            scenec::accel::check(nodes, b.triangles).unwrap_or_else(|e| panic!("{name}: {e}"));
            let s = formats::blob::bvh_stats(nodes);
            assert!(s.max_leaf as usize <= scenec::accel::MAX_LEAF);
            let line = format!(
                "\nbvh: {} nodes, {} leaves, depth {}, SAH cost {:.2}\n",
                s.nodes, s.leaves, s.max_depth, s.sah_cost
            );
            assert!(out.ir_text.contains(&line), "{name}: no {line:?} in IR");
        });
    }
    assert!(with_bvh >= 20, "only {with_bvh} scenes with a BVH");
}

/// A triangle's records as bit patterns, for comparing multisets.
type Record = (Vec<u32>, Vec<u32>, (u32, u32));

fn record(b: &Blob, i: usize) -> Record {
    let s = &b.shading[i];
    let bits = |v: &mut dyn Iterator<Item = f32>| v.map(f32::to_bits).collect::<Vec<_>>();
    let mut shading = bits(&mut s.n.iter().flatten().chain(s.uv.iter().flatten()).copied());
    shading.push(s.flags);
    (
        bits(&mut b.triangles[i].v.iter().flatten().copied()),
        shading,
        (b.tri_info[i].material, b.tri_info[i].light),
    )
}

#[test]
fn leaf_order_moves_records_without_changing_them() {
    // Two materials, a point light (intersector-linear) and an area light
    // with an emitter CDF (cornell-box).
    for path in ["scenes/intersector-linear.xml", "scenes/cornell-box.xml"] {
        let lin = compile_scene_as(path, "linear");
        let bvh = compile_scene_as(path, "bvh");
        with_blob(&lin, |l| {
            with_blob(&bvh, |b| {
                assert!(l.bvh_nodes.is_empty() && !b.bvh_nodes.is_empty());
                // Material and light numbering do not depend on the tree.
                assert_eq!(l.manifest.materials, b.manifest.materials, "{path}");
                assert_eq!(l.manifest.lights, b.manifest.lights, "{path}");
                assert_eq!(l.triangles.len(), b.triangles.len());
                let records = |x: &Blob| {
                    let mut v: Vec<Record> = (0..x.triangles.len()).map(|i| record(x, i)).collect();
                    v.sort();
                    v
                };
                assert!(records(l) == records(b), "{path}: records differ");
                assert_ne!(l.triangles, b.triangles, "{path}: no reordering at all?");
                // Emitters: the same entries in the same order, pointing at
                // the same triangles in their new places.
                assert_eq!(l.emitter_tris.len(), b.emitter_tris.len());
                for (el, eb) in l.emitter_tris.iter().zip(b.emitter_tris) {
                    assert_eq!(el.cdf, eb.cdf);
                    assert_eq!(
                        l.triangles[el.triangle as usize],
                        b.triangles[eb.triangle as usize]
                    );
                    assert_eq!(
                        l.tri_info[el.triangle as usize],
                        b.tri_info[eb.triangle as usize]
                    );
                }
            })
        });
        // Same IR but for the intersector and the BVH line.
        let strip = |t: &str| {
            t.lines()
                .filter(|l| !l.starts_with("bvh: ") && !l.starts_with("intersector: "))
                .filter(|l| !l.starts_with("features: "))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(strip(&lin.ir_text), strip(&bvh.ir_text), "{path}");
    }
}

/// Random rays through the scene's bounds, half of them aimed at a point
/// of a random triangle; `t_max` sometimes finite.
fn rays(rng: &mut Rng, tris: &[Triangle], n: usize) -> Vec<(Ray, f32)> {
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for v in tris.iter().flat_map(|t| t.v) {
        lo = lo.min(Vec3::from(v));
        hi = hi.max(Vec3::from(v));
    }
    let size = (hi - lo).max(Vec3::splat(1e-3));
    (0..n)
        .map(|_| {
            let o = lo - size * 0.5 + rng.vec() * size * 2.0;
            let d = if rng.next().is_multiple_of(2) {
                let t = &tris[(rng.next() % tris.len() as u64) as usize];
                let (mut u, mut v) = (rng.uniform(), rng.uniform());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let [a, b, c] = t.v.map(Vec3::from);
                a + u * (b - a) + v * (c - a) - o
            } else {
                rng.vec() - 0.5
            };
            let t_max = match rng.next() % 4 {
                0 => rng.uniform() * 2.0,
                _ => f32::INFINITY,
            };
            (Ray::new(o, d), t_max)
        })
        .collect()
}

/// Compares the BVH traversal with the linear test on the BVH blob, and
/// the linear blob of the same scene (same distances); returns where the
/// first two disagree.
fn compare(name: &str, bvh: &scenec::Output, lin: &scenec::Output, n: usize) -> Vec<String> {
    with_blob(bvh, |b| {
        with_blob(lin, |l| {
            let tri = b.triangles;
            let traverse = BvhIntersector {
                triangles: tri,
                nodes: b.bvh_nodes,
            };
            let linear = LinearIntersector { triangles: tri };
            let original = LinearIntersector {
                triangles: l.triangles,
            };
            let mut rng = Rng(0x5eed ^ tri.len() as u64);
            let mut hits = 0;
            let mut out = Vec::new();
            for (ray, t_max) in rays(&mut rng, tri, n) {
                let want = linear.closest_hit(&ray, t_max);
                let got = traverse.closest_hit(&ray, t_max);
                let any = traverse.any_hit(&ray, t_max);
                if got != want || any != want.is_some() {
                    out.push(format!(
                        "{ray:?} t_max {t_max}: linear {want:?}, bvh {got:?}, bvh any hit {any}"
                    ));
                }
                // Leaf order changes no distance.
                let other = original.closest_hit(&ray, t_max);
                assert_eq!(want.map(|h| h.t), other.map(|h| h.t), "{name}: {ray:?}");
                hits += want.is_some() as usize;
            }
            assert!(hits > n / 4, "{name}: only {hits} of {n} rays hit");
            out
        })
    })
}

const SCENES: [&str; 4] = [
    "scenes/cornell-box.xml",
    "scenes/intersector-linear.xml",
    "scenes/instancing.xml",
    "scenes/compound-material.xml",
];

/// SEMANTICS §10 to the letter: the same closest hit (and the same
/// any-hit answer), every ray. Rays aimed at points of triangles lying on
/// box faces (floors, walls) catch a traversal that culls boxes by their
/// rounded entry distance without slack.
#[test]
fn bvh_and_linear_give_the_same_closest_hit_on_compiled_scenes() {
    for path in SCENES {
        let bvh = compile_scene_as(path, "bvh");
        let lin = compile_scene_as(path, "linear");
        let m = compare(path, &bvh, &lin, 3000);
        assert!(
            m.is_empty(),
            "{path}: {} mismatches, first {}",
            m.len(),
            m[0]
        );
    }
}

#[test]
fn bvh_and_linear_agree_on_soups_at_every_scale() {
    for (scale, offset) in [(10.0, 0.0), (1e-4, 0.0), (1e6, 0.0), (100.0, 1e5)] {
        let seed = scale as u64 ^ 77;
        let bvh = compile_soup(&mut Rng(seed), 3000, scale, offset, "bvh");
        let lin = compile_soup(&mut Rng(seed), 3000, scale, offset, "linear");
        with_blob(&bvh, |b| {
            scenec::accel::check(b.bvh_nodes, b.triangles).unwrap();
        });
        let m = compare(&format!("soup {scale} + {offset}"), &bvh, &lin, 3000);
        assert!(m.is_empty(), "soup {scale} + {offset}: {m:#?}");
    }
}

/// The soup's blob written again with other BVH nodes (or none).
fn rewrite(blob: &Blob, nodes: Option<&[BvhNode]>) -> Vec<u8> {
    let mut w = BlobWriter::new();
    w.manifest(&blob.manifest)
        .pod(SectionKind::Triangles, blob.triangles)
        .pod(SectionKind::Shading, blob.shading)
        .pod(SectionKind::TriInfo, blob.tri_info);
    if let Some(nodes) = nodes {
        w.pod(SectionKind::BvhNodes, nodes);
    }
    w.finish(FeatureSet(blob.header.features), blob.header.content_hash)
}

#[test]
fn crafted_bvhs_are_rejected() {
    let out = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "bvh");
    with_blob(&out, |b| {
        let good = b.bvh_nodes.to_vec();
        parse(&rewrite(b, Some(&good))).expect("an unchanged rewrite parses");
        let invalid = |nodes: Option<&[BvhNode]>, want: &str| match parse(&rewrite(b, nodes)) {
            Err(BlobError::Invalid(why)) => assert!(why.contains(want), "{why}"),
            other => panic!("expected an error with {want:?}, got {other:?}"),
        };
        invalid(None, "no BVH");
        invalid(Some(&[]), "no BVH");
        let leaves: Vec<usize> = (0..good.len()).filter(|&i| good[i].count > 0).collect();
        // Two leaves over the same triangles.
        let mut nodes = good.clone();
        nodes[leaves[1]].index = nodes[leaves[0]].index;
        invalid(Some(&nodes), "already in a leaf");
        // A leaf that gives up its last triangle.
        let mut nodes = good.clone();
        let last = *leaves.iter().find(|&&i| good[i].count > 1).unwrap();
        nodes[last].count -= 1;
        invalid(Some(&nodes), "in no BVH leaf");
        // A range past the end.
        let mut nodes = good.clone();
        nodes[leaves[0]].index = u32::MAX;
        invalid(Some(&nodes), "past the end");
        // A right child that is not where its left sibling's subtree ends.
        let mut nodes = good.clone();
        nodes[0].index += 1;
        invalid(Some(&nodes), "depth-first");
        // A right child pointing back.
        let mut nodes = good.clone();
        nodes[0].index = 0;
        invalid(Some(&nodes), "invalid child");
        // An inverted or non-finite box.
        let mut nodes = good.clone();
        nodes[3].min[1] = nodes[3].max[1] + 1.0;
        invalid(Some(&nodes), "box");
        let mut nodes = good.clone();
        nodes[2].max[0] = f32::NAN;
        invalid(Some(&nodes), "box");
        // Nodes left over after the tree.
        let mut nodes = good.clone();
        nodes.push(good[leaves[0]]);
        invalid(Some(&nodes), "depth-first");
    });
    // A BVH in a blob whose intersector is linear is rejected too, and an
    // empty scene needs none.
    let lin = compile_soup(&mut Rng(9), 50, 10.0, 0.0, "linear");
    let bvh = compile_soup(&mut Rng(9), 50, 10.0, 0.0, "bvh");
    with_blob(&lin, |l| {
        with_blob(&bvh, |b| {
            assert!(parse(&rewrite(l, Some(b.bvh_nodes))).is_err());
        })
    });
    let (d, empty) = compile_text("<scene/>", &[]);
    let empty = empty.unwrap_or_else(|| panic!("{d}"));
    with_blob(&empty, |b| {
        assert_eq!(b.manifest.intersector, Intersector::Bvh);
        assert!(b.bvh_nodes.is_empty());
    });
}

#[test]
fn kernel_info_prints_the_bvh() {
    let (d, out) = compile(Path::new("scenes/cornell-box.xml"));
    let out = out.unwrap_or_else(|| panic!("{d}"));
    with_blob(&out, |b| {
        let s = kernel::info::summary(Path::new("cornell.bin"), b);
        let st = formats::blob::bvh_stats(b.bvh_nodes);
        let want = format!(
            "  bvh          {} nodes ({} B), {} leaves of up to {} triangles, max depth {}, SAH cost {:.2}",
            st.nodes, st.bytes, st.leaves, st.max_leaf, st.max_depth, st.sah_cost
        );
        assert!(s.contains(&want), "missing {want:?} in\n{s}");
        assert!(s.contains("intersector  bvh\n"), "{s}");
    });
}
