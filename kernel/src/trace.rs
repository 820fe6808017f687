//! `kernel trace`: trace a file of rays against a blob's intersector and
//! time it, for benchmarks and for comparing against other ray tracers.
//!
//! ```text
//! kernel trace SCENE.bin --rays RAYS.bin [--any-hit] [--threads N] [--out HITS.bin]
//! ```
//!
//! **Rays file.** Little-endian `f32` records `ox oy oz dx dy dz`, 24 bytes
//! per ray, nothing else (no header). A length that is not a multiple of 24,
//! or a record with a non-finite component, is bad input. The direction need
//! not be unit length: `t` is measured in units of `d`, as in [`Ray`]. A zero
//! direction hits nothing.
//!
//! **Queries.** Every ray is traced with `t` in `(0, +inf)`: the closest hit
//! by default ([`Intersector::closest_hit`]), or any hit
//! ([`Intersector::any_hit`], which stops at the first triangle found).
//!
//! **Hits file** (`--out`). Per ray, in ray order, 8 bytes little-endian:
//! `t` (`f32`) then the triangle (`u32`, an index into the blob's triangles,
//! which are in BVH order when the blob has a BVH).
//!
//! | query | hit | miss |
//! |---|---|---|
//! | closest hit | `t` of the hit, its triangle | `+inf`, `u32::MAX` |
//! | any hit | `0.0`, `u32::MAX` | `+inf`, `u32::MAX` |
//!
//! The any-hit query answers only *whether* something is hit, not where or
//! which triangle, so a hit is written as `t = 0` with no triangle. The file
//! is written to a temporary file beside it and renamed into place, so it is
//! either complete or absent.
//!
//! **Timing.** [`trace`] times only the loop over the rays (the rays are read,
//! the output allocated and the thread pool built before the clock starts).
//! [`FirstRay`] separately measures what a render pays before its first hit:
//! mapping the file, validating it ([`formats::Blob::parse`]: every section
//! checksum and every number) and tracing one ray.
//!
//! With one thread the rays are traced in order on the calling thread; with
//! more, in chunks on a local rayon pool. Either way each thread traces its
//! rays through the batch queries ([`Intersector::closest_hits`]), which
//! interleave eight rays so that their cache misses overlap;
//! `--one-at-a-time` ([`trace_with`]) traces each ray to the end before
//! the next, as a renderer's single queries do. The results depend neither
//! on the thread count nor on the mode.

use crate::geometry::{Hit, Intersector, OneAtATime, Ray};
use glam::Vec3;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Bytes per ray record in a rays file.
pub const RAY_BYTES: usize = 24;

/// Bytes per hit record in a hits file.
pub const HIT_BYTES: usize = 8;

/// The triangle written for a miss (and for every any-hit record).
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Rays traced per task on the thread pool.
const CHUNK: usize = 256;

