//! Binary BVH against the 4-wide BVH (SIMD and scalar child tests) on about
//! a million triangles with incoherent rays, one thread.
//!
//! `cargo bench -p kernel --bench bvh4` — divan prints the time of one batch
//! of rays and the rate in items (rays) per second.
//!
//! Scenes (built once, in the bench): `grid`, the 708 x 708 quad height
//! field of `bench/gen_grid_obj.py` (1,002,528 triangles), and `soup`,
//! 1,000,000 random triangles of size ~0.01 in the unit cube. Both get the
//! same binary BVH (binned SAH, leaves of up to 4 triangles), collapsed by
//! `scenec::accel_wide::collapse4` for the wide variants; nodes and
//! triangles are 64-byte aligned as in a mapped blob. Rays start at random
//! points (above the grid, inside the soup) in uniformly random directions;
//! shadow rays (`t_max = 1`) go from just above the grid's surface to random
//! points higher up, or between two random points of the soup.

use divan::counter::ItemsCount;
use divan::Bencher;
use formats::{Bvh4Node, BvhNode, Triangle};
use glam::Vec3;
use kernel::geometry::{Bvh4Intersector, BvhIntersector, Intersector, Ray, Simd};
use kernel::sampling::Rng;
use std::sync::LazyLock;

fn main() {
    divan::main();
}

/// Pod records copied into a 64-byte aligned buffer.
struct Aligned {
    bytes: Vec<u8>,
    at: usize,
    len: usize,
}

impl Aligned {
    fn new<T: bytemuck::Pod>(v: &[T]) -> Aligned {
        let src: &[u8] = bytemuck::cast_slice(v);
        let mut bytes = vec![0u8; src.len() + 64];
        let at = bytes.as_ptr().align_offset(64);
        bytes[at..at + src.len()].copy_from_slice(src);
        Aligned {
            bytes,
            at,
            len: src.len(),
        }
    }

    fn get<T: bytemuck::Pod>(&self) -> &[T] {
        bytemuck::cast_slice(&self.bytes[self.at..self.at + self.len])
    }
}

struct Scene {
    triangles: Aligned,
    bvh2: Aligned,
    bvh4: Aligned,
    closest: Vec<(Ray, f32)>,
    shadow: Vec<(Ray, f32)>,
}

impl Scene {
    /// `origin` gives closest-hit ray origins, `shadow` the two ends of a
    /// shadow ray; `rays` rays of each.
    fn new(
        name: &str,
        tris: Vec<Triangle>,
        rays: usize,
        origin: impl Fn(&mut Rng) -> Vec3,
        shadow: impl Fn(&mut Rng) -> (Vec3, Vec3),
    ) -> Scene {
        let start = std::time::Instant::now();
        let (tris, nodes) = build_bvh2(tris);
        let built = start.elapsed();
        let start = std::time::Instant::now();
        let wide = scenec::accel_wide::collapse4(&nodes);
        let collapsed = start.elapsed();
        let mut rng = Rng::new(0x5eed, 1);
        let closest = (0..rays)
            .map(|_| (Ray::new(origin(&mut rng), sphere(&mut rng)), f32::INFINITY))
            .collect();
        let shadow = (0..rays)
            .map(|_| {
                let (from, to) = shadow(&mut rng);
                (Ray::new(from, to - from), 1.0)
            })
            .collect();
        let leaves = nodes.iter().filter(|n| n.count > 0).count();
        eprintln!(
            "{name}: {} triangles, BVH2 {} nodes ({} leaves, {:.1} MB, built in {:.2?}), \
             BVH4 {} nodes ({:.1} MB, collapsed in {:.2?}); child test detected: {}",
            tris.len(),
            nodes.len(),
            leaves,
            (nodes.len() * 32) as f64 / 1e6,
            built,
            wide.len(),
            (wide.len() * 128) as f64 / 1e6,
            collapsed,
            Simd::detect().name(),
        );
        Scene {
            triangles: Aligned::new(&tris),
            bvh2: Aligned::new(&nodes),
            bvh4: Aligned::new(&wide),
            closest,
            shadow,
        }
    }
}

