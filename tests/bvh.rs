//! The compiler's BVH end to end. scenec writes only the quantised 8-wide
//! section (`bvh8q-nodes`), collapsed from its binary SAH tree; the kernel
//! and the format still take a binary `bvh-nodes` section and the 4-wide
//! `bvh4-nodes` / `bvh4q-nodes` ones too (earlier compilers wrote them;
//! here they are rebuilt from the binary tree, [`four_wide`]). Tested here:
//! every compiled scene with intersector `bvh` carries a valid 8-wide tree
//! over its triangles in leaf order, and it is exactly the collapse of the
//! binary tree the IR's `bvh:` line describes, as is the 4-wide tree
//! rebuilt from it; moving the triangles into leaf order loses or changes
//! no record; the kernel's traversals (8-wide through `Accel::new`, 8- and
//! 4-wide with each SIMD child test, and binary) give the same closest hit
//! as the linear test; crafted trees of every kind are rejected at load. (That the tree and the whole blob do not depend on the
//! thread count is tested in `compiler/src/accel.rs`, where rayon is at
//! hand.)

use formats::blob::{bvh4_stats, bvh8q_stats, bvh_stats, BvhStats};
use formats::{
    AlignedBuf, Blob, BlobError, BlobWriter, Bvh4Node, Bvh4QNode, Bvh8QNode, BvhNode, Header,
    Intersector, SectionKind, Triangle, BVH4_EMPTY, HEADER_CHECKSUM_AT, SECTION_ALIGN,
};
use glam::Vec3;
use kernel::geometry::{
    Accel, Bvh4Intersector, Bvh4QIntersector, Bvh8QIntersector, Hit, Intersector as _,
    LinearIntersector, Ray, Simd,
};
use kiln_tests::{compile, compile_text, xml_files};
use scenec::accel::{Bvh, MAX_LEAF};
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

/// The intersector `Accel::new` picks for a blob, by name.
fn accel_name(bytes: &[u8]) -> &'static str {
    let buf = AlignedBuf::new(bytes);
    let blob = Blob::parse(buf.as_bytes()).unwrap();
    Accel::new(&blob).name()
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

/// Where `pat` first occurs outside XML comments.
fn find_outside_comments(xml: &str, pat: &str) -> Option<usize> {
    let mut at = 0;
    loop {
        let p = at + xml[at..].find(pat)?;
        match xml[at..].find("<!--").map(|c| at + c) {
            Some(c) if c < p => at = c + xml[c..].find("-->")? + 3,
            _ => return Some(p),
        }
    }
}

/// A scene file compiled with the given intersector (its own
/// `<intersector>` element, if any, replaced) from a temporary folder, its
/// input files named by absolute path.
fn compile_as(path: &Path, intersector: &str) -> scenec::Output {
    let mut xml = std::fs::read_to_string(path).unwrap();
    let dir = std::fs::canonicalize(path.parent().unwrap()).unwrap();
    // `obj` is an alias of `filename`.
    for attr in ["filename=\"", "obj=\""] {
        let mut at = 0;
        while let Some(k) = xml[at..].find(attr) {
            let start = at + k + attr.len();
            let preceded = xml[..at + k].ends_with(|c: char| c.is_ascii_whitespace());
            at = start;
            if !preceded {
                continue;
            }
            let end = start + xml[start..].find('"').unwrap();
            let abs = dir.join(&xml[start..end]).display().to_string();
            xml.replace_range(start..end, &abs);
            at = start + abs.len();
        }
    }
    if let Some(at) = find_outside_comments(&xml, "<intersector") {
        let end = at + xml[at..].find("/>").unwrap() + 2;
        xml.replace_range(at..end, "");
    }
    let at = find_outside_comments(&xml, "<scene>")
        .unwrap_or_else(|| panic!("{}: no <scene>", path.display()))
        + "<scene>".len();
    xml.insert_str(at, &format!("<intersector type=\"{intersector}\"/>"));
    let (d, out) = compile_text(&xml, &[]);
    out.unwrap_or_else(|| panic!("{} should compile as {intersector}:\n{d}", path.display()))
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

/// Checks every invariant of a 4-wide BVH against the triangles in leaf
/// order (what the blob stores): root at 0 and nodes in depth-first
/// pre-order (so every interior child comes after its parent and every
/// node but the root has exactly one parent), used slots first and unused
/// ones exactly [`Bvh4Node::EMPTY`]'s, at least two used slots per node
/// unless the whole tree is one leaf, finite boxes, each interior slot's
/// box containing every box of its child node, each leaf slot of 1 to
/// [`MAX_LEAF`] triangles with a box containing them, and leaf ranges
/// following each other in depth-first order from the first triangle to
/// the last (so every triangle is in exactly one leaf slot). Returns the
/// leaf slots' triangle counts in that order.
fn check4(nodes: &[Bvh4Node], triangles: &[Triangle]) -> Result<Vec<u32>, String> {
    struct Walk<'a> {
        nodes: &'a [Bvh4Node],
        triangles: &'a [Triangle],
        /// The last node reached, in pre-order.
        reached: usize,
        /// Where the next leaf must start.
        next_tri: usize,
        seen: Vec<bool>,
        leaves: Vec<u32>,
    }
    fn inside(lo: &[f32; 3], hi: &[f32; 3], (blo, bhi): ([f32; 3], [f32; 3])) -> bool {
        (0..3).all(|a| blo[a] <= lo[a] && hi[a] <= bhi[a])
    }
    impl Walk<'_> {
        fn visit(&mut self, i: usize) -> Result<(), String> {
            let n = &self.nodes[i];
            let used = (0..4).take_while(|&s| !n.is_empty_slot(s)).count();
            for s in used..4 {
                let empty = &Bvh4Node::EMPTY;
                if n.child[s] != BVH4_EMPTY || n.count[s] != 0 || n.slot_box(s) != empty.slot_box(s)
                {
                    return Err(format!(
                        "node {i}: slot {s} after an empty slot is not empty"
                    ));
                }
            }
            let lone_leaf = i == 0 && used == 1 && n.count[0] > 0 && self.nodes.len() == 1;
            if used < 2 && !lone_leaf {
                return Err(format!("node {i} has {used} children"));
            }
            for s in 0..used {
                let bx = n.slot_box(s);
                let (lo, hi) = bx;
                if !lo.iter().chain(&hi).all(|x| x.is_finite()) || (0..3).any(|a| lo[a] > hi[a]) {
                    return Err(format!("node {i} slot {s}: bad box {bx:?}"));
                }
                if n.count[s] == 0 {
                    let c = n.child[s] as usize;
                    self.reached += 1;
                    if c != self.reached || c >= self.nodes.len() {
                        return Err(format!(
                            "node {i} slot {s}: child {c} where pre-order has {}",
                            self.reached
                        ));
                    }
                    let child = &self.nodes[c];
                    for cs in (0..4).filter(|&cs| !child.is_empty_slot(cs)) {
                        let (clo, chi) = child.slot_box(cs);
                        if !inside(&clo, &chi, bx) {
                            return Err(format!(
                                "node {c} slot {cs} is not inside node {i} slot {s}"
                            ));
                        }
                    }
                    self.visit(c)?;
                } else {
                    let (first, count) = (n.child[s] as usize, n.count[s] as usize);
                    if count > MAX_LEAF {
                        return Err(format!("node {i} slot {s} holds {count} triangles"));
                    }
                    if first != self.next_tri {
                        return Err(format!(
                            "node {i} slot {s} starts at {first}, not {}",
                            self.next_tri
                        ));
                    }
                    let end = first + count;
                    if end > self.triangles.len() {
                        return Err(format!("node {i} slot {s} runs past the triangles"));
                    }
                    for t in first..end {
                        if std::mem::replace(&mut self.seen[t], true) {
                            return Err(format!("triangle {t} is in two leaves"));
                        }
                        if !self.triangles[t].v.iter().all(|v| inside(v, v, bx)) {
                            return Err(format!("node {i} slot {s} does not contain triangle {t}"));
                        }
                    }
                    self.next_tri = end;
                    self.leaves.push(count as u32);
                }
            }
            Ok(())
        }
    }
    if nodes.is_empty() {
        return if triangles.is_empty() {
            Ok(vec![])
        } else {
            Err(format!("{} triangles but no nodes", triangles.len()))
        };
    }
    let mut w = Walk {
        nodes,
        triangles,
        reached: 0,
        next_tri: 0,
        seen: vec![false; triangles.len()],
        leaves: vec![],
    };
    w.visit(0)?;
    if w.reached + 1 != nodes.len() {
        return Err(format!("nodes after the tree ends at {}", w.reached));
    }
    if let Some(t) = w.seen.iter().position(|s| !s) {
        return Err(format!("triangle {t} is in no leaf"));
    }
    Ok(w.leaves)
}

