//! Stage 5, only when the scene's intersector is `bvh`: a binned-SAH BVH
//! over the baked triangles, in the blob's [`BvhNode`] layout.
//!
//! - **Binning** (Wald 2007, as pbrt-v4's `BVHAggregate`): the centroids of a
//!   node's triangles (centres of their boxes) go into [`BINS`] bins (16 for
//!   nodes of up to 256 triangles) along the axis where the centroids spread
//!   most; every plane between two bins is priced with the surface area
//!   heuristic, traversal cost [`TRAVERSAL_COST`] and [`INTERSECTION_COST`]
//!   per triangle, and the cheapest wins. Nodes of at most [`SWEEP_MAX`]
//!   triangles sort them along that axis and price every split instead.
//! - **Leaves**: a node becomes a leaf when it holds one triangle, or when it
//!   holds at most [`MAX_LEAF`] and the SAH says no split pays (with the
//!   traversal step priced at 3 triangle tests (1 in scenes of up to
//!   [`SMALL_SCENE`] triangles, which stay in cache), leaves mostly hold 2 to 6
//!   triangles: a node costs a dependent cache miss, which the kernel's
//!   prefetching hides for leaf triangles but not for the next node; 7 or
//!   8 where the triangles' boxes overlap so much that no split helps).
//!   When all centroids coincide binning
//!   cannot split, and a node with more than [`MAX_LEAF`] triangles is cut
//!   in half by index, so the build always terminates.
//! - **Depth**: below [`MEDIAN_DEPTH`] levels, nodes are split at the object
//!   median, which halves them; the tree is then at most about
//!   `MEDIAN_DEPTH + log2(n / MAX_LEAF)` deep (under 64, the kernel's
//!   traversal stack, for every scene the compiler accepts).
//! - **Boxes** are `f32` unions of the triangles' vertices, so they are
//!   exact and conservative: no rounding ever shrinks one.
//! - **Layout**: nodes depth-first, the left child right after its parent,
//!   `index` the right child; a leaf's triangles are `count` consecutive
//!   entries from `index` of [`Bvh::order`], and the compiler stores the
//!   triangles in that order, so a leaf needs no indirection. Leaf ranges
//!   increase in depth-first order.
//! - **Leaf order keeps bake order where the tree allows**: of two
//!   children, the one holding the earlier triangle (in bake order) comes
//!   first, and a leaf lists its triangles in bake order. A scene whose
//!   triangles are already grouped keeps its order, and ties between
//!   coincident triangles in one leaf go to the earlier one, as with
//!   `linear`.
//! - **Parallel and deterministic**: the two children of a node with more
//!   than [`JOIN_MIN`] triangles are built with `rayon::join`, and large
//!   nodes are binned in parallel chunks. Binning only takes minima, maxima
//!   and integer counts, and partitioning is sequential within a node, so
//!   the tree is the same bit for bit whatever the thread count.

use bytemuck::Zeroable;
use formats::blob::{bvh_stats, BvhStats};
use formats::{BvhNode, Triangle};
use glam::Vec3A;
use rayon::prelude::*;

/// How much work the build puts into the tree (`scenec --bvh-build`): the
/// knob that trades build time against trace time (docs/accuracy.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BuildEffort {
    /// Object-median splits on the widest centroid axis down to leaves of
    /// at most [`MEDIAN_LEAF`] triangles: no cost model at all.
    Median,
    /// Binned SAH with 8 bins at every node, the exact sweep only for
    /// nodes of at most [`MAX_LEAF`] triangles (the leaf decision).
    Fast,
    /// Binned SAH with 32 bins (16 below 256 triangles) and the exact sweep
    /// below [`SWEEP_MAX`] triangles: the default.
    #[default]
    Sah,
}

impl BuildEffort {
    /// Every effort with its command-line name, cheapest first.
    pub const ALL: [(BuildEffort, &'static str); 3] = [
        (BuildEffort::Median, "median"),
        (BuildEffort::Fast, "fast"),
        (BuildEffort::Sah, "sah"),
    ];

    pub fn name(self) -> &'static str {
        BuildEffort::ALL
            .iter()
            .find(|(e, _)| *e == self)
            .map_or("sah", |(_, n)| n)
    }
}

/// Leaf size of [`BuildEffort::Median`].
pub const MEDIAN_LEAF: usize = 4;

/// What every node's split decision reads.
#[derive(Clone, Copy, Debug)]
struct Cfg {
    /// SAH traversal cost.
    tc: f32,
    effort: BuildEffort,
}