fn sphere(rng: &mut Rng) -> Vec3 {
    let z = 1.0 - 2.0 * rng.uniform();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * rng.uniform();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

static GRID: LazyLock<Scene> = LazyLock::new(|| {
    let n = 708usize;
    let height = |x: f32, z: f32| 0.05 * (6.0 * x).sin() * (6.0 * z).cos();
    let vertex = |i: usize, j: usize| {
        let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
        [x, height(x, z), z]
    };
    let mut tris = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (
                vertex(i, j),
                vertex(i + 1, j),
                vertex(i + 1, j + 1),
                vertex(i, j + 1),
            );
            tris.push(Triangle { v: [a, d, c] });
            tris.push(Triangle { v: [a, c, b] });
        }
    }
    // Closest hit: from above the surface in every direction. Shadow
    // rays: from just above the surface to a random point higher up (as
    // for light sampling); some are blocked by the waves.
    let above = move |rng: &mut Rng| {
        let (x, z) = (rng.uniform(), rng.uniform());
        Vec3::new(x, height(x, z) + 1e-3, z)
    };
    Scene::new(
        "grid",
        tris,
        1 << 16,
        |rng| Vec3::new(rng.uniform(), 0.06 + 0.3 * rng.uniform(), rng.uniform()),
        move |rng| {
            let light = Vec3::new(rng.uniform(), 0.6 + 0.4 * rng.uniform(), rng.uniform());
            (above(rng), light)
        },
    )
});

static SOUP: LazyLock<Scene> = LazyLock::new(|| {
    let mut rng = Rng::new(0x50a9, 2);
    let tris = (0..1_000_000)
        .map(|_| {
            let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
            Triangle {
                v: std::array::from_fn(|_| {
                    let j = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5;
                    (c + 0.01 * j).to_array()
                }),
            }
        })
        .collect();
    let inside = |rng: &mut Rng| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
    Scene::new("soup", tris, 1 << 13, inside, move |rng| {
        (inside(rng), inside(rng))
    })
});

const VARIANTS: [&str; 4] = ["bvh2", "bvh4-scalar", "bvh4-sse4.1", "bvh4-avx2"];

#[derive(Clone, Copy)]
enum Query {
    Closest,
    Any,
}

fn run(bencher: Bencher, scene: &Scene, variant: &str, query: Query) {
    let triangles = scene.triangles.get();
    let rays = match query {
        Query::Closest => &scene.closest,
        Query::Any => &scene.shadow,
    };
    let simd = match variant {
        "bvh2" => {
            let bvh = BvhIntersector {
                triangles,
                nodes: scene.bvh2.get::<BvhNode>(),
                order: &[],
            };
            return time(bencher, &bvh, rays, query);
        }
        "bvh4-scalar" => Simd::Scalar,
        "bvh4-sse4.1" => Simd::Sse41,
        _ => Simd::Avx2,
    };
    match Bvh4Intersector::with_simd(triangles, scene.bvh4.get::<Bvh4Node>(), simd) {
        Some(bvh) => time(bencher, &bvh, rays, query),
        None => eprintln!("{variant}: not supported by this CPU, skipped"),
    }
}

fn time<I: Intersector>(bencher: Bencher, accel: &I, rays: &[(Ray, f32)], query: Query) {
    bencher.counter(ItemsCount::new(rays.len())).bench(|| {
        let mut hits = 0u32;
        for (ray, t_max) in rays {
            let hit = match query {
                Query::Closest => accel.closest_hit(ray, *t_max).is_some(),
                Query::Any => accel.any_hit(ray, *t_max),
            };
            hits += hit as u32;
        }
        divan::black_box(hits)
    });
}

#[divan::bench(args = VARIANTS, sample_count = 25, sample_size = 1)]
fn grid_closest(bencher: Bencher, variant: &str) {
    run(bencher, &GRID, variant, Query::Closest);
}

#[divan::bench(args = VARIANTS, sample_count = 25, sample_size = 1)]
fn grid_any(bencher: Bencher, variant: &str) {
    run(bencher, &GRID, variant, Query::Any);
}

