//! The binary BVH collapsed into a 4-wide one for the kernel.
//!
//! [`collapse4`] turns the depth-first binary [`BvhNode`]s of the SAH
//! builder into [`Bvh4Node`]s as Embree and pbrt-style wide BVHs do: each
//! wide node starts from the two children of a binary node and repeatedly
//! replaces the interior child with the largest surface area by its own two
//! children, until it has four children or only leaves are left. Leaves are
//! kept as they are (same triangle ranges, so the triangle order of the
//! binary build stays valid) and boxes are copied, never recomputed, so
//! every wide box is exactly a binary box.
//!
//! The output is depth-first (pre-order, root at 0, every child after its
//! parent) with a node's used slots in the binary tree's depth-first order
//! and unused slots last ([`formats::BVH4_EMPTY`], an inverted box).

use formats::{Bvh4Node, Bvh8QNode, BvhNode};
use rayon::prelude::*;

/// Surface area (half of it: only comparisons matter) of a binary node's box.
fn half_area(n: &BvhNode) -> f32 {
    let d: [f32; 3] = std::array::from_fn(|a| (n.max[a] - n.min[a]).max(0.0));
    d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
}

/// The binary nodes that become the children of the wide node made from
/// binary node `b`, in depth-first order.
fn gather<const W: usize>(nodes: &[BvhNode], b: usize) -> ([usize; W], usize) {
    let mut slots = [0usize; W];
    if nodes[b].count > 0 {
        // A lone leaf (the whole tree): one slot.
        slots[0] = b;
        return (slots, 1);
    }
    slots[0] = b + 1;
    slots[1] = nodes[b].index as usize;
    let mut n = 2;
    while n < W {
        // The interior child with the largest area; ties go to the first.
        let mut pick: Option<usize> = None;
        for s in 0..n {
            let c = &nodes[slots[s]];
            if c.count == 0 && pick.is_none_or(|p| half_area(c) > half_area(&nodes[slots[p]])) {
                pick = Some(s);
            }
        }
        let Some(p) = pick else { break };
        let c = slots[p];
        slots[p] = c + 1;
        slots[n] = nodes[c].index as usize;
        n += 1;
    }
    slots[..n].sort_unstable();
    (slots, n)
}

/// Collapses a binary depth-first BVH (as validated by `formats::Blob`:
/// interior nodes have `count == 0`, the left child next and the right
/// child at `index`) into a 4-wide depth-first BVH over the same triangles.
/// An empty input gives an empty output.
pub fn collapse4(nodes: &[BvhNode]) -> Vec<Bvh4Node> {
    let mut out: Vec<Bvh4Node> = Vec::with_capacity(nodes.len() / 2 + 1);
    if nodes.is_empty() {
        return out;
    }
    // Binary nodes still to turn into wide nodes, with the parent slot that
    // will point at them; popped in pre-order.
    let mut work: Vec<(usize, Option<(usize, usize)>)> = vec![(0, None)];
    while let Some((b, parent)) = work.pop() {
        let me = out.len();
        if let Some((p, s)) = parent {
            out[p].child[s] = me as u32;
        }
        let (slots, n) = gather::<4>(nodes, b);
        let mut node = Bvh4Node::EMPTY;
        for (s, &c) in slots[..n].iter().enumerate() {
            let c = &nodes[c];
            node.set_slot_box(s, c.min, c.max);
            if c.count > 0 {
                node.child[s] = c.index;
                node.count[s] = c.count;
            } else {
                // Patched when the child is emitted.
                node.child[s] = 0;
            }
        }
        out.push(node);
        // Reversed, so that the first interior child is emitted next.
        for (s, &c) in slots[..n].iter().enumerate().rev() {
            if nodes[c].count == 0 {
                work.push((c, Some((me, s))));
            }
        }
    }
    out
}

/// As [`collapse4`] with up to 8 children per node, quantised
/// ([`Bvh8QNode::quantise`]). `None` when a node does not quantise (a leaf
/// of more than `u16::MAX` triangles or a non-finite box).
///
/// The top `PAR_DEPTH` wide levels collapse their children's subtrees in
/// parallel (rayon) and concatenate them; below that a subtree is collapsed
/// by one sequential pass. Both give the same pre-order layout, so the
/// output does not depend on the thread count.
pub fn collapse8(nodes: &[BvhNode]) -> Option<Vec<Bvh8QNode>> {
    if nodes.is_empty() {
        return Some(Vec::new());
    }
    collapse8_par(nodes, 0, 0)
}