/// Most triangles in a leaf.
pub const MAX_LEAF: usize = 8;
/// Bins of a node with more than 256 triangles (16 up to 256).
pub const BINS: usize = 32;
/// Nodes of at most this many triangles try every split between their
/// sorted centroids instead of binning.
pub const SWEEP_MAX: usize = 16;
/// SAH cost of visiting an interior node. 3 (rather than pbrt's 1) makes
/// the 1M-triangle grid of `bench/trace-1m.sh` trace about 15% faster: far
/// fewer nodes (102k instead of 284k 4-wide nodes) for leaves of 4 to 6.
pub const TRAVERSAL_COST: f32 = 3.0;
/// SAH cost of visiting an interior node in a scene of at most
/// [`SMALL_SCENE`] triangles, whose nodes and triangles stay in cache: a
/// node costs about one triangle test there, and the smaller leaves pay
/// (the Cornell box, 32 triangles: 17 leaves of up to 2 instead of 7 of up
/// to 8 in one 8-wide node; its path-traced render 30% faster). Between
/// 32 and 1M triangles only these two ends were measured.
pub const SMALL_TRAVERSAL_COST: f32 = 1.0;
/// Scenes of up to this many triangles use [`SMALL_TRAVERSAL_COST`]
/// (their triangles take at most 144 KiB).
pub const SMALL_SCENE: usize = 4096;

/// The SAH traversal cost for a scene of `n` triangles.
pub fn traversal_cost(n: usize) -> f32 {
    if n <= SMALL_SCENE {
        SMALL_TRAVERSAL_COST
    } else {
        TRAVERSAL_COST
    }
}

/// SAH cost of testing one triangle.
pub const INTERSECTION_COST: f32 = 1.0;
/// Nodes with more triangles than this build their children in parallel.
pub const JOIN_MIN: usize = 4096;
/// Nodes with at least this many triangles are binned in parallel chunks.
const PAR_BIN_MIN: usize = 1 << 16;
/// Triangles per chunk of parallel binning and bounding.
const PAR_CHUNK: usize = 1 << 14;
/// From this depth on, nodes are split at the object median.
pub const MEDIAN_DEPTH: u32 = 32;

/// A built BVH.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Depth-first nodes (empty for a scene without triangles).
    pub nodes: Vec<BvhNode>,
    /// Leaf order: position `k` holds original triangle `order[k]`.
    pub order: Vec<u32>,
    /// Node and leaf counts, depth, SAH cost, bytes.
    pub stats: BvhStats,
}

impl Bvh {
    /// `v` (parallel to the input triangles) rearranged into leaf order.
    pub fn permute<T: Copy + Send + Sync>(&self, v: &[T]) -> Vec<T> {
        debug_assert_eq!(v.len(), self.order.len());
        self.order.par_iter().map(|&i| v[i as usize]).collect()
    }

    /// For each original triangle, its position in leaf order.
    pub fn inverse(&self) -> Vec<u32> {
        let mut inv = vec![0u32; self.order.len()];
        for (k, &i) in self.order.iter().enumerate() {
            inv[i as usize] = k as u32;
        }
        inv
    }
}

/// An axis-aligned box; empty when `lo > hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Aabb {
    lo: Vec3A,
    hi: Vec3A,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: Vec3A::splat(f32::INFINITY),
        hi: Vec3A::splat(f32::NEG_INFINITY),
    };

    #[inline]
    fn grow(&mut self, lo: Vec3A, hi: Vec3A) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }

    #[inline]
    fn union(self, o: Aabb) -> Aabb {
        Aabb {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Half the surface area (0 for an empty box).
    #[inline]
    fn half_area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// One triangle while building: its box and original index.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct Prim {
    lo: [f32; 3],
    idx: u32,
    hi: [f32; 3],
    _pad: u32,
}

impl Prim {
    #[inline]
    fn lo(&self) -> Vec3A {
        Vec3A::from_array(self.lo)
    }
    #[inline]
    fn hi(&self) -> Vec3A {
        Vec3A::from_array(self.hi)
    }
    /// Centre of the box (exactly the same expression everywhere, so a
    /// centroid always falls in the bin it was counted in).
    #[inline]
    fn centroid(&self) -> Vec3A {
        (self.lo() + self.hi()) * 0.5
    }
}

/// A node's box, the box of its triangles' centroids and the lowest
/// original index among them.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    b: Aabb,
    c: Aabb,
    first: u32,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        b: Aabb::EMPTY,
        c: Aabb::EMPTY,
        first: u32::MAX,
    };

    #[inline]
    fn add(&mut self, p: &Prim) {
        self.b.grow(p.lo(), p.hi());
        let c = p.centroid();
        self.c.grow(c, c);
        self.first = self.first.min(p.idx);
    }

    fn union(self, o: Bounds) -> Bounds {
        Bounds {
            b: self.b.union(o.b),
            c: self.c.union(o.c),
            first: self.first.min(o.first),
        }
    }

    fn of(prims: &[Prim]) -> Bounds {
        let seq = |ps: &[Prim]| {
            let mut acc = Bounds::EMPTY;
            for p in ps {
                acc.add(p);
            }
            acc
        };
        if prims.len() >= PAR_BIN_MIN {
            prims
                .par_chunks(PAR_CHUNK)
                .map(seq)
                .reduce(|| Bounds::EMPTY, Bounds::union)
        } else {
            seq(prims)
        }
    }
}