#[divan::bench(args = VARIANTS, sample_count = 25, sample_size = 1)]
fn soup_closest(bencher: Bencher, variant: &str) {
    run(bencher, &SOUP, variant, Query::Closest);
}

#[divan::bench(args = VARIANTS, sample_count = 25, sample_size = 1)]
fn soup_any(bencher: Bencher, variant: &str) {
    run(bencher, &SOUP, variant, Query::Any);
}

/// A binary BVH by binned SAH (32 bins, leaves of up to 4 triangles),
/// depth-first as in the blob. Returns the triangles in BVH order.
fn build_bvh2(tris: Vec<Triangle>) -> (Vec<Triangle>, Vec<BvhNode>) {
    let boxes: Vec<(Vec3, Vec3)> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.v.map(Vec3::from_array);
            (a.min(b).min(c), a.max(b).max(c))
        })
        .collect();
    let mut items: Vec<u32> = (0..tris.len() as u32).collect();
    let mut nodes = Vec::with_capacity(tris.len() / 2);
    if !items.is_empty() {
        build(&boxes, &mut items, 0, &mut nodes);
    }
    (items.iter().map(|&i| tris[i as usize]).collect(), nodes)
}

fn half_area(lo: Vec3, hi: Vec3) -> f32 {
    let d = (hi - lo).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

fn build(boxes: &[(Vec3, Vec3)], items: &mut [u32], first: u32, nodes: &mut Vec<BvhNode>) -> u32 {
    const BINS: usize = 32;
    let me = nodes.len();
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    let (mut clo, mut chi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for &i in items.iter() {
        let (a, b) = boxes[i as usize];
        lo = lo.min(a);
        hi = hi.max(b);
        clo = clo.min(a + b);
        chi = chi.max(a + b);
    }
    nodes.push(BvhNode {
        min: lo.to_array(),
        index: first,
        max: hi.to_array(),
        count: items.len() as u32,
    });
    if items.len() <= 4 {
        return me as u32;
    }
    let axis = (chi - clo).max_position();
    let extent = chi[axis] - clo[axis];
    let mut mid = items.len() / 2;
    if extent > 0.0 {
        let bin = |i: u32| {
            let (a, b) = boxes[i as usize];
            (((a + b)[axis] - clo[axis]) / extent * BINS as f32).clamp(0.0, BINS as f32 - 1.0)
                as usize
        };
        let mut count = [0usize; BINS];
        let mut blo = [Vec3::INFINITY; BINS];
        let mut bhi = [Vec3::NEG_INFINITY; BINS];
        for &i in items.iter() {
            let k = bin(i);
            count[k] += 1;
            blo[k] = blo[k].min(boxes[i as usize].0);
            bhi[k] = bhi[k].max(boxes[i as usize].1);
        }
        // Cost of splitting after bin k: left and right area times count.
        let mut left = [0.0f32; BINS];
        let (mut l, mut h, mut n) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0);
        for k in 0..BINS - 1 {
            l = l.min(blo[k]);
            h = h.max(bhi[k]);
            n += count[k];
            left[k] = half_area(l, h) * n as f32;
        }
        let (mut l, mut h, mut n) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0);
        let mut best = (f32::INFINITY, 0);
        for k in (0..BINS - 1).rev() {
            l = l.min(blo[k + 1]);
            h = h.max(bhi[k + 1]);
            n += count[k + 1];
            let cost = left[k] + half_area(l, h) * n as f32;
            if cost < best.0 {
                best = (cost, k);
            }
        }
        let mut at = 0;
        for j in 0..items.len() {
            if bin(items[j]) <= best.1 {
                items.swap(at, j);
                at += 1;
            }
        }
        if at > 0 && at < items.len() {
            mid = at;
        }
    }
    let (l, r) = items.split_at_mut(mid);
    build(boxes, l, first, nodes);
    let right = build(boxes, r, first + mid as u32, nodes);
    nodes[me].index = right;
    nodes[me].count = 0;
    me as u32
}