/// Wide levels whose child subtrees are collapsed in parallel (up to
/// `8^PAR_DEPTH` tasks).
const PAR_DEPTH: u32 = 2;

/// The binary nodes of a wide node's interior children with their slots
/// (the first `.1` entries are used).
type Interior8 = ([(usize, usize); 8], usize);

/// The wide node made from binary node `b`: its slots (interior children
/// pointing at 0, patched by the caller) and the binary nodes of its
/// interior children, in slot order with their slots.
fn wide8(nodes: &[BvhNode], b: usize) -> Option<(Bvh8QNode, Interior8)> {
    let (slots, n) = gather::<8>(nodes, b);
    let mut used = [([0.0f32; 3], [0.0f32; 3], 0u32, 0u32); 8];
    let mut interior = [(0usize, 0usize); 8];
    let mut ni = 0;
    for (s, (u, &c)) in used.iter_mut().zip(&slots[..n]).enumerate() {
        let node = &nodes[c];
        // Interior children are patched when they are emitted.
        let child = if node.count > 0 { node.index } else { 0 };
        *u = (node.min, node.max, child, node.count);
        if node.count == 0 {
            interior[ni] = (c, s);
            ni += 1;
        }
    }
    Some((Bvh8QNode::quantise(&used[..n])?, (interior, ni)))
}

fn collapse8_par(nodes: &[BvhNode], b: usize, depth: u32) -> Option<Vec<Bvh8QNode>> {
    if depth >= PAR_DEPTH {
        return collapse8_seq(nodes, b);
    }
    let (root, (interior, ni)) = wide8(nodes, b)?;
    let subs: Vec<Option<Vec<Bvh8QNode>>> = interior[..ni]
        .par_iter()
        .map(|&(c, _)| collapse8_par(nodes, c, depth + 1))
        .collect();
    let mut out = Vec::with_capacity(1 + subs.iter().flatten().map(Vec::len).sum::<usize>());
    out.push(root);
    for (sub, &(_, s)) in subs.into_iter().zip(&interior[..ni]) {
        let sub = sub?;
        let base = out.len() as u32;
        out[0].child[s] = base;
        out.extend(sub.into_iter().map(|mut n| {
            for k in 0..8 {
                if !n.is_empty_slot(k) && n.count[k] == 0 {
                    n.child[k] += base;
                }
            }
            n
        }));
    }
    Some(out)
}