/// One bin: bounds of its triangles and their count.
#[derive(Clone, Copy, Debug)]
struct Bin {
    bounds: Bounds,
    n: u32,
}

impl Bin {
    const EMPTY: Bin = Bin {
        bounds: Bounds::EMPTY,
        n: 0,
    };
}

fn merge_bins<const B: usize>(mut a: [Bin; B], b: [Bin; B]) -> [Bin; B] {
    for (x, y) in a.iter_mut().zip(&b) {
        x.bounds = x.bounds.union(y.bounds);
        x.n += y.n;
    }
    a
}

/// Maps centroids along one axis to `B` bins.
#[derive(Clone, Copy)]
struct Binner<const B: usize> {
    axis: usize,
    origin: f32,
    scale: f32,
}

impl<const B: usize> Binner<B> {
    #[inline]
    fn bin(&self, p: &Prim) -> usize {
        // The same value as `p.centroid()[axis]` (IEEE operations give the
        // same result in SIMD and scalar form), without the lane shuffles.
        let c = (p.lo[self.axis] + p.hi[self.axis]) * 0.5;
        // `as` saturates: a (never expected) NaN or negative goes to bin 0.
        (((c - self.origin) * self.scale) as usize).min(B - 1)
    }

    #[inline]
    fn add(&self, bins: &mut [Bin; B], p: &Prim) {
        let b = &mut bins[self.bin(p)];
        b.bounds.add(p);
        b.n += 1;
    }

    fn fill(&self, prims: &[Prim]) -> [Bin; B] {
        // Two sets of bins, for alternate triangles: neighbours often share
        // a bin, and one set would chain every update to the previous one.
        let seq = |ps: &[Prim]| {
            let mut even = [Bin::EMPTY; B];
            let mut odd = [Bin::EMPTY; B];
            let mut pairs = ps.chunks_exact(2);
            for pair in &mut pairs {
                self.add(&mut even, &pair[0]);
                self.add(&mut odd, &pair[1]);
            }
            if let [p] = pairs.remainder() {
                self.add(&mut even, p);
            }
            merge_bins(even, odd)
        };
        if prims.len() >= PAR_BIN_MIN {
            prims
                .par_chunks(PAR_CHUNK)
                .map(seq)
                .reduce(|| [Bin::EMPTY; B], merge_bins)
        } else {
            seq(prims)
        }
    }
}

/// How a node is split: the left part is `prims[..mid]`.
struct Split {
    mid: usize,
    left: Bounds,
    right: Bounds,
}

/// Reorders `prims` so that those for which `pred` holds come first;
/// returns how many. Sequential and deterministic.
fn partition(prims: &mut [Prim], pred: impl Fn(&Prim) -> bool) -> usize {
    let (mut i, mut j) = (0, prims.len());
    loop {
        while i < j && pred(&prims[i]) {
            i += 1;
        }
        while i < j && !pred(&prims[j - 1]) {
            j -= 1;
        }
        if i >= j {
            return i;
        }
        prims.swap(i, j - 1);
        i += 1;
        j -= 1;
    }
}

/// The split into `prims[..mid]` and `prims[mid..]`, the side holding the
/// earlier triangle moved first.
fn split_at(prims: &mut [Prim], mid: usize) -> Split {
    let (l, r) = prims.split_at(mid);
    let (left, right) = if prims.len() >= PAR_BIN_MIN {
        rayon::join(|| Bounds::of(l), || Bounds::of(r))
    } else {
        (Bounds::of(l), Bounds::of(r))
    };
    if right.first < left.first {
        prims.rotate_left(mid);
        Split {
            mid: prims.len() - mid,
            left: right,
            right: left,
        }
    } else {
        Split { mid, left, right }
    }
}

/// Orders by centroid along `axis`, ties by original index: a total order,
/// so sorting and selecting give one answer.
fn by_centroid(axis: usize) -> impl Fn(&Prim, &Prim) -> std::cmp::Ordering {
    move |a, b| {
        a.centroid()[axis]
            .total_cmp(&b.centroid()[axis])
            .then(a.idx.cmp(&b.idx))
    }
}

/// The object median along `axis`.
fn median_split(prims: &mut [Prim], axis: usize) -> Split {
    let mid = prims.len() / 2;
    prims.select_nth_unstable_by(mid, by_centroid(axis));
    split_at(prims, mid)
}

/// Whether the best split (of SAH cost `cost`, the area-weighted triangle
/// counts of its sides) beats making `prims` a leaf.
fn worth_splitting(n: usize, bounds: &Bounds, cost: f32, tc: f32) -> bool {
    // Both costs scaled by the node's area: no division.
    let area = bounds.b.half_area();
    let split_cost = tc * area + INTERSECTION_COST * cost;
    let leaf_cost = INTERSECTION_COST * n as f32 * area;
    n > MAX_LEAF || split_cost < leaf_cost
}