/// The binary tree the compiler collapsed: its SAH build over the
/// triangles in bake order (the linear blob's `l`) puts them in exactly the
/// BVH blob's order and collapses to exactly its 8-wide section (or, in a
/// blob of [`four_wide`], its 4-wide sections).
fn binary_tree(name: &str, b: &Blob, l: &Blob) -> Bvh {
    let tree = scenec::accel::build(l.triangles);
    assert!(
        tree.permute(l.triangles) == b.triangles,
        "{name}: the binary build gives another leaf order"
    );
    scenec::accel::check(&tree.nodes, b.triangles).unwrap_or_else(|e| panic!("{name}: {e}"));
    if !b.bvh8q_nodes.is_empty() || b.bvh4_nodes.is_empty() {
        assert!(
            scenec::accel_wide::collapse8(&tree.nodes).as_deref() == Some(b.bvh8q_nodes),
            "{name}: the 8-wide section is not the collapse of the binary tree"
        );
        check8q(b.bvh8q_nodes, &tree.nodes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    if !b.bvh4_nodes.is_empty() {
        assert!(
            scenec::accel_wide::collapse4(&tree.nodes) == b.bvh4_nodes,
            "{name}: the 4-wide section is not the collapse of the binary tree"
        );
        check4q(b.bvh4q_nodes, b.bvh4_nodes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    assert_eq!(tree.stats, bvh_stats(&tree.nodes));
    tree
}

/// The blob of `out` as compilers wrote it before 8-wide nodes: the 4-wide
/// `f32` and quantised sections, collapsed from the binary tree (rebuilt
/// from the linear compile `lin`), instead of `bvh8q-nodes`. The reference
/// the 4-wide layouts, which the format and the kernel still take, are
/// tested on.
fn four_wide(out: &scenec::Output, lin: &scenec::Output) -> scenec::Output {
    let blob = with_blob(out, |b| {
        with_blob(lin, |l| {
            let tree = binary_tree("four_wide", b, l);
            let wide = scenec::accel_wide::collapse4(&tree.nodes);
            let quant: Vec<Bvh4QNode> = wide
                .iter()
                .map(|n| Bvh4QNode::quantise(n).unwrap())
                .collect();
            rewrite(b, Intersector::Bvh, None, Some(&wide), Some(&quant))
        })
    });
    scenec::Output {
        blob,
        ir_text: out.ir_text.clone(),
        features: out.features,
        content_hash: out.content_hash,
        triangles: out.triangles,
    }
}

/// The 8-wide section against the binary tree: walked from the root, each
/// node's used slots are the binary nodes [`scenec::accel_wide::collapse8`]
/// gathers (same leaf ranges), and every decoded box contains the exact
/// binary box with at most a few quantisation steps of slack per side.
fn check8q(q: &[Bvh8QNode], binary: &[BvhNode]) -> Result<(), String> {
    // (8-wide node, binary node it was made from)
    let mut work = vec![(0usize, 0usize)];
    let mut seen = 0;
    while let Some((i, b)) = work.pop() {
        seen += 1;
        let n = q.get(i).ok_or(format!("node {i} missing"))?;
        // The binary subtrees under `b` the slots stand for, in order.
        let mut slots = vec![b];
        if binary[b].count == 0 {
            slots = vec![b + 1, binary[b].index as usize];
        }
        while slots.len() < 8 {
            let area = |k: usize| {
                let x = &binary[k];
                let d: [f32; 3] = std::array::from_fn(|a| (x.max[a] - x.min[a]).max(0.0));
                d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
            };
            let mut pick: Option<usize> = None;
            for (p, &c) in slots.iter().enumerate() {
                if binary[c].count == 0 && pick.is_none_or(|x| area(c) > area(slots[x])) {
                    pick = Some(p);
                }
            }
            let Some(p) = pick else { break };
            let c = slots[p];
            slots[p] = c + 1;
            slots.push(binary[c].index as usize);
        }
        slots.sort_unstable();
        for s in 0..8 {
            if s >= slots.len() {
                if !n.is_empty_slot(s) {
                    return Err(format!("node {i} slot {s} should be empty"));
                }
                continue;
            }
            let c = &binary[slots[s]];
            if n.is_empty_slot(s) || u32::from(n.count[s]) != c.count {
                return Err(format!("node {i} slot {s} differs in its child"));
            }
            if c.count > 0 && n.child[s] != c.index {
                return Err(format!("node {i} slot {s} has another leaf range"));
            }
            let (qlo, qhi) = n.slot_box(s);
            for a in 0..3 {
                let step = n.scale(a);
                if !(qlo[a] <= c.min[a] && qhi[a] >= c.max[a]) {
                    return Err(format!("node {i} slot {s} axis {a} misses its box"));
                }
                if c.min[a] - qlo[a] > 2.0 * step || qhi[a] - c.max[a] > 2.0 * step {
                    return Err(format!("node {i} slot {s} axis {a} is loose"));
                }
            }
            if c.count == 0 {
                work.push((n.child[s] as usize, slots[s]));
            }
        }
    }
    if seen != q.len() {
        return Err(format!("{seen} nodes reached of {}", q.len()));
    }
    Ok(())
}

/// The quantised section is the 4-wide one node for node: the same
/// children and leaf ranges, the same used slots, and every decoded box
/// contains the exact box (rounded outward), with at most a few steps of
/// slack on each side so that culling stays tight.
fn check4q(q: &[Bvh4QNode], wide: &[Bvh4Node]) -> Result<(), String> {
    if q.len() != wide.len() {
        return Err(format!(
            "{} quantised nodes for {} wide ones",
            q.len(),
            wide.len()
        ));
    }
    for (i, (q, w)) in q.iter().zip(wide).enumerate() {
        if Bvh4QNode::quantise(w).as_ref() != Some(q) {
            return Err(format!(
                "quantised node {i} is not the quantisation of node {i}"
            ));
        }
        for s in 0..4 {
            if q.is_empty_slot(s) != w.is_empty_slot(s)
                || q.child[s] != w.child[s]
                || q.count[s] as u32 != w.count[s]
            {
                return Err(format!("quantised node {i} slot {s} differs in its child"));
            }
            if w.is_empty_slot(s) {
                continue;
            }
            let ((qlo, qhi), (lo, hi)) = (q.slot_box(s), w.slot_box(s));
            for a in 0..3 {
                let step = q.scale(a);
                if !(qlo[a] <= lo[a] && qhi[a] >= hi[a]) {
                    return Err(format!(
                        "quantised node {i} slot {s} axis {a} misses its box"
                    ));
                }
                if lo[a] - qlo[a] > 2.0 * step || qhi[a] - hi[a] > 2.0 * step {
                    return Err(format!("quantised node {i} slot {s} axis {a} is loose"));
                }
            }
        }
    }
    Ok(())
}

/// The IR's `bvh:` line for these stats (of a binary tree).
fn ir_line(s: &BvhStats) -> String {
    format!(
        "\nbvh: {} nodes, {} leaves, depth {}, SAH cost {:.2}\n",
        s.nodes, s.leaves, s.max_depth, s.sah_cost
    )
}

/// The figures of the IR's `bvh:` line: nodes, leaves, depth, SAH cost.
fn ir_bvh(ir: &str) -> Option<(u64, u64, u32, f64)> {
    let line = ir.lines().find_map(|l| l.strip_prefix("bvh: "))?;
    let w: Vec<&str> = line.split([' ', ',']).filter(|w| !w.is_empty()).collect();
    match w[..] {
        [n, "nodes", l, "leaves", "depth", d, "SAH", "cost", c] => Some((
            n.parse().ok()?,
            l.parse().ok()?,
            d.parse().ok()?,
            c.parse().ok()?,
        )),
        _ => None,
    }
}

/// The triangle count of the IR's `geometry:` line.
fn ir_triangles(ir: &str) -> Option<u64> {
    let line = ir.lines().find_map(|l| l.strip_prefix("geometry: "))?;
    line.split(' ').next()?.parse().ok()
}

/// A byte count as `kernel info` prints it.
fn info_bytes(n: u64) -> String {
    match n {
        n if n >= 10 << 20 => format!("{:.1} MiB", n as f64 / (1 << 20) as f64),
        n if n >= 10 << 10 => format!("{:.1} KiB", n as f64 / 1024.0),
        n => format!("{n} B"),
    }
}

/// `kernel info`'s line for a binary (`bvh`) or 4-wide (`bvh4`) section.
fn info_line(label: &str, s: &BvhStats) -> String {
    format!(
        "\n  {label:<13}{} nodes ({}), {} leaves of up to {} triangles, max depth {}, SAH cost {:.2}\n",
        s.nodes,
        info_bytes(s.bytes),
        s.leaves,
        s.max_leaf,
        s.max_depth,
        s.sah_cost
    )
}

#[test]
fn every_compiled_scene_has_a_valid_bvh8q_in_leaf_order() {
    let mut with_bvh = 0;
    for f in xml_files("scenes")
        .into_iter()
        .chain(xml_files("tests/in/ok"))
    {
        let (d, out) = compile(&f);
        let out = out.unwrap_or_else(|| panic!("{} should compile:\n{d}", f.display()));
        let name = f.display();
        let has_bvh = with_blob(&out, |b| {
            let info = kernel::info::summary(Path::new("scene.bin"), b);
            assert!(b.bvh_nodes.is_empty(), "{name}: a binary BVH section");
            assert!(!info.contains("\n  bvh "), "{name}: {info}");
            if b.manifest.intersector == Intersector::Linear || b.triangles.is_empty() {
                assert!(b.bvh4_nodes.is_empty(), "{name}: unexpected BVH");
                assert!(b.bvh4q_nodes.is_empty(), "{name}: unexpected BVH");
                assert!(b.bvh8q_nodes.is_empty(), "{name}: unexpected BVH");
                assert!(!out.ir_text.contains("\nbvh: "), "{name}");
                assert!(!info.contains("\n  bvh4 "), "{name}: {info}");
                return false;
            }
            // Only the 8-wide section, and its line in kernel info.
            assert!(
                b.bvh4_nodes.is_empty() && b.bvh4q_nodes.is_empty(),
                "{name}"
            );
            let line = info_line("bvh8q", &bvh8q_stats(b.bvh8q_nodes));
            assert!(info.contains(&line), "{name}: no {line:?} in\n{info}");
            true
        });
        if !has_bvh {
            continue;
        }
        with_bvh += 1;
        let lin = compile_as(&f, "linear");
        // The 4-wide tree collapsed from the same binary tree, as a blob.
        let out4 = four_wide(&out, &lin);
        with_blob(&out4, |b| {
            let info = kernel::info::summary(Path::new("scene.bin"), b);
            let wide = b.bvh4_nodes;
            let ntri = b.triangles.len() as u64;
            let leaves = check4(wide, b.triangles).unwrap_or_else(|e| panic!("{name}: {e}"));
            // The stats agree with the tree...
            let s = bvh4_stats(wide);
            assert_eq!(s.nodes, wide.len() as u64, "{name}");
            assert_eq!(s.bytes, 128 * wide.len() as u64, "{name}");
            assert_eq!(s.leaves, leaves.len() as u64, "{name}");
            assert_eq!(Some(&s.max_leaf), leaves.iter().max(), "{name}");
            assert_eq!(
                leaves.iter().map(|&c| c as u64).sum::<u64>(),
                ntri,
                "{name}"
            );
            let interior_slots = wide
                .iter()
                .flat_map(|n| (0..4).filter(|&k| !n.is_empty_slot(k) && n.count[k] == 0))
                .count();
            assert_eq!(wide.len(), 1 + interior_slots, "{name}");
            // ... with the IR, where the figures compare: the leaves and
            // triangles are the binary tree's; each 4-wide node takes the
            // place of one to three binary interior nodes, so of one to
            // three levels; a binary interior node counts in the SAH cost
            // at most once in either tree.
            let (ir_nodes, ir_leaves, ir_depth, ir_sah) =
                ir_bvh(&out.ir_text).unwrap_or_else(|| panic!("{name}: no bvh line in IR"));
            assert_eq!(ir_triangles(&out.ir_text), Some(ntri), "{name}");
            assert_eq!(b.manifest.stats.triangles, ntri, "{name}");
            assert_eq!(s.leaves, ir_leaves, "{name}");
            assert_eq!(ir_nodes, 2 * ir_leaves - 1, "{name}");
            let bin_interior = ir_leaves - 1;
            let n = wide.len() as u64;
            assert!(n <= bin_interior.max(1) && 3 * n >= bin_interior, "{name}");
            let depth = s.max_depth;
            assert!(
                depth >= 1 && depth <= ir_depth.max(1) && 3 * depth >= ir_depth,
                "{name}"
            );
            // (A lone binary leaf is a 4-wide root with one leaf slot: one
            // traversal step more.)
            let root_step = if ir_leaves == 1 { 1.0 } else { 0.0 };
            assert!(
                s.sah_cost <= ir_sah + root_step + 0.005,
                "{name}: {s:?} vs {ir_sah}"
            );
            // ... and with kernel info.
            let line = info_line("bvh4", &s);
            assert!(info.contains(&line), "{name}: no {line:?} in\n{info}");
        });
        // The 8-wide section is exactly the collapse of the binary tree the
        // IR line describes (`binary_tree`), with the same leaves, at most
        // as deep and as big as the 4-wide one.
        with_blob(&out, |b| {
            with_blob(&lin, |l| {
                let tree = binary_tree(&name.to_string(), b, l);
                let line = ir_line(&tree.stats);
                assert!(out.ir_text.contains(&line), "{name}: no {line:?} in IR");
                let s = bvh8q_stats(b.bvh8q_nodes);
                assert_eq!(s.bytes, 128 * b.bvh8q_nodes.len() as u64, "{name}");
                assert_eq!(s.leaves, tree.stats.leaves, "{name}");
                assert_eq!(s.max_leaf, tree.stats.max_leaf, "{name}");
                let s4 = bvh4_stats(&scenec::accel_wide::collapse4(&tree.nodes));
                assert!(s.max_depth <= s4.max_depth, "{name}");
                assert!(s.nodes <= s4.nodes, "{name}");
            })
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
        let lin = compile_as(Path::new(path), "linear");
        let bvh = compile_as(Path::new(path), "bvh");
        with_blob(&lin, |l| {
            with_blob(&bvh, |b| {
                assert!(l.bvh_nodes.is_empty() && l.bvh8q_nodes.is_empty());
                assert!(b.bvh_nodes.is_empty() && !b.bvh8q_nodes.is_empty());
                // Material, light and texture numbering do not depend on
                // the tree.
                assert_eq!(l.manifest.materials, b.manifest.materials, "{path}");
                assert_eq!(l.manifest.lights, b.manifest.lights, "{path}");
                assert_eq!(l.manifest.textures, b.manifest.textures, "{path}");
                assert_eq!(l.texels, b.texels, "{path}");
                assert_eq!(l.triangles.len(), b.triangles.len());
                let records = |x: &Blob| {
                    let mut v: Vec<Record> = (0..x.triangles.len()).map(|i| record(x, i)).collect();
                    v.sort();
                    v
                };
                assert!(records(l) == records(b), "{path}: records differ");
                assert_ne!(l.triangles, b.triangles, "{path}: no reordering at all?");
                // Exactly the binary tree's leaf order, every record moved
                // whole.
                let tree = binary_tree(path, b, l);
                for (i, &from) in tree.order.iter().enumerate() {
                    assert!(
                        record(b, i) == record(l, from as usize),
                        "{path}: triangle {i}"
                    );
                }
                // Emitters: the same entries in the same order, pointing at
                // the same triangles in their new places.
                let new_index = tree.inverse();
                assert_eq!(l.emitter_tris.len(), b.emitter_tris.len());
                for (el, eb) in l.emitter_tris.iter().zip(b.emitter_tris) {
                    assert_eq!(el.cdf.to_bits(), eb.cdf.to_bits());
                    assert_eq!(new_index[el.triangle as usize], eb.triangle);
                    assert!(record(l, el.triangle as usize) == record(b, eb.triangle as usize));
                }
                if path.contains("cornell") {
                    assert!(!b.emitter_tris.is_empty(), "{path}: no emitters to check");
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

/// The same hit, bit for bit (distance, barycentrics, triangle).
fn same_hit(a: Option<Hit>, b: Option<Hit>) -> bool {
    let bits = |h: Hit| (h.t.to_bits(), h.b.map(f32::to_bits), h.tri);
    a.map(bits) == b.map(bits)
}

fn vertex_bits(t: &Triangle) -> [[u32; 3]; 3] {
    t.v.map(|v| v.map(f32::to_bits))
}

/// The blob `b` written again with the given intersector and BVH sections
/// (in the compiler's section order: binary, 4-wide, quantised 4-wide).
fn rewrite(
    b: &Blob,
    intersector: Intersector,
    binary: Option<&[BvhNode]>,
    wide: Option<&[Bvh4Node]>,
    quant: Option<&[Bvh4QNode]>,
) -> Vec<u8> {
    let manifest = formats::Manifest {
        intersector,
        ..b.manifest.clone()
    };
    let mut w = BlobWriter::new();
    w.manifest(&manifest)
        .pod(SectionKind::Triangles, b.triangles)
        .pod(SectionKind::Shading, b.shading)
        .pod(SectionKind::TriInfo, b.tri_info);
    if let Some(nodes) = binary {
        w.pod(SectionKind::BvhNodes, nodes);
    }
    if let Some(nodes) = wide {
        w.pod(SectionKind::Bvh4Nodes, nodes);
    }
    if let Some(nodes) = quant {
        w.pod(SectionKind::Bvh4QNodes, nodes);
    }
    if !b.emitter_tris.is_empty() {
        w.pod(SectionKind::EmitterTris, b.emitter_tris);
    }
    if !b.texels.is_empty() {
        w.pod(SectionKind::Texels, b.texels);
    }
    w.finish(b.features, b.header.content_hash)
}

/// Compares the kernel's BVH traversals with the linear test on the BVH
/// blob (the same hit, bit for bit, and the same any-hit answer), and that
/// with the linear blob of the same scene, whose triangles are in bake
/// order (the same distance and barycentrics, on a triangle with the same
/// vertices); returns every disagreement. The traversals: `Accel::new` on
/// the blob (8-wide), the 8-wide one and the 4-wide ones (collapsed from
/// the same binary tree) with each child test this CPU has, and
/// `Accel::new` on the blob written again with the binary tree.
fn compare(name: &str, bvh: &scenec::Output, lin: &scenec::Output, n: usize) -> Vec<String> {
    with_blob(bvh, |b| {
        with_blob(lin, |l| {
            let tri = b.triangles;
            let tree = binary_tree(name, b, l);
            let binary = rewrite(b, Intersector::Bvh, Some(&tree.nodes), None, None);
            let binary = AlignedBuf::new(&binary);
            let binary = Blob::parse(binary.as_bytes()).expect("a binary BVH blob parses");
            let wide = scenec::accel_wide::collapse4(&tree.nodes);
            let quant: Vec<Bvh4QNode> = wide
                .iter()
                .map(|n| Bvh4QNode::quantise(n).unwrap())
                .collect();
            let mut traversals = vec![("accel".to_string(), Accel::new(b))];
            assert_eq!(traversals[0].1.name(), "bvh8q", "{name}");
            for simd in [Simd::Scalar, Simd::Sse41, Simd::Avx2] {
                if let Some(i) = Bvh8QIntersector::with_simd(tri, b.bvh8q_nodes, simd) {
                    traversals.push((format!("bvh8q {}", simd.name()), Accel::Bvh8Q(i)));
                }
                if let Some(i) = Bvh4Intersector::with_simd(tri, &wide, simd) {
                    traversals.push((format!("bvh4 {}", simd.name()), Accel::Bvh4(i)));
                }
                if let Some(i) = Bvh4QIntersector::with_simd(tri, &quant, simd) {
                    traversals.push((format!("bvh4q {}", simd.name()), Accel::Bvh4Q(i)));
                }
            }
            assert!(traversals.len() >= 4, "{name}: not even the scalar test");
            let accel = Accel::new(&binary);
            assert_eq!(accel.name(), "bvh", "{name}");
            traversals.push(("binary".to_string(), accel));
            let linear = LinearIntersector {
                triangles: tri,
                order: &[],
            };
            let original = LinearIntersector {
                triangles: l.triangles,
                order: &[],
            };
            let mut rng = Rng(0x5eed ^ tri.len() as u64);
            let mut hits = 0;
            let mut out = Vec::new();
            for (ray, t_max) in rays(&mut rng, tri, n) {
                let want = linear.closest_hit(&ray, t_max);
                let any = linear.any_hit(&ray, t_max);
                if any != want.is_some() {
                    out.push(format!(
                        "linear: {ray:?} t_max {t_max}: {want:?}, any hit {any}"
                    ));
                }
                for (what, x) in &traversals {
                    let got = x.closest_hit(&ray, t_max);
                    let any = x.any_hit(&ray, t_max);
                    if !same_hit(got, want) || any != want.is_some() {
                        out.push(format!(
                            "{what}: {ray:?} t_max {t_max}: linear {want:?}, got {got:?}, any hit {any}"
                        ));
                    }
                }
                // Leaf order changes no hit but the triangle's index.
                let other = original.closest_hit(&ray, t_max);
                let agree = match (want, other) {
                    (None, None) => true,
                    (Some(w), Some(o)) => {
                        same_hit(Some(Hit { tri: 0, ..w }), Some(Hit { tri: 0, ..o }))
                            && vertex_bits(&tri[w.tri as usize])
                                == vertex_bits(&l.triangles[o.tri as usize])
                    }
                    _ => false,
                };
                if !agree {
                    out.push(format!(
                        "linear blob: {ray:?} t_max {t_max}: bvh blob {want:?}, linear blob {other:?}"
                    ));
                }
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
        let bvh = compile_as(Path::new(path), "bvh");
        let lin = compile_as(Path::new(path), "linear");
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
        with_blob(&four_wide(&bvh, &lin), |b| {
            assert!(b.bvh_nodes.is_empty());
            check4(b.bvh4_nodes, b.triangles).unwrap();
        });
        let m = compare(&format!("soup {scale} + {offset}"), &bvh, &lin, 3000);
        assert!(m.is_empty(), "soup {scale} + {offset}: {m:#?}");
    }
}

/// 4-wide nodes as the section stores them (little-endian, field order).
fn wide_bytes(nodes: &[Bvh4Node]) -> Vec<u8> {
    let mut v = Vec::with_capacity(128 * nodes.len());
    for n in nodes {
        for plane in [n.min_x, n.min_y, n.min_z, n.max_x, n.max_y, n.max_z] {
            v.extend(plane.iter().flat_map(|x| x.to_le_bytes()));
        }
        v.extend(n.child.iter().chain(&n.count).flat_map(|x| x.to_le_bytes()));
    }
    v
}

/// The blob's bytes with section `kind` replaced by `data` (added if the
/// blob has none) or removed (`None`): the sections laid out again in table
/// order, 64-byte aligned, each section's checksum and the header checksum
/// (over the header with its checksum field zeroed, and the table)
/// recomputed, so that only the structural checks can reject the result.
fn splice(bytes: &[u8], kind: SectionKind, data: Option<&[u8]>) -> Vec<u8> {
    let header_len = std::mem::size_of::<Header>();
    let entry_len = std::mem::size_of::<formats::SectionEntry>();
    assert_eq!(entry_len, 4 + 4 + 8 + 8 + 8 + 32);
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    let u64_at = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
    let count = u32_at(std::mem::offset_of!(Header, section_count)) as usize;
    let mut sections: Vec<(u32, u32, Vec<u8>)> = (0..count)
        .map(|k| {
            let e = header_len + k * entry_len;
            let (at, len) = (u64_at(e + 8), u64_at(e + 16));
            (u32_at(e), u32_at(e + 4), bytes[at..at + len].to_vec())
        })
        .collect();
    match (sections.iter().position(|s| s.0 == kind as u32), data) {
        (Some(i), Some(d)) => sections[i].2 = d.to_vec(),
        (Some(i), None) => {
            sections.remove(i);
        }
        (None, Some(d)) => sections.push((kind as u32, kind.elem_size(), d.to_vec())),
        (None, None) => {}
    }
    let align = |x: usize| x.div_ceil(SECTION_ALIGN as usize) * SECTION_ALIGN as usize;
    let table_end = header_len + sections.len() * entry_len;
    let mut out = bytes[..header_len].to_vec();
    let mut offsets = vec![];
    let mut at = align(table_end);
    for (kind, elem_size, data) in &sections {
        out.extend(kind.to_le_bytes());
        out.extend(elem_size.to_le_bytes());
        out.extend((at as u64).to_le_bytes());
        out.extend((data.len() as u64).to_le_bytes());
        out.extend(0u64.to_le_bytes());
        out.extend(formats::checksum(data));
        offsets.push(at);
        at = align(at + data.len());
    }
    let file_len = at;
    let put = |out: &mut Vec<u8>, at: usize, b: &[u8]| out[at..at + b.len()].copy_from_slice(b);
    put(
        &mut out,
        std::mem::offset_of!(Header, file_len),
        &(file_len as u64).to_le_bytes(),
    );
    put(
        &mut out,
        std::mem::offset_of!(Header, section_count),
        &(sections.len() as u32).to_le_bytes(),
    );
    put(&mut out, HEADER_CHECKSUM_AT, &[0; 32]);
    let sum = formats::checksum(&out[..table_end]);
    put(&mut out, HEADER_CHECKSUM_AT, &sum);
    for ((_, _, data), at) in sections.iter().zip(offsets) {
        out.resize(at, 0);
        out.extend_from_slice(data);
    }
    out.resize(file_len, 0);
    out
}

/// The section table entry of `kind`.
fn entry(b: &Blob, kind: SectionKind) -> formats::SectionEntry {
    *b.sections.iter().find(|e| e.kind == kind as u32).unwrap()
}

/// `(node, slot)` of every used slot that is a leaf (or, with `leaf`
/// false, an interior child).
fn slots(nodes: &[Bvh4Node], leaf: bool) -> Vec<(usize, usize)> {
    (0..nodes.len())
        .flat_map(|i| (0..4).map(move |s| (i, s)))
        .filter(|&(i, s)| !nodes[i].is_empty_slot(s) && (nodes[i].count[s] > 0) == leaf)
        .collect()
}

#[test]
fn crafted_bvh4s_are_rejected() {
    let out = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "bvh");
    let out = four_wide(&out, &compile_soup(&mut Rng(9), 500, 10.0, 0.0, "linear"));
    let bytes = &out.blob;
    with_blob(&out, |b| {
        assert!(b.bvh_nodes.is_empty());
        let good = b.bvh4_nodes.to_vec();
        // The section holds the nodes as `wide_bytes` writes them, and
        // splicing them back in gives the compiler's blob byte for byte.
        let e = entry(b, SectionKind::Bvh4Nodes);
        let (at, len) = (e.offset as usize, e.len as usize);
        assert!(bytes[at..at + len] == wide_bytes(&good));
        assert!(splice(bytes, SectionKind::Bvh4Nodes, Some(&wide_bytes(&good))) == *bytes);
        // Changed nodes without new checksums fail the section's checksum,
        // and with only the section's, the header's.
        let mut nodes = good.clone();
        nodes[0].max_x[0] = f32::NAN;
        let mut raw = bytes.clone();
        raw[at..at + len].copy_from_slice(&wide_bytes(&nodes));
        assert_eq!(parse(&raw), Err(BlobError::Checksum("bvh4-nodes")));
        let sum_at = std::mem::size_of::<Header>()
            + std::mem::size_of::<formats::SectionEntry>()
                * b.sections.iter().position(|s| *s == e).unwrap()
            + 32;
        let sum = formats::checksum(&raw[at..at + len]);
        raw[sum_at..sum_at + 32].copy_from_slice(&sum);
        assert_eq!(parse(&raw), Err(BlobError::Checksum("header")));

        // Without the quantised section, the 4-wide one alone.
        let bytes = &splice(bytes, SectionKind::Bvh4QNodes, None);
        assert_eq!(accel_name(bytes), "bvh4");
        let invalid = |nodes: Option<&[Bvh4Node]>, want: &str| {
            let data = nodes.map(wide_bytes);
            match parse(&splice(bytes, SectionKind::Bvh4Nodes, data.as_deref())) {
                Err(BlobError::Invalid(why)) => assert!(why.contains(want), "{want:?}: {why}"),
                other => panic!("expected an error with {want:?}, got {other:?}"),
            }
        };
        invalid(None, "no BVH");
        invalid(Some(&[]), "no BVH");
        let leaves = slots(&good, true);
        let inner = slots(&good, false);
        assert!(leaves.len() > 20 && inner.len() > 5);
        let first = *leaves
            .iter()
            .find(|&&(i, s)| good[i].child[s] == 0)
            .unwrap();
        let last = *leaves
            .iter()
            .find(|&&(i, s)| (good[i].child[s] + good[i].count[s]) as usize == b.triangles.len())
            .unwrap();
        // Two leaf slots over the same triangles.
        let mut nodes = good.clone();
        let (i, s) = *leaves.iter().find(|&&l| l != first).unwrap();
        nodes[i].child[s] = 0;
        invalid(Some(&nodes), "already in a leaf");
        // A leaf slot that gives up its last triangle, or all of them.
        let mut nodes = good.clone();
        let (i, s) = *leaves.iter().find(|&&(i, s)| good[i].count[s] > 1).unwrap();
        nodes[i].count[s] -= 1;
        invalid(Some(&nodes), "in no BVH4 leaf");
        let mut nodes = good.clone();
        let (i, s) = leaves[leaves.len() / 2];
        (nodes[i].child[s], nodes[i].count[s]) = (BVH4_EMPTY, 0);
        nodes[i].set_slot_box(s, [f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        invalid(Some(&nodes), "in no BVH4 leaf");
        // A range past the end: by one triangle, far, or overflowing.
        let mut nodes = good.clone();
        nodes[last.0].count[last.1] += 1;
        invalid(Some(&nodes), "past the end");
        let mut nodes = good.clone();
        nodes[first.0].child[first.1] = u32::MAX;
        invalid(Some(&nodes), "past the end");
        let mut nodes = good.clone();
        nodes[first.0].count[first.1] = u32::MAX;
        invalid(Some(&nodes), "past the end");
        // An interior child before its parent, at its parent, past the
        // end, or shared with another slot.
        let &(i, s) = inner.last().unwrap();
        for child in [0, i as u32, good.len() as u32] {
            let mut nodes = good.clone();
            nodes[i].child[s] = child;
            invalid(Some(&nodes), "invalid child");
        }
        let mut nodes = good.clone();
        let ((i0, s0), (i1, s1)) = (inner[0], inner[1]);
        nodes[i1].child[s1] = nodes[i0].child[s0];
        invalid(Some(&nodes), "invalid child");
        // A NaN or infinite box, on a leaf slot or an interior one.
        let mut nodes = good.clone();
        nodes[first.0].max_x[first.1] = f32::NAN;
        invalid(Some(&nodes), "non-finite or inverted box");
        let mut nodes = good.clone();
        nodes[i0].min_y[s0] = f32::NAN;
        invalid(Some(&nodes), "non-finite or inverted box");
        let mut nodes = good.clone();
        nodes[last.0].min_z[last.1] = f32::NEG_INFINITY;
        invalid(Some(&nodes), "non-finite or inverted box");
        // An inverted box (min above max) on a leaf slot.
        let mut nodes = good.clone();
        nodes[first.0].min_x[first.1] = nodes[first.0].max_x[first.1] + 1.0;
        invalid(Some(&nodes), "non-finite or inverted box");
        // A node left over after the tree.
        let mut nodes = good.clone();
        nodes.push(good[good.len() - 1]);
        invalid(Some(&nodes), "has no parent");
        // What the loader does not check (box nesting and order), `check4`
        // does: a leaf box that misses its triangles, an interior slot box
        // that misses its child's boxes, an inverted box, slots out of
        // depth-first order, an empty slot before a used one.
        check4(&good, b.triangles).unwrap();
        let mut crafted = vec![];
        let mut nodes = good.clone();
        nodes[first.0].max_x[first.1] = nodes[first.0].min_x[first.1];
        crafted.push(nodes);
        let mut nodes = good.clone();
        nodes[i0].max_y[s0] = nodes[i0].min_y[s0];
        crafted.push(nodes);
        let mut nodes = good.clone();
        nodes[last.0].min_z[last.1] = nodes[last.0].max_z[last.1] + 1.0;
        crafted.push(nodes);
        let mut nodes = good.clone();
        let n = &mut nodes[0];
        let (a, z) = n.slot_box(0);
        let (c, d) = n.slot_box(1);
        n.set_slot_box(0, c, d);
        n.set_slot_box(1, a, z);
        n.child.swap(0, 1);
        n.count.swap(0, 1);
        crafted.push(nodes);
        let mut nodes = good.clone();
        let n = &mut nodes[0];
        (n.child[0], n.count[0]) = (BVH4_EMPTY, 0);
        n.set_slot_box(0, [f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        crafted.push(nodes);
        for (k, nodes) in crafted.iter().enumerate() {
            assert!(check4(nodes, b.triangles).is_err(), "check4 takes case {k}");
        }

        // The same blob relabelled `linear` is rejected for its BVH alone.
        let manifest = formats::Manifest {
            intersector: Intersector::Linear,
            ..b.manifest.clone()
        };
        let relabelled = splice(
            bytes,
            SectionKind::Manifest,
            Some(&formats::encode_manifest(&manifest)),
        );
        match parse(&relabelled) {
            Err(BlobError::Invalid(why)) => assert!(why.contains("intersector is `linear`")),
            other => panic!("a BVH under `linear` gave {other:?}"),
        }
        let without = splice(&relabelled, SectionKind::Bvh4Nodes, None);
        assert_eq!(accel_name(&without), "linear");
    });
    // So is the linear blob of the same soup given the BVH blob's section.
    let lin = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "linear");
    with_blob(&out, |b| {
        let data = wide_bytes(b.bvh4_nodes);
        match parse(&splice(&lin.blob, SectionKind::Bvh4Nodes, Some(&data))) {
            Err(BlobError::Invalid(why)) => assert!(why.contains("intersector is `linear`")),
            other => panic!("a BVH under `linear` gave {other:?}"),
        }
    });
    // An empty scene needs no BVH.
    let (d, empty) = compile_text("<scene/>", &[]);
    let empty = empty.unwrap_or_else(|| panic!("{d}"));
    with_blob(&empty, |b| {
        assert_eq!(b.manifest.intersector, Intersector::Bvh);
        assert!(b.bvh_nodes.is_empty() && b.bvh4_nodes.is_empty());
        assert!(b.bvh4q_nodes.is_empty() && b.bvh8q_nodes.is_empty());
        assert_eq!(Accel::new(b).name(), "linear");
    });
}

/// The quantised section alone (the 4-wide one removed), crafted: every
/// child index, leaf range, scale, origin and slot mask is checked.
#[test]
fn crafted_bvh4qs_are_rejected() {
    let out = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "bvh");
    let out = four_wide(&out, &compile_soup(&mut Rng(9), 500, 10.0, 0.0, "linear"));
    let bytes = splice(&out.blob, SectionKind::Bvh4Nodes, None);
    assert_eq!(parse(&bytes), Ok(()));
    assert_eq!(accel_name(&bytes), "bvh4q");
    with_blob(&out, |b| {
        let good = b.bvh4q_nodes.to_vec();
        let e = entry(b, SectionKind::Bvh4QNodes);
        let entry_bytes = out.blob[e.offset as usize..(e.offset + e.len) as usize].to_vec();
        let ntri = b.triangles.len() as u32;
        // The little-endian layout of the section's records.
        let q_bytes = |nodes: &[Bvh4QNode]| {
            let mut data = Vec::with_capacity(64 * nodes.len());
            for n in nodes {
                data.extend(n.origin.iter().flat_map(|x| x.to_le_bytes()));
                data.extend(n.exp.iter().map(|&e| e as u8));
                data.push(n.used);
                data.extend(n.q);
                data.extend(n.child.iter().flat_map(|x| x.to_le_bytes()));
                data.extend(n.count.iter().flat_map(|x| x.to_le_bytes()));
            }
            data
        };
        assert!(q_bytes(&good) == entry_bytes);
        let invalid = |nodes: &[Bvh4QNode], want: &str| {
            let data = q_bytes(nodes);
            let spliced = splice(&bytes, SectionKind::Bvh4QNodes, Some(&data));
            match parse(&spliced) {
                Err(BlobError::Invalid(why)) => {
                    assert!(
                        why.contains(want) && why.contains("BVH4Q"),
                        "{want:?}: {why}"
                    )
                }
                other => panic!("expected an error with {want:?}, got {other:?}"),
            }
        };
        let slots = |leaf: bool| -> Vec<(usize, usize)> {
            (0..good.len())
                .flat_map(|i| (0..4).map(move |s| (i, s)))
                .filter(|&(i, s)| !good[i].is_empty_slot(s) && (good[i].count[s] > 0) == leaf)
                .collect()
        };
        let (leaves, inner) = (slots(true), slots(false));
        assert!(leaves.len() > 20 && inner.len() > 5);
        let edit = |f: &dyn Fn(&mut Vec<Bvh4QNode>)| {
            let mut n = good.clone();
            f(&mut n);
            n
        };
        let (li, ls) = leaves[leaves.len() / 2];
        let (ii, is) = *inner.last().unwrap();
        let (i0, s0) = inner[0];
        let (i1, s1) = inner[1];
        let other = *leaves
            .iter()
            .find(|&&(i, s)| good[i].child[s] != 0)
            .unwrap();
        invalid(
            &edit(&|n| n[other.0].child[other.1] = 0),
            "already in a leaf",
        );
        invalid(&edit(&|n| n[li].count[ls] = u16::MAX), "past the end");
        invalid(&edit(&|n| n[li].child[ls] = ntri), "past the end");
        invalid(&edit(&|n| n[li].child[ls] = u32::MAX), "past the end");
        for child in [0, ii as u32, good.len() as u32] {
            invalid(&edit(&|n| n[ii].child[is] = child), "invalid child");
        }
        invalid(
            &edit(&|n| n[i1].child[s1] = n[i0].child[s0]),
            "invalid child",
        );
        invalid(
            &edit(&|n| {
                n[li].used &= !(1 << ls);
            }),
            "slot mask",
        );
        invalid(
            &edit(&|n| {
                (n[li].child[ls], n[li].count[ls]) = (BVH4_EMPTY, 0);
            }),
            "slot mask",
        );
        invalid(
            &edit(&|n| {
                (n[li].child[ls], n[li].count[ls]) = (BVH4_EMPTY, 0);
                n[li].used &= !(1 << ls);
            }),
            "in no BVH4Q leaf",
        );
        invalid(&edit(&|n| n[0].used = 0x1f), "slot mask");
        invalid(&edit(&|n| n[li].exp[1] = 120), "scale");
        invalid(&edit(&|n| n[li].exp[1] = -127), "scale");
        invalid(&edit(&|n| n[li].origin[2] = f32::NAN), "origin");
        invalid(&edit(&|n| n[li].origin[0] = f32::INFINITY), "origin");
        invalid(
            &edit(&|n| {
                n[li].q[ls] = 200;
                n[li].q[12 + ls] = 100;
            }),
            "inverted box",
        );
        invalid(
            &edit(&|n| {
                n[li].origin[0] = f32::MAX;
                n[li].exp[0] = 119;
            }),
            "non-finite",
        );
        invalid(&edit(&|n| n.push(good[good.len() - 1])), "has no parent");
    });
}

/// The format still takes a binary BVH: the soup's blob written again with
/// the binary tree its 4-wide one was collapsed from, then crafted.
#[test]
fn crafted_binary_bvhs_are_rejected() {
    let out = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "bvh");
    let out = four_wide(&out, &compile_soup(&mut Rng(9), 500, 10.0, 0.0, "linear"));
    let lin = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "linear");
    with_blob(&out, |b| {
        with_blob(&lin, |l| {
            // Written again as it was, the blob is the compiler's.
            let wide = Some(b.bvh4_nodes);
            let quant = Some(b.bvh4q_nodes);
            assert!(rewrite(b, Intersector::Bvh, None, wide, quant) == out.blob);
            let good = binary_tree("soup", b, l).nodes;
            let binary = rewrite(b, Intersector::Bvh, Some(&good), None, None);
            assert_eq!(accel_name(&binary), "bvh");
            // Both sections: each is checked, the 4-wide one is used.
            let both = rewrite(b, Intersector::Bvh, Some(&good), wide, None);
            assert_eq!(accel_name(&both), "bvh4");
            // All three: the quantised one is used.
            let all = rewrite(b, Intersector::Bvh, Some(&good), wide, quant);
            assert_eq!(accel_name(&all), "bvh4q");
            let mut bad_wide = b.bvh4_nodes.to_vec();
            bad_wide[0].count[0] = u32::MAX;
            let r = parse(&rewrite(
                b,
                Intersector::Bvh,
                Some(&good),
                Some(&bad_wide),
                None,
            ));
            assert!(
                matches!(&r, Err(BlobError::Invalid(w)) if w.contains("BVH4")),
                "{r:?}"
            );
            let mut bad = good.clone();
            bad[0].index = 0;
            let r = parse(&rewrite(b, Intersector::Bvh, Some(&bad), wide, None));
            assert!(
                matches!(&r, Err(BlobError::Invalid(w)) if w.contains("BVH node")),
                "{r:?}"
            );

            let invalid = |nodes: Option<&[BvhNode]>, want: &str| match parse(&rewrite(
                b,
                Intersector::Bvh,
                nodes,
                None,
                None,
            )) {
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
            // A binary BVH in a blob whose intersector is linear.
            match parse(&rewrite(b, Intersector::Linear, Some(&good), None, None)) {
                Err(BlobError::Invalid(why)) => assert!(why.contains("intersector is `linear`")),
                other => panic!("a BVH under `linear` gave {other:?}"),
            }
            assert_eq!(
                accel_name(&rewrite(b, Intersector::Linear, None, None, None)),
                "linear"
            );
        })
    });
}

#[test]
fn kernel_info_prints_the_bvh4() {
    let path = Path::new("scenes/cornell-box.xml");
    let (d, out) = compile(path);
    let out = out.unwrap_or_else(|| panic!("{d}"));
    let lin = compile_as(path, "linear");
    let out = four_wide(&out, &lin);
    with_blob(&out, |b| {
        let s = kernel::info::summary(Path::new("cornell.bin"), b);
        let st = bvh4_stats(b.bvh4_nodes);
        let want = format!(
            "\n  bvh4         {} nodes ({} B), {} leaves of up to {} triangles, max depth {}, SAH cost {:.2}\n",
            st.nodes, st.bytes, st.leaves, st.max_leaf, st.max_depth, st.sah_cost
        );
        assert!(s.contains(&want), "missing {want:?} in\n{s}");
        assert!(!s.contains("\n  bvh "), "a binary BVH line in\n{s}");
        assert!(s.contains("\n  intersector  bvh\n"), "{s}");
        // The leaves are the binary tree's of the IR line.
        let (_, ir_leaves, _, _) = ir_bvh(&out.ir_text).unwrap();
        assert_eq!(st.leaves, ir_leaves);
        // With a binary section, its line, which says what the IR line
        // says; with both, both lines.
        with_blob(&lin, |l| {
            let tree = binary_tree("cornell", b, l);
            let bin = bvh_stats(&tree.nodes);
            assert!(out.ir_text.contains(&ir_line(&bin)));
            let binary_line = info_line("bvh", &bin);
            let wide_line = info_line("bvh4", &st);
            assert_eq!(wide_line, want);
            let summary = |bytes: &[u8]| {
                let buf = AlignedBuf::new(bytes);
                kernel::info::summary(
                    Path::new("cornell.bin"),
                    &Blob::parse(buf.as_bytes()).unwrap(),
                )
            };
            let s = summary(&rewrite(b, Intersector::Bvh, Some(&tree.nodes), None, None));
            assert!(s.contains(&binary_line), "missing {binary_line:?} in\n{s}");
            assert!(!s.contains("\n  bvh4 "), "{s}");
            let s = summary(&rewrite(
                b,
                Intersector::Bvh,
                Some(&tree.nodes),
                Some(b.bvh4_nodes),
                None,
            ));
            assert!(s.contains(&(binary_line.clone() + &wide_line[1..])), "{s}");
        });
    });
}

/// The compiler's 8-wide section, crafted: every child index, leaf range,
/// scale, origin, slot mask, empty-slot marker and reserved word is checked.
#[test]
fn crafted_bvh8qs_are_rejected() {
    let out = compile_soup(&mut Rng(9), 500, 10.0, 0.0, "bvh");
    let bytes = out.blob.clone();
    assert_eq!(accel_name(&bytes), "bvh8q");
    with_blob(&out, |b| {
        let good = b.bvh8q_nodes.to_vec();
        let e = entry(b, SectionKind::Bvh8QNodes);
        let entry_bytes = bytes[e.offset as usize..(e.offset + e.len) as usize].to_vec();
        let ntri = b.triangles.len() as u32;
        // The little-endian layout of the section's records.
        let q_bytes = |nodes: &[Bvh8QNode]| {
            let mut data = Vec::with_capacity(128 * nodes.len());
            for n in nodes {
                data.extend(n.origin.iter().flat_map(|x| x.to_le_bytes()));
                data.extend(n.exp.iter().map(|&e| e as u8));
                data.push(n.used);
                data.extend(n.q);
                data.extend(n.child.iter().flat_map(|x| x.to_le_bytes()));
                data.extend(n.count.iter().flat_map(|x| x.to_le_bytes()));
                data.extend(n._reserved.iter().flat_map(|x| x.to_le_bytes()));
            }
            data
        };
        assert!(q_bytes(&good) == entry_bytes);
        assert!(splice(&bytes, SectionKind::Bvh8QNodes, Some(&entry_bytes)) == bytes);
        let invalid = |nodes: &[Bvh8QNode], want: &str| {
            let spliced = splice(&bytes, SectionKind::Bvh8QNodes, Some(&q_bytes(nodes)));
            match parse(&spliced) {
                Err(BlobError::Invalid(why)) => {
                    assert!(
                        why.contains(want) && why.contains("BVH8Q"),
                        "{want:?}: {why}"
                    )
                }
                other => panic!("expected an error with {want:?}, got {other:?}"),
            }
        };
        let slots = |leaf: bool| -> Vec<(usize, usize)> {
            (0..good.len())
                .flat_map(|i| (0..8).map(move |s| (i, s)))
                .filter(|&(i, s)| !good[i].is_empty_slot(s) && (good[i].count[s] > 0) == leaf)
                .collect()
        };
        let (leaves, inner) = (slots(true), slots(false));
        assert!(
            leaves.len() > 20 && inner.len() > 2,
            "{} {}",
            leaves.len(),
            inner.len()
        );
        let edit = |f: &dyn Fn(&mut Vec<Bvh8QNode>)| {
            let mut n = good.clone();
            f(&mut n);
            n
        };
        // A leaf in the last used slot of its node, so that clearing its
        // mask bit keeps the used slots first.
        let (li, ls) = *leaves
            .iter()
            .find(|&&(i, s)| s == 7 || good[i].is_empty_slot(s + 1))
            .unwrap();
        let (ii, is) = *inner.last().unwrap();
        let (i0, s0) = inner[0];
        let (i1, s1) = inner[1];
        let other = *leaves
            .iter()
            .find(|&&(i, s)| good[i].child[s] != 0)
            .unwrap();
        invalid(
            &edit(&|n| n[other.0].child[other.1] = 0),
            "already in a leaf",
        );
        invalid(&edit(&|n| n[li].count[ls] = u16::MAX), "past the end");
        invalid(&edit(&|n| n[li].child[ls] = ntri), "past the end");
        invalid(&edit(&|n| n[li].child[ls] = u32::MAX), "past the end");
        for child in [0, ii as u32, good.len() as u32] {
            invalid(&edit(&|n| n[ii].child[is] = child), "invalid child");
        }
        invalid(
            &edit(&|n| n[i1].child[s1] = n[i0].child[s0]),
            "invalid child",
        );
        // A cleared mask bit with the slot's child left in place.
        invalid(&edit(&|n| n[li].used &= !(1 << ls)), "not empty");
        // An empty marker in a used slot: an interior child 0 (before its
        // parent) or, with a count, a range past the end.
        invalid(
            &edit(&|n| (n[li].child[ls], n[li].count[ls]) = (BVH4_EMPTY, 0)),
            "invalid child",
        );
        // A slot emptied properly loses its triangles.
        invalid(
            &edit(&|n| {
                (n[li].child[ls], n[li].count[ls]) = (BVH4_EMPTY, 0);
                n[li].used &= !(1 << ls);
                for a in 0..3 {
                    (n[li].q[8 * a + ls], n[li].q[24 + 8 * a + ls]) = (255, 0);
                }
            }),
            "in no BVH8Q leaf",
        );
        // Used slots not first; no used slot at all.
        invalid(&edit(&|n| n[0].used = 0b10), "slot mask");
        invalid(&edit(&|n| n[0].used = 0), "slot mask");
        let full = good.iter().position(|n| n.used != 0xff);
        if let Some(k) = full {
            // Its empty slots then count as used, with inverted boxes.
            invalid(&edit(&|n| n[k].used = 0xff), "inverted box");
        }
        // An empty slot with a box or a count.
        if let Some(k) = full {
            let s = good[k].used.count_ones() as usize;
            invalid(&edit(&|n| n[k].q[24 + s] = 1), "not empty");
            invalid(&edit(&|n| n[k].count[s] = 1), "not empty");
        }
        invalid(&edit(&|n| n[0]._reserved[3] = 1), "reserved");
        invalid(&edit(&|n| n[li].exp[1] = 120), "scale");
        invalid(&edit(&|n| n[li].exp[1] = -127), "scale");
        invalid(&edit(&|n| n[li].origin[2] = f32::NAN), "origin");
        invalid(&edit(&|n| n[li].origin[0] = f32::INFINITY), "origin");
        invalid(
            &edit(&|n| {
                n[li].q[ls] = 200;
                n[li].q[24 + ls] = 100;
            }),
            "inverted box",
        );
        invalid(
            &edit(&|n| {
                n[li].origin[0] = f32::MAX;
                n[li].exp[0] = 119;
            }),
            "non-finite",
        );
        invalid(&edit(&|n| n.push(good[good.len() - 1])), "has no parent");
    });
}