/// Why a trace could not run.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The rays file could not be read.
    #[error("{}: cannot read the rays: {source}", path.display())]
    ReadRays {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The rays file is not a whole number of 24-byte records.
    #[error("{}: {len} bytes is not a whole number of rays (24 bytes each: ox oy oz dx dy dz as little-endian f32)", path.display())]
    RaysLength { path: PathBuf, len: usize },
    /// A ray has a NaN or infinite component.
    #[error("{}: ray {index} has a non-finite component", path.display())]
    NonFiniteRay { path: PathBuf, index: usize },
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {why}")]
    Threads { threads: usize, why: String },
    /// The hits file could not be written.
    #[error("{}: cannot write the hits: {source}", path.display())]
    WriteHits {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Which query to run for each ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Query {
    /// The closest hit, with its `t` and triangle.
    Closest,
    /// Whether anything is hit (stops at the first triangle found).
    Any,
}

/// What one ray hit, as the hits file stores it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// `t` of the hit (closest hit), `0` (any hit) or `+inf` (a miss).
    pub t: f32,
    /// The blob's triangle index, or [`NO_TRIANGLE`].
    pub tri: u32,
}

impl RayHit {
    /// A miss.
    pub const MISS: RayHit = RayHit {
        t: f32::INFINITY,
        tri: NO_TRIANGLE,
    };

    /// Whether the ray hit something.
    pub fn is_hit(&self) -> bool {
        self.t.is_finite()
    }

    /// The record of a closest-hit answer.
    #[inline]
    pub fn closest(hit: Option<Hit>) -> RayHit {
        hit.map_or(RayHit::MISS, |h| RayHit { t: h.t, tri: h.tri })
    }

    /// The record of an any-hit answer: `t = 0` and no triangle for a hit.
    #[inline]
    pub fn any(hit: bool) -> RayHit {
        if hit {
            RayHit {
                t: 0.0,
                tri: NO_TRIANGLE,
            }
        } else {
            RayHit::MISS
        }
    }
}

/// The result of [`trace`].
#[derive(Debug)]
pub struct Traced {
    /// One record per ray, in ray order.
    pub hits: Vec<RayHit>,
    /// How many rays hit something.
    pub hit_count: u64,
    /// Time of the tracing loop alone.
    pub elapsed: Duration,
    /// Threads used.
    pub threads: usize,
}

impl Traced {
    /// Millions of rays per second.
    pub fn mrays_per_s(&self) -> f64 {
        let s = self.elapsed.as_secs_f64();
        if s > 0.0 {
            self.hits.len() as f64 / s / 1e6
        } else {
            0.0
        }
    }

    /// The one JSON line `kernel trace` prints:
    /// `{"rays":N,"hits":H,"seconds":S,"mrays_per_s":R}`.
    pub fn json(&self) -> String {
        format!(
            "{{\"rays\":{},\"hits\":{},\"seconds\":{:.6},\"mrays_per_s\":{:.6}}}",
            self.hits.len(),
            self.hit_count,
            self.elapsed.as_secs_f64(),
            self.mrays_per_s()
        )
    }
}

/// Decodes a rays file's bytes (read from `path`, for messages).
pub fn parse_rays(path: &Path, bytes: &[u8]) -> Result<Vec<Ray>, TraceError> {
    if !bytes.len().is_multiple_of(RAY_BYTES) {
        return Err(TraceError::RaysLength {
            path: path.to_owned(),
            len: bytes.len(),
        });
    }
    bytes
        .chunks_exact(RAY_BYTES)
        .enumerate()
        .map(|(index, rec)| {
            let f = |i: usize| f32::from_le_bytes(rec[4 * i..4 * i + 4].try_into().unwrap());
            let ray = Ray::new(Vec3::new(f(0), f(1), f(2)), Vec3::new(f(3), f(4), f(5)));
            if ray.o.is_finite() && ray.d.is_finite() {
                Ok(ray)
            } else {
                Err(TraceError::NonFiniteRay {
                    path: path.to_owned(),
                    index,
                })
            }
        })
        .collect()
}

/// Reads and decodes a rays file.
pub fn read_rays(path: &Path) -> Result<Vec<Ray>, TraceError> {
    let bytes = std::fs::read(path).map_err(|source| TraceError::ReadRays {
        path: path.to_owned(),
        source,
    })?;
    parse_rays(path, &bytes)
}

/// Traces one ray.
#[inline]
pub fn trace_one<I: Intersector + ?Sized>(accel: &I, ray: &Ray, query: Query) -> RayHit {
    match query {
        Query::Closest => RayHit::closest(accel.closest_hit(ray, f32::INFINITY)),
        Query::Any => RayHit::any(accel.any_hit(ray, f32::INFINITY)),
    }
}

/// Traces a chunk of rays through the batch queries, in slices of `BATCH`.
fn trace_chunk<I: Intersector + ?Sized>(accel: &I, rays: &[Ray], out: &mut [RayHit], query: Query) {
    const BATCH: usize = 256;
    let mut queries = [(Ray::new(Vec3::ZERO, Vec3::Z), f32::INFINITY); BATCH];
    for (rays, out) in rays.chunks(BATCH).zip(out.chunks_mut(BATCH)) {
        for (q, ray) in queries.iter_mut().zip(rays) {
            q.0 = *ray;
        }
        let queries = &queries[..rays.len()];
        match query {
            Query::Closest => {
                let mut hits = [None; BATCH];
                accel.closest_hits(queries, &mut hits);
                for (o, h) in out.iter_mut().zip(hits) {
                    *o = RayHit::closest(h);
                }
            }
            Query::Any => {
                let mut hits = [false; BATCH];
                accel.any_hits(queries, &mut hits);
                for (o, h) in out.iter_mut().zip(hits) {
                    *o = RayHit::any(h);
                }
            }
        }
    }
}

/// Traces every ray with `threads` threads (`None`: one per core), rays
/// interleaved. Only the loop over the rays is timed.
pub fn trace<I: Intersector + ?Sized>(
    accel: &I,
    rays: &[Ray],
    query: Query,
    threads: Option<usize>,
) -> Result<Traced, TraceError> {
    trace_with(accel, rays, query, threads, true)
}

/// [`trace`], with the rays interleaved (`interleave`) or each traced to
/// the end before the next.
pub fn trace_with<I: Intersector + ?Sized>(
    accel: &I,
    rays: &[Ray],
    query: Query,
    threads: Option<usize>,
    interleave: bool,
) -> Result<Traced, TraceError> {
    if interleave {
        trace_all(accel, rays, query, threads)
    } else {
        trace_all(&OneAtATime(accel), rays, query, threads)
    }
}

fn trace_all<I: Intersector + ?Sized>(
    accel: &I,
    rays: &[Ray],
    query: Query,
    threads: Option<usize>,
) -> Result<Traced, TraceError> {
    let threads = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let mut hits = vec![RayHit::MISS; rays.len()];
    let elapsed = if threads == 1 {
        let start = Instant::now();
        trace_chunk(accel, rays, &mut hits, query);
        start.elapsed()
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| TraceError::Threads {
                threads,
                why: e.to_string(),
            })?;
        // Wake the workers before the clock starts.
        pool.broadcast(|_| ());
        pool.install(|| {
            let start = Instant::now();
            hits.par_chunks_mut(CHUNK)
                .zip(rays.par_chunks(CHUNK))
                .for_each(|(out, rays)| trace_chunk(accel, rays, out, query));
            start.elapsed()
        })
    };
    let hit_count = hits.iter().filter(|h| h.is_hit()).count() as u64;
    Ok(Traced {
        hits,
        hit_count,
        elapsed,
        threads,
    })
}