/// The wide subtree of binary node `b` in one sequential pass (pre-order,
/// indices relative to its first node).
fn collapse8_seq(nodes: &[BvhNode], b: usize) -> Option<Vec<Bvh8QNode>> {
    let mut out: Vec<Bvh8QNode> = Vec::new();
    let mut work: Vec<(usize, Option<(usize, usize)>)> = vec![(b, None)];
    while let Some((b, parent)) = work.pop() {
        let me = out.len();
        if let Some((p, s)) = parent {
            out[p].child[s] = me as u32;
        }
        let (node, (interior, ni)) = wide8(nodes, b)?;
        out.push(node);
        // Reversed, so that the first interior child is emitted next.
        for &(c, s) in interior[..ni].iter().rev() {
            work.push((c, Some((me, s))));
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::BVH4_EMPTY;

    /// A binary BVH over `n` unit boxes along x, median split, `leaf`
    /// triangles per leaf at most, depth-first.
    fn binary(n: u32, leaf: u32) -> Vec<BvhNode> {
        fn build(first: u32, n: u32, leaf: u32, out: &mut Vec<BvhNode>) -> u32 {
            let me = out.len();
            out.push(BvhNode {
                min: [first as f32, 0.0, 0.0],
                index: first,
                max: [(first + n) as f32, 1.0, 1.0],
                count: n,
            });
            if n > leaf {
                let half = n / 2;
                build(first, half, leaf, out);
                let r = build(first + half, n - half, leaf, out);
                out[me].index = r;
                out[me].count = 0;
            }
            me as u32
        }
        let mut out = vec![];
        if n > 0 {
            build(0, n, leaf, &mut out);
        }
        out
    }

    /// Checks the structure of a collapsed tree; returns the triangles
    /// each leaf holds, in depth-first order.
    fn check(wide: &[Bvh4Node], ntri: u32) -> Vec<u32> {
        let mut tris = vec![];
        let mut referenced = vec![0u32; wide.len()];
        for (i, n) in wide.iter().enumerate() {
            let used = (0..4).filter(|&s| !n.is_empty_slot(s)).count();
            assert!(used >= 1);
            // Used slots first; empty ones have an inverted box.
            for s in 0..4 {
                if s < used {
                    assert!(!n.is_empty_slot(s));
                } else {
                    assert_eq!(n.child[s], BVH4_EMPTY);
                    assert_eq!(n.slot_box(s), ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]));
                }
            }
            for s in 0..used {
                if n.count[s] == 0 {
                    let c = n.child[s] as usize;
                    assert!(c > i && c < wide.len(), "node {i} slot {s} -> {c}");
                    referenced[c] += 1;
                    // The slot's box contains every box of the child.
                    let (lo, hi) = n.slot_box(s);
                    for cs in (0..4).filter(|&cs| !wide[c].is_empty_slot(cs)) {
                        let (clo, chi) = wide[c].slot_box(cs);
                        for a in 0..3 {
                            assert!(lo[a] <= clo[a] && chi[a] <= hi[a]);
                        }
                    }
                }
            }
        }
        assert!(referenced[0] == 0 && referenced[1..].iter().all(|&r| r == 1));
        // Leaves in depth-first traversal order.
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = &wide[i];
            for s in (0..4).rev().filter(|&s| !n.is_empty_slot(s)) {
                if n.count[s] == 0 {
                    stack.push(n.child[s] as usize);
                }
            }
            // Leaves of this node before its subtrees only matter for the
            // set, so collect all of them here.
            for s in (0..4).filter(|&s| !n.is_empty_slot(s) && n.count[s] > 0) {
                tris.extend(n.child[s]..n.child[s] + n.count[s]);
            }
        }
        tris.sort_unstable();
        assert_eq!(tris, (0..ntri).collect::<Vec<_>>(), "every triangle once");
        tris
    }

    #[test]
    fn empty_and_lone_leaf() {
        assert!(collapse4(&[]).is_empty());
        let one = binary(3, 4);
        assert_eq!(one.len(), 1);
        let wide = collapse4(&one);
        assert_eq!(wide.len(), 1);
        assert_eq!((wide[0].child[0], wide[0].count[0]), (0, 3));
        check(&wide, 3);
    }

    #[test]
    fn every_triangle_exactly_once_and_boxes_nest() {
        for (n, leaf) in [(2, 1), (3, 1), (5, 1), (7, 2), (64, 1), (100, 4), (1000, 3)] {
            let b = binary(n, leaf);
            let wide = collapse4(&b);
            check(&wide, n);
            // A full binary tree of L leaves has L - 1 interior nodes; each
            // wide node absorbs one to three of them.
            let interior = b.iter().filter(|x| x.count == 0).count();
            assert!(
                wide.len() <= interior && wide.len() >= interior.div_ceil(3),
                "{n}"
            );
        }
    }

    #[test]
    fn balanced_tree_fills_every_slot() {
        // 64 leaves, balanced: 1 + 4 + 16 nodes, all full.
        let wide = collapse4(&binary(64, 1));
        assert_eq!(wide.len(), 21);
        assert!(wide.iter().all(|n| (0..4).all(|s| !n.is_empty_slot(s))));
    }

    #[test]
    fn the_larger_grandchild_is_pulled_up() {
        // Root: left = leaf 0 (small), right = interior (large) with two
        // interior children. Greedy by area opens the right child first,
        // then the larger of its children.
        let node = |min: f32, max: f32, index: u32, count: u32| BvhNode {
            min: [min, 0.0, 0.0],
            index,
            max: [max, 1.0, 1.0],
            count,
        };
        let b = vec![
            node(0.0, 10.0, 2, 0), // 0: root
            node(0.0, 1.0, 0, 1),  // 1: leaf tri 0
            node(1.0, 10.0, 6, 0), // 2: interior
            node(1.0, 2.0, 5, 0),  // 3: small interior
            node(1.0, 1.5, 1, 1),  // 4
            node(1.5, 2.0, 2, 1),  // 5
            node(2.0, 10.0, 8, 0), // 6: large interior
            node(2.0, 6.0, 3, 1),  // 7
            node(6.0, 10.0, 4, 1), // 8
        ];
        let wide = collapse4(&b);
        check(&wide, 5);
        // Slots: leaf 0, small interior (3), leaves 7 and 8.
        let r = &wide[0];
        assert_eq!(r.count, [1, 0, 1, 1]);
        assert_eq!([r.child[0], r.child[2], r.child[3]], [0, 3, 4]);
        assert_eq!(wide.len(), 2);
        assert_eq!(wide[1].count, [1, 1, 0, 0]);
    }
}