/// Small nodes: every split between centroids sorted along `axis` (exact
/// SAH, cheaper than setting up bins).
fn sweep_split(prims: &mut [Prim], bounds: &Bounds, axis: usize, tc: f32) -> Option<Split> {
    let n = prims.len();
    debug_assert!((2..=SWEEP_MAX).contains(&n));
    prims.sort_unstable_by(by_centroid(axis));
    let mut right_area = [0f32; SWEEP_MAX];
    let mut acc = Aabb::EMPTY;
    for k in (1..n).rev() {
        acc.grow(prims[k].lo(), prims[k].hi());
        right_area[k] = acc.half_area();
    }
    let mut best = (f32::INFINITY, 0);
    let mut acc = Aabb::EMPTY;
    for k in 1..n {
        acc.grow(prims[k - 1].lo(), prims[k - 1].hi());
        let cost = k as f32 * acc.half_area() + (n - k) as f32 * right_area[k];
        if cost < best.0 {
            best = (cost, k);
        }
    }
    let (cost, k) = best;
    if k == 0 {
        // Only non-finite costs: cut in the middle.
        return (n > MAX_LEAF).then(|| split_at(prims, n / 2));
    }
    worth_splitting(n, bounds, cost, tc).then(|| split_at(prims, k))
}

/// Larger nodes: `B` bins along `axis`.
fn binned_split<const B: usize>(prims: &mut [Prim], bounds: &Bounds, axis: usize) -> Split {
    let n = prims.len();
    let binner = Binner::<B> {
        axis,
        origin: bounds.c.lo[axis],
        scale: B as f32 / (bounds.c.hi[axis] - bounds.c.lo[axis]),
    };
    let bins = binner.fill(prims);
    // Sweep from the right: the area and count of bins[i..].
    let mut right_area = [0f32; B];
    let mut right_n = [0u32; B];
    let mut acc = Aabb::EMPTY;
    let mut acc_n = 0;
    for i in (1..B).rev() {
        acc = acc.union(bins[i].bounds.b);
        acc_n += bins[i].n;
        right_area[i] = acc.half_area();
        right_n[i] = acc_n;
    }
    // Then from the left.
    let mut best = (f32::INFINITY, 0);
    let mut acc = Aabb::EMPTY;
    let mut acc_n = 0;
    for i in 1..B {
        acc = acc.union(bins[i - 1].bounds.b);
        acc_n += bins[i - 1].n;
        if acc_n == 0 || right_n[i] == 0 {
            continue;
        }
        let cost = acc_n as f32 * acc.half_area() + right_n[i] as f32 * right_area[i];
        if cost < best.0 {
            best = (cost, i);
        }
    }
    let k = best.1;
    let side = |bins: &[Bin]| {
        bins.iter()
            .fold(Bounds::EMPTY, |acc, b| acc.union(b.bounds))
    };
    let (low, high) = (side(&bins[..k]), side(&bins[k..]));
    // The side holding the earlier triangle goes first.
    let low_first = low.first <= high.first;
    // `k == 0` cannot happen (the first and last centroids land in
    // different bins) but would be no split: cut by index instead.
    let mid = if k == 0 {
        0
    } else {
        partition(prims, |p| (binner.bin(p) < k) == low_first)
    };
    if mid == 0 || mid == n {
        return split_at(prims, n / 2);
    }
    let (left, right) = if low_first { (low, high) } else { (high, low) };
    Split { mid, left, right }
}

/// Decides whether the node over `prims` is a leaf (`None`) or how it
/// splits (reordering `prims`).
fn split(prims: &mut [Prim], bounds: &Bounds, depth: u32, cfg: Cfg) -> Option<Split> {
    let tc = cfg.tc;
    let n = prims.len();
    if n <= 1 {
        return None;
    }
    let extent = bounds.c.hi - bounds.c.lo;
    let axis = extent.max_position();
    // All centroids coincide (or their spread is too small to divide by).
    if !(extent[axis] > 0.0 && (BINS as f32 / extent[axis]).is_finite()) {
        return (n > MAX_LEAF).then(|| split_at(prims, n / 2));
    }
    if depth >= MEDIAN_DEPTH {
        return (n > MAX_LEAF).then(|| median_split(prims, axis));
    }
    match cfg.effort {
        BuildEffort::Median => (n > MEDIAN_LEAF).then(|| median_split(prims, axis)),
        BuildEffort::Fast => Some(if n <= MAX_LEAF {
            return sweep_split(prims, bounds, axis, tc);
        } else {
            binned_split::<8>(prims, bounds, axis)
        }),
        BuildEffort::Sah => {
            if n <= SWEEP_MAX {
                return sweep_split(prims, bounds, axis, tc);
            }
            // More than MAX_LEAF triangles: always split.
            Some(if n <= 256 {
                binned_split::<16>(prims, bounds, axis)
            } else {
                binned_split::<BINS>(prims, bounds, axis)
            })
        }
    }
}