/// The bytes of a hits file (see the module docs).
pub fn encode_hits(hits: &[RayHit]) -> Vec<u8> {
    let mut out = Vec::with_capacity(hits.len() * HIT_BYTES);
    for h in hits {
        out.extend_from_slice(&h.t.to_le_bytes());
        out.extend_from_slice(&h.tri.to_le_bytes());
    }
    out
}

/// Writes a hits file atomically: a temporary file in the same folder,
/// renamed into place.
pub fn write_hits(hits: &[RayHit], path: &Path) -> Result<(), TraceError> {
    let io = |source| TraceError::WriteHits {
        path: path.to_owned(),
        source,
    };
    crate::film::write_atomically(path, &io, |file| {
        file.write_all(&encode_hits(hits)).map_err(&io)
    })
}

/// What a render pays before its first hit: mapping the blob, validating
/// it and tracing one ray.
#[derive(Clone, Copy, Debug, Default)]
pub struct FirstRay {
    /// `open` + `mmap` of the file.
    pub map: Duration,
    /// [`formats::Blob::parse`]: checksums, indices, finiteness.
    pub validate: Duration,
    /// Choosing the intersector and tracing the first ray of the file
    /// (`None` for an empty rays file).
    pub first_ray: Option<Duration>,
}

impl FirstRay {
    /// The total from opening the file to the first ray's answer.
    pub fn total(&self) -> Duration {
        self.map + self.validate + self.first_ray.unwrap_or_default()
    }

