//! Times closest-hit and any-hit queries of the intersectors a blob can
//! be traced with (its own, and the flat one on tiny scenes where this CPU
//! has AVX-512) on the same rays, in the same process, interleaved:
//! nanoseconds per ray, best and median of RUNS passes over the rays
//! (the rays in memory, no I/O, one thread).
//!
//! ```text
//! cargo run --release -p kernel --example intersectors -- SCENE.bin RAYS.bin [RUNS]
//! ```
//! RAYS.bin: 24 bytes per ray (ox oy oz dx dy dz, f32), as `kernel trace`
//! reads (`bench/gen_rays.py` writes them).

use kernel::geometry::{Accel, FlatIntersector, Hit, Intersector, Ray};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(scene), Some(rays)) = (args.get(1), args.get(2)) else {
        return Err("usage: intersectors SCENE.bin RAYS.bin [RUNS]".into());
    };
    let runs: usize = args.get(3).map_or(Ok(9), |s| s.parse())?;
    let file = kernel::load::open(scene.as_ref())?;
    let blob = file.parse()?;
    let bytes = std::fs::read(rays)?;
    let f: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let queries: Vec<(Ray, f32)> = f
        .chunks_exact(6)
        .map(|r| {
            let ray = Ray::new(
                glam::Vec3::new(r[0], r[1], r[2]),
                glam::Vec3::new(r[3], r[4], r[5]),
            );
            (ray, f32::INFINITY)
        })
        .collect();
    let mut accels: Vec<(String, Accel)> = vec![("blob".into(), Accel::new(&blob))];
    if let Some(f) = FlatIntersector::new(blob.triangles, blob.tri_info) {
        accels.push(("flat".into(), Accel::Flat(f)));
    }
    let n = queries.len();
    let mut closest: Vec<Vec<f64>> = vec![vec![]; accels.len()];
    let mut any: Vec<Vec<f64>> = vec![vec![]; accels.len()];
    let mut hits = vec![None::<Hit>; n];
    let mut anys = vec![false; n];
    let mut reference: Option<(Vec<Option<Hit>>, Vec<bool>)> = None;
    for _ in 0..runs {
        for (k, (name, a)) in accels.iter().enumerate() {
            let t = Instant::now();
            a.closest_hits(&queries, &mut hits);
            closest[k].push(t.elapsed().as_secs_f64() * 1e9 / n as f64);
            let t = Instant::now();
            a.any_hits(&queries, &mut anys);
            any[k].push(t.elapsed().as_secs_f64() * 1e9 / n as f64);
            match &reference {
                None => reference = Some((hits.clone(), anys.clone())),
                Some((h, y)) => {
                    if *h != hits || *y != anys {
                        return Err(format!("{name} disagrees with {}", accels[0].0).into());
                    }
                }
            }
        }
    }
    println!(
        "{} rays, {} triangles, {runs} runs: ns per ray, best / median",
        n,
        blob.triangles.len()
    );
    for (k, (name, a)) in accels.iter().enumerate() {
        let stat = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            (v[0], v[v.len() / 2])
        };
        let (cb, cm) = stat(&mut closest[k]);
        let (ab, am) = stat(&mut any[k]);
        println!(
            "{name:>12} ({:>6}): closest {cb:6.1} / {cm:6.1}   any {ab:6.1} / {am:6.1}",
            a.name()
        );
    }
    Ok(())
}