fn node(b: &Aabb, index: u32, count: u32) -> BvhNode {
    BvhNode {
        min: b.lo.to_array(),
        index,
        max: b.hi.to_array(),
        count,
    }
}

/// Builds the subtree over `prims` (at `offset` in leaf order) into `out`;
/// interior `index` values are positions in `out`.
fn build_seq(
    prims: &mut [Prim],
    offset: u32,
    bounds: &Bounds,
    depth: u32,
    cfg: Cfg,
    out: &mut Vec<BvhNode>,
) {
    let me = out.len();
    out.push(node(&bounds.b, offset, prims.len() as u32));
    match split(prims, bounds, depth, cfg) {
        // A leaf lists its triangles in bake order.
        None => prims.sort_unstable_by_key(|p| p.idx),
        Some(s) => {
            let (l, r) = prims.split_at_mut(s.mid);
            build_seq(l, offset, &s.left, depth + 1, cfg, out);
            out[me].index = out.len() as u32;
            out[me].count = 0;
            build_seq(r, offset + s.mid as u32, &s.right, depth + 1, cfg, out);
        }
    }
}

/// A subtree built in parallel: either a sequentially built chunk (indices
/// relative to its first node) or an interior node over two subtrees (with
/// the total node count).
enum Sub {
    Chunk(Vec<BvhNode>),
    Node(BvhNode, Box<Sub>, Box<Sub>, usize),
}

impl Sub {
    fn len(&self) -> usize {
        match self {
            Sub::Chunk(nodes) => nodes.len(),
            Sub::Node(.., len) => *len,
        }
    }
}

fn build_par(prims: &mut [Prim], offset: u32, bounds: &Bounds, depth: u32, cfg: Cfg) -> Sub {
    if prims.len() <= JOIN_MIN {
        let mut out = Vec::with_capacity(prims.len());
        build_seq(prims, offset, bounds, depth, cfg, &mut out);
        return Sub::Chunk(out);
    }
    // More than MAX_LEAF triangles: `split` always splits.
    let s = split(prims, bounds, depth, cfg).expect("a large node always splits");
    let (l, r) = prims.split_at_mut(s.mid);
    let right_offset = offset + s.mid as u32;
    let (left, right) = rayon::join(
        || build_par(l, offset, &s.left, depth + 1, cfg),
        || build_par(r, right_offset, &s.right, depth + 1, cfg),
    );
    let len = 1 + left.len() + right.len();
    Sub::Node(node(&bounds.b, 0, 0), Box::new(left), Box::new(right), len)
}

/// Writes `sub` into `out` (exactly `sub.len()` nodes), whose first node
/// has index `base`; the two sides of an interior node in parallel.
fn flatten(sub: Sub, out: &mut [BvhNode], base: u32) {
    match sub {
        Sub::Chunk(nodes) => {
            for (o, mut n) in out.iter_mut().zip(nodes) {
                if n.count == 0 {
                    n.index += base;
                }
                *o = n;
            }
        }
        Sub::Node(mut n, left, right, _) => {
            let left_len = left.len();
            n.index = base + 1 + left_len as u32;
            out[0] = n;
            let (l, r) = out[1..].split_at_mut(left_len);
            rayon::join(
                || flatten(*left, l, base + 1),
                || flatten(*right, r, n.index),
            );
        }
    }
}

/// Builds the BVH of `triangles` (any number, including none).
///
/// # Panics
/// With `u32::MAX / 2` triangles or more (the compiler stops at
/// [`crate::bake::MAX_TRIANGLES`]).
pub fn build(triangles: &[Triangle]) -> Bvh {
    build_with(triangles, BuildEffort::Sah)
}

/// [`build`] with the given build effort.
pub fn build_with(triangles: &[Triangle], effort: BuildEffort) -> Bvh {
    assert!(
        triangles.len() < (u32::MAX / 2) as usize,
        "too many triangles for a BVH"
    );
    let mut prims: Vec<Prim> = triangles
        .par_iter()
        .enumerate()
        .map(|(i, t)| {
            let [a, b, c] = t.v.map(Vec3A::from_array);
            Prim {
                lo: a.min(b).min(c).to_array(),
                idx: i as u32,
                hi: a.max(b).max(c).to_array(),
                _pad: 0,
            }
        })
        .collect();
    let mut nodes = Vec::new();
    if !prims.is_empty() {
        let bounds = Bounds::of(&prims);
        let cfg = Cfg {
            tc: traversal_cost(prims.len()),
            effort,
        };
        let tree = build_par(&mut prims, 0, &bounds, 0, cfg);
        nodes = vec![BvhNode::zeroed(); tree.len()];
        flatten(tree, &mut nodes, 0);
    }
    let order = prims.par_iter().map(|p| p.idx).collect();
    let stats = bvh_stats(&nodes);
    Bvh {
        nodes,
        order,
        stats,
    }
}