    /// The stderr line, e.g. `map 0.04 ms + validate 210.3 ms + first ray
    /// 0.01 ms = 210.4 ms`.
    pub fn describe(&self) -> String {
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let first = match self.first_ray {
            Some(d) => format!("{:.3} ms", ms(d)),
            None => "n/a (no rays)".into(),
        };
        format!(
            "map {:.3} ms + validate {:.1} ms + first ray {first} = {:.1} ms",
            ms(self.map),
            ms(self.validate),
            ms(self.total())
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Accel, LinearIntersector};
    use crate::testutil::SceneBuilder;
    use formats::{AlignedBuf, Blob};

    fn record(v: [f32; 6]) -> Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    #[test]
    fn rays_decode_and_bad_lengths_are_errors() {
        let p = Path::new("r.bin");
        let mut bytes = record([1.0, 2.0, 3.0, 0.0, 0.0, -1.0]);
        bytes.extend(record([0.0; 6]));
        let rays = parse_rays(p, &bytes).unwrap();
        assert_eq!(rays.len(), 2);
        assert_eq!(rays[0].o, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(rays[0].d, Vec3::NEG_Z);
        assert!(parse_rays(p, &[]).unwrap().is_empty());
        let e = parse_rays(p, &bytes[..30]).unwrap_err().to_string();
        assert!(e.contains("30 bytes is not a whole number of rays"), "{e}");
        let nan = record([0.0, f32::NAN, 0.0, 0.0, 0.0, 1.0]);
        let e = parse_rays(p, &[bytes.clone(), nan].concat()).unwrap_err();
        assert!(e.to_string().contains("ray 2 has a non-finite"), "{e}");
    }

    #[test]
    fn closest_and_any_hit_records() {
        let mut s = SceneBuilder::new();
        s.quad_z(-2.0, 1.0, 0);
        s.bvh = true;
        let buf = AlignedBuf::new(&s.finish());
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let accel = Accel::new(&blob);
        assert_eq!(accel.name(), "bvh");
        let rays = [
            Ray::new(Vec3::new(0.5, -0.5, 0.0), Vec3::NEG_Z),
            Ray::new(Vec3::new(0.0, 0.0, 0.0), Vec3::Z),
            Ray::new(Vec3::new(-0.5, 0.5, 0.0), Vec3::new(0.0, 0.0, -4.0)),
            Ray::new(Vec3::ZERO, Vec3::ZERO),
        ];
        let lin = LinearIntersector {
            triangles: blob.triangles,
            order: blob.tri_info,
        };
        for threads in [1, 2, 3] {
            let c = trace(&accel, &rays, Query::Closest, Some(threads)).unwrap();
            assert_eq!(c.hit_count, 2);
            assert!((c.hits[0].t - 2.0).abs() < 1e-6);
            assert!((c.hits[2].t - 0.5).abs() < 1e-6);
            assert_ne!(c.hits[0].tri, c.hits[2].tri);
            assert_eq!(c.hits[1], RayHit::MISS);
            assert_eq!(c.hits[3], RayHit::MISS);
            let l = trace(&lin, &rays, Query::Closest, Some(threads)).unwrap();
            assert_eq!(l.hits, c.hits);
            let a = trace(&accel, &rays, Query::Any, Some(threads)).unwrap();
            let t: Vec<f32> = a.hits.iter().map(|h| h.t).collect();
            assert_eq!(t, [0.0, f32::INFINITY, 0.0, f32::INFINITY]);
            assert!(a.hits.iter().all(|h| h.tri == NO_TRIANGLE));
            for (query, batch) in [(Query::Closest, &c), (Query::Any, &a)] {
                let single = trace_with(&accel, &rays, query, Some(threads), false).unwrap();
                assert_eq!(single.hits, batch.hits, "{query:?} one at a time");
            }
        }
    }

    #[test]
    fn json_line_and_hits_file() {
        let t = Traced {
            hits: vec![RayHit { t: 1.5, tri: 7 }, RayHit::MISS],
            hit_count: 1,
            elapsed: Duration::from_millis(250),
            threads: 1,
        };
        assert_eq!(
            t.json(),
            r#"{"rays":2,"hits":1,"seconds":0.250000,"mrays_per_s":0.000008}"#
        );
        let bytes = encode_hits(&t.hits);
        assert_eq!(bytes.len(), 16);
        assert_eq!(
            &bytes[..8],
            &[&1.5f32.to_le_bytes()[..], &7u32.to_le_bytes()].concat()[..]
        );
        assert_eq!(
            f32::from_le_bytes(bytes[8..12].try_into().unwrap()),
            f32::INFINITY
        );
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("h.bin");
        write_hits(&t.hits, &p).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), bytes);
        // Onto a directory: fails at the rename and leaves no temporary file.
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        assert!(write_hits(&t.hits, &sub).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