/// Checks every invariant of a built BVH against the triangles in leaf
/// order (what the blob stores): depth-first layout, each child's box inside
/// its parent's, each leaf's box containing its triangles, leaves of 1 to
/// [`MAX_LEAF`] triangles whose ranges follow each other in depth-first
/// order (so every triangle is in exactly one leaf). For tests.
pub fn check(nodes: &[BvhNode], triangles: &[Triangle]) -> Result<(), String> {
    if nodes.is_empty() {
        return if triangles.is_empty() {
            Ok(())
        } else {
            Err(format!("{} triangles but no nodes", triangles.len()))
        };
    }
    let inside = |inner_lo: &[f32; 3], inner_hi: &[f32; 3], n: &BvhNode| {
        (0..3).all(|a| n.min[a] <= inner_lo[a] && inner_hi[a] <= n.max[a])
    };
    let mut seen = vec![false; triangles.len()];
    let mut next_leaf = 0;
    // Pending right children, each with its parent.
    let mut stack: Vec<(usize, usize)> = Vec::new();
    let mut parent: Option<usize> = None;
    for (i, n) in nodes.iter().enumerate() {
        if let Some(p) = parent {
            if !inside(&n.min, &n.max, &nodes[p]) {
                return Err(format!("node {i} is not inside its parent {p}"));
            }
        }
        if n.count == 0 {
            let r = n.index as usize;
            if r <= i + 1 || r >= nodes.len() {
                return Err(format!("node {i}: right child {r} out of place"));
            }
            stack.push((r, i));
            parent = Some(i);
        } else {
            if n.count as usize > MAX_LEAF {
                return Err(format!("leaf {i} holds {} triangles", n.count));
            }
            let first = n.index as usize;
            let end = first + n.count as usize;
            if end > triangles.len() {
                return Err(format!("leaf {i} runs past the triangles"));
            }
            if first != next_leaf {
                return Err(format!("leaf {i} starts at {first}, not {next_leaf}"));
            }
            next_leaf = end;
            for (t, tri) in triangles.iter().enumerate().take(end).skip(first) {
                if std::mem::replace(&mut seen[t], true) {
                    return Err(format!("triangle {t} is in two leaves"));
                }
                if !tri.v.iter().all(|v| inside(v, v, n)) {
                    return Err(format!("leaf {i} does not contain triangle {t}"));
                }
            }
            match stack.pop() {
                Some((r, p)) if r == i + 1 => parent = Some(p),
                Some((r, _)) => return Err(format!("right child {r} does not follow node {i}")),
                None if i + 1 == nodes.len() => {}
                None => return Err(format!("nodes after the tree ends at {i}")),
            }
        }
    }
    if !stack.is_empty() {
        return Err("unfinished interior nodes".into());
    }
    if let Some(t) = seen.iter().position(|s| !s) {
        return Err(format!("triangle {t} is in no leaf"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64*: a small seeded generator for test data.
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
    }

    fn soup(rng: &mut Rng, n: usize, scale: f32, offset: f32) -> Vec<Triangle> {
        (0..n)
            .map(|_| {
                let c = [rng.uniform(), rng.uniform(), rng.uniform()];
                let size = rng.uniform() * 0.05 + 0.001;
                Triangle {
                    v: [0, 1, 2].map(|_| {
                        [0, 1, 2].map(|a| offset + scale * (c[a] + size * (rng.uniform() - 0.5)))
                    }),
                }
            })
            .collect()
    }

    /// Builds, checks every invariant and returns the BVH.
    fn checked(tris: &[Triangle]) -> Bvh {
        let bvh = build(tris);
        assert_eq!(bvh.order.len(), tris.len());
        let mut sorted = bvh.order.clone();
        sorted.sort_unstable();
        assert!(sorted.iter().enumerate().all(|(k, &i)| k == i as usize));
        let ordered = bvh.permute(tris);
        check(&bvh.nodes, &ordered).unwrap();
        let s = &bvh.stats;
        assert_eq!(s.nodes, bvh.nodes.len() as u64);
        assert_eq!(s.bytes, 32 * s.nodes);
        if !tris.is_empty() {
            assert_eq!(s.nodes, 2 * s.leaves - 1);
            assert!(s.max_depth < 64, "depth {}", s.max_depth);
            assert!(s.sah_cost.is_finite() && s.sah_cost >= 1.0);
        }
        bvh
    }

    #[test]
    fn random_soups_keep_every_invariant() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for n in [2, 3, 5, 8, 9, 17, 100, 1000, 5000, 20_000] {
            let tris = soup(&mut rng, n, 10.0, 0.0);
            let bvh = checked(&tris);
            if n >= 100 {
                // A real hierarchy: small leaves, logarithmic depth.
                assert!(bvh.stats.leaves as usize >= n / MAX_LEAF);
                assert!(bvh.stats.max_depth < 40, "{:?}", bvh.stats);
            }
        }
    }

    /// Every build effort keeps every invariant, and more effort buys a
    /// tree the SAH prices no worse (on a soup where the cost model is
    /// what matters).
    #[test]
    fn every_build_effort_keeps_the_invariants() {
        let mut rng = Rng(0x0bad_cafe_f00d_1234);
        for n in [1, 2, 7, 9, 33, 1000, 20_000] {
            let tris = soup(&mut rng, n, 10.0, 0.0);
            let mut costs = Vec::new();
            for (effort, name) in BuildEffort::ALL {
                let bvh = build_with(&tris, effort);
                assert_eq!(effort.name(), name);
                let ordered = bvh.permute(&tris);
                check(&bvh.nodes, &ordered).unwrap_or_else(|e| panic!("{name}, {n}: {e}"));
                costs.push(bvh.stats.sah_cost);
            }
            if n >= 1000 {
                assert!(
                    costs[2] <= costs[1] * 1.01 && costs[1] <= costs[0],
                    "{n}: {costs:?}"
                );
            }
        }
    }

    #[test]
    fn large_soup_takes_the_parallel_paths() {
        let mut rng = Rng(7);
        // Above PAR_BIN_MIN, so binning and bounding run in chunks.
        let tris = soup(&mut rng, PAR_BIN_MIN + 1234, 100.0, 0.0);
        checked(&tris);
    }

    #[test]
    fn the_tree_does_not_depend_on_the_thread_count() {
        let mut rng = Rng(99);
        let tris = soup(&mut rng, 150_000, 50.0, 0.0);
        let on = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| build(&tris))
        };
        let one = on(1);
        let two = on(2);
        let three = on(3);
        assert!(one == two, "1 and 2 threads differ");
        assert!(one == three, "1 and 3 threads differ");
        assert_eq!(one, build(&tris));
    }

    #[test]
    fn whole_blobs_do_not_depend_on_the_thread_count() {
        use std::fmt::Write;
        let mut rng = Rng(4242);
        let mut obj = String::new();
        for (k, t) in soup(&mut rng, 100_000, 50.0, 0.0).iter().enumerate() {
            for v in &t.v {
                let _ = writeln!(obj, "v {} {} {}", v[0], v[1], v[2]);
            }
            let _ = writeln!(obj, "f {} {} {}", 3 * k + 1, 3 * k + 2, 3 * k + 3);
        }
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("soup.obj"), obj).unwrap();
        let scene = dir.path().join("scene.xml");
        std::fs::write(
            &scene,
            r#"<scene><triangleMesh filename="soup.obj"/></scene>"#,
        )
        .unwrap();
        let on = |threads| {
            let c = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| crate::compile(&scene));
            let d = c.render_diagnostics(false);
            c.output.unwrap_or_else(|| panic!("{d}"))
        };
        let (one, two) = (on(1), on(2));
        assert!(one.blob == two.blob, "1 and 2 threads give different blobs");
        assert!(one.ir_text.contains("\nbvh: "), "{}", one.ir_text);
    }

    #[test]
    fn no_triangles_no_nodes() {
        let bvh = checked(&[]);
        assert!(bvh.nodes.is_empty() && bvh.order.is_empty());
        assert_eq!(bvh.stats.nodes, 0);
        assert_eq!(bvh.stats.leaves, 0);
    }

    #[test]
    fn one_triangle_is_one_leaf() {
        let t = Triangle {
            v: [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        };
        let bvh = checked(&[t]);
        assert_eq!(
            bvh.nodes,
            vec![BvhNode {
                min: [0.0; 3],
                index: 0,
                max: [1.0, 1.0, 0.0],
                count: 1
            }]
        );
        assert_eq!(bvh.order, vec![0]);
        assert_eq!(bvh.stats.max_depth, 0);
        assert_eq!(bvh.stats.sah_cost, 1.0);
    }

    #[test]
    fn identical_triangles_terminate() {
        let t = Triangle {
            v: [[1.0, 2.0, 3.0], [2.0, 2.0, 3.0], [1.0, 3.0, 3.0]],
        };
        for n in [2, 8, 9, 100, 10_000] {
            let bvh = checked(&vec![t; n]);
            assert!(bvh.nodes.len() >= n / MAX_LEAF);
            // Halving by index: depth is logarithmic.
            assert!(bvh.stats.max_depth <= 12, "{:?}", bvh.stats);
        }
    }

    #[test]
    fn triangles_sharing_a_centroid_terminate() {
        // Different triangles, same box centre.
        let tris: Vec<Triangle> = (1..500)
            .map(|k| {
                let s = k as f32;
                Triangle {
                    v: [[-s, -s, 0.0], [s, -s, 0.0], [-s, s, 0.0]],
                }
            })
            .collect();
        checked(&tris);
    }

    #[test]
    fn flat_scenes() {
        let mut rng = Rng(3);
        // Every triangle in the plane z = 2: zero extent on one axis.
        let mut tris = soup(&mut rng, 3000, 10.0, 0.0);
        for t in &mut tris {
            for v in &mut t.v {
                v[2] = 2.0;
            }
        }
        let bvh = checked(&tris);
        assert!(bvh.nodes.iter().all(|n| n.min[2] == 2.0 && n.max[2] == 2.0));
        // A line of triangles along x: two flat axes for the centroids.
        let line: Vec<Triangle> = (0..2000)
            .map(|i| {
                let x = i as f32;
                Triangle {
                    v: [[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x, 1.0, 0.0]],
                }
            })
            .collect();
        let bvh = checked(&line);
        assert!(bvh.stats.max_depth < 20, "{:?}", bvh.stats);
        // Already in spatial order: leaf order is bake order.
        assert!(bvh.order.iter().enumerate().all(|(k, &i)| k == i as usize));
    }

    #[test]
    fn leaf_order_follows_bake_order_where_the_tree_allows() {
        let mut rng = Rng(17);
        let tris = soup(&mut rng, 5000, 10.0, 0.0);
        let bvh = checked(&tris);
        // The range of leaf positions under node `i` and the next node.
        fn walk(bvh: &Bvh, i: usize) -> (std::ops::Range<usize>, usize) {
            let n = &bvh.nodes[i];
            let first = n.index as usize;
            if n.count > 0 {
                let o = &bvh.order[first..first + n.count as usize];
                assert!(o.windows(2).all(|w| w[0] < w[1]), "leaf {i}: {o:?}");
                return (first..first + n.count as usize, i + 1);
            }
            let (l, next) = walk(bvh, i + 1);
            assert_eq!(next, first);
            let (r, next) = walk(bvh, first);
            assert_eq!(l.end, r.start);
            let min = |r: &std::ops::Range<usize>| bvh.order[r.clone()].iter().min().copied();
            assert!(min(&l) < min(&r), "node {i}: the later side comes first");
            (l.start..r.end, next)
        }
        let (all, end) = walk(&bvh, 0);
        assert_eq!((all, end), (0..tris.len(), bvh.nodes.len()));
    }

    #[test]
    fn huge_and_tiny_coordinates() {
        let mut rng = Rng(11);
        for (scale, offset) in [
            (1e-4, 0.0),
            (1e-4, 1e5),
            (1e6, 0.0),
            (1e6, 1e5),
            (1.0, 1e5),
            (1e-4, -1e5),
        ] {
            let tris = soup(&mut rng, 2000, scale, offset);
            checked(&tris);
        }
        // Tiny triangles beside huge ones.
        let mut tris = soup(&mut rng, 1000, 1e-4, 0.0);
        tris.extend(soup(&mut rng, 1000, 1e6, 0.0));
        tris.extend(soup(&mut rng, 1000, 1e-4, 1e5));
        checked(&tris);
    }

    #[test]
    fn geometric_progression_stays_shallow() {
        // Each triangle twice as far as the previous: SAH alone would peel
        // one at a time; the median depth limit keeps the tree shallow.
        let tris: Vec<Triangle> = (0..120)
            .map(|i| {
                let x = 1e-4 * 1.25f32.powi(i);
                Triangle {
                    v: [[x, 0.0, 0.0], [x * 1.01, 0.0, 0.0], [x, x * 0.01, 0.0]],
                }
            })
            .collect();
        let bvh = checked(&tris);
        assert!(bvh.stats.max_depth < 64);
    }

    #[test]
    fn sah_beats_a_single_leaf_on_a_grid() {
        // Two triangles per unit quad on a 64 x 64 grid.
        let mut tris = Vec::new();
        for i in 0..64 {
            for j in 0..64 {
                let (x, z) = (i as f32, j as f32);
                tris.push(Triangle {
                    v: [[x, 0.0, z], [x + 1.0, 0.0, z], [x, 0.0, z + 1.0]],
                });
                tris.push(Triangle {
                    v: [
                        [x + 1.0, 0.0, z],
                        [x + 1.0, 0.0, z + 1.0],
                        [x, 0.0, z + 1.0],
                    ],
                });
            }
        }
        let bvh = checked(&tris);
        let n = tris.len() as f64;
        // About log2(n) traversal steps plus a couple of triangles.
        assert!(bvh.stats.sah_cost < 0.1 * n, "{:?}", bvh.stats);
        assert!(bvh.stats.max_depth <= 16, "{:?}", bvh.stats);
    }

    #[test]
    fn check_rejects_broken_trees() {
        let mut rng = Rng(5);
        let tris = soup(&mut rng, 100, 10.0, 0.0);
        let bvh = build(&tris);
        let ordered = bvh.permute(&tris);
        let mut nodes = bvh.nodes.clone();
        let leaf = nodes.iter().position(|n| n.count > 0).unwrap();
        nodes[leaf].max[0] = nodes[leaf].min[0];
        assert!(check(&nodes, &ordered).is_err());
        let mut nodes = bvh.nodes.clone();
        nodes[0].index += 1;
        assert!(check(&nodes, &ordered).is_err());
        assert!(check(&bvh.nodes, &tris[..99]).is_err());
    }
}
