//! Statistical tests of every BSDF and light sampler against its pdf, in the
//! manner of Mitsuba 3's `chi2.py` and pbrt-v4's `bsdfs_test.cpp`.
//!
//! # The chi-square harness
//!
//! A sampler that claims density `p` is run `N` times with a fixed seed and
//! its directions are binned on a [`SphereGrid`]: cells in `(cos theta,
//! phi)` around a chosen axis (`theta` measured from the axis, `phi` in the
//! axis' own orthonormal frame). The cos-theta bands are either uniform in
//! `cos theta` ([`CosMap::Linear`]) or uniform in `t = cos^e theta` on the
//! hemisphere around the axis plus one band for the opposite hemisphere
//! ([`CosMap::Power`]). The power map with `e = s + 1` puts equally many
//! samples of a phong lobe of sharpness `s` in every band, so that lobes up
//! to `s = 10000` are resolved; it is only a choice of cells and of
//! quadrature variable: the expected count of every cell is `N` times the
//! *claimed pdf* integrated over the cell numerically (composite 3-point
//! Gauss-Legendre in `(t, phi)`, with the Jacobian `dcos/dt`; the first
//! power band, which spans `cos` from 0 to nearly 1, in `ln(1 - cos)`), never
//! the sampler's own CDF. A pdf whose support has edges inside cells (an
//! area light's triangles) is integrated by quadtree refinement where the
//! quadrature nodes see both zero and non-zero values ([`Quad::Adaptive`]).
//! Samples the sampler declines to give (`None`), or
//! that fall outside the grid, go to one extra "rest" cell whose expected
//! count is `N` minus the integrated total (or 0 when the sampler must
//! always succeed).
//!
//! The statistic is Pearson's chi-square over the cells, with cells of
//! expected count below 5 pooled (smallest first, as Mitsuba does); a
//! sample in a cell whose expected count is exactly 0 rejects outright. The
//! p-value is the upper regularised incomplete gamma function
//! `Q(dof / 2, chi2 / 2)` ([`gamma_q`], series and Lentz continued fraction
//! over a Lanczos log-gamma), and the null hypothesis "the samples follow
//! the pdf" is rejected at significance 0.01, Sidak-corrected over the
//! [`CHI2_TESTS`] tests of this file. Every seed is fixed, so a run either
//! always passes or always fails. `harness_rejects_mismatched_pdfs` and
//! `area_light_chi2_sees_a_wrong_triangle_choice` show that the harness has
//! the power to see small errors (a sharpness off by one, an axis tilted by
//! two degrees, emitter triangles picked 50/50 instead of by area).
//!
//! Samples at exactly the boundary of a lobe's support (`cos = 0`, which
//! `u = 0` produces) are counted inside the support when they are within
//! [`BOUNDARY_TOL`] of it, so that a measure-zero event in `f32` does not
//! count as "mass where the pdf is zero".
//!
//! # What is tested
//!
//! - chi-square: `sample_cosine_hemisphere`; the diffuse lobe and the phong
//!   lobe at sharpness 0, 1, 10, 100 and 10000 through `Lobe::sample_dir` /
//!   `Lobe::pdf` at outgoing cosines 1, 0.5 and 0.02; `Bsdf::sample` /
//!   `Bsdf::pdf` for two diffuse + phong(20) sums over `LobeSet::All` and
//!   `LobeSet::Glossy`; `lights::sample` on a two-triangle area light
//!   against the density the MIS side (`emitted_along`) reports for the
//!   same direction, near and far; `sample_uniform_triangle` on barycentric
//!   cells;
//! - pdfs integrate to 1 (quadrature graded geometrically in `1 - cos`
//!   toward the lobe axis, independent of the chi-square grids), and
//!   `E[1 / pdf]` over samples is the measure of the support where that
//!   estimator has finite mean and tolerable variance;
//! - directional albedo `int f cos dwi <= 1` for one phong lobe up to
//!   `s = 1e6` and a diffuse + phong sum, from normal incidence down to
//!   `cos theta_o = 1e-3`, by the mean of `Bsdf::sample` weights,
//!   cross-checked by quadrature for small `s` and equal to 1 at normal
//!   incidence (the lobe's normalisation);
//! - no NaN or infinity from sampling and evaluation at degenerate inputs;
//! - `Bsdf::sample`'s weight and pdf agree with `eval_cos_in / pdf` and with
//!   SEMANTICS §5's formulas evaluated independently in `f64`.

use crate::geometry::{spawn_ray, Accel, Intersector, Ray};
use crate::lights;
use crate::sampling::{
    cosine_hemisphere_pdf, sample_cosine_hemisphere, sample_phong_lobe, sample_uniform_sphere,
    sample_uniform_triangle, to_world, Rng,
};
use crate::shading::{Bsdf, Lobe, LobeKind, LobeSet, SurfacePoint};
use crate::testutil::SceneBuilder;
use formats::{AlignedBuf, Blob, BsdfNode, EmitterTri, Light, Material};
use glam::{DVec3, Vec3};
use std::f64::consts::{PI, TAU};

// ---------------------------------------------------------------------------
// Statistics
// ---------------------------------------------------------------------------

/// Significance level of every chi-square test before the Sidak correction.
const SIGNIFICANCE: f64 = 0.01;

/// The number of chi-square tests in this file that are expected to accept
/// (for the Sidak correction): 1 uniform sphere, 2 cosine, 15 phong, 4 BSDF
/// sums, 2 area light, 2 triangle projections.
const CHI2_TESTS: u32 = 26;

/// Cells with fewer expected samples are pooled.
const POOL_THRESHOLD: f64 = 5.0;

/// How far (in cos) outside a hemisphere support a sample may land and
/// still count as on its boundary.
const BOUNDARY_TOL: f64 = 1e-6;

/// The per-test significance, Sidak-corrected over [`CHI2_TESTS`].
fn sidak_alpha() -> f64 {
    1.0 - (1.0 - SIGNIFICANCE).powf(1.0 / CHI2_TESTS as f64)
}

/// `ln Gamma(x)` for `x > 0` (Lanczos, g = 7, n = 9; ~1e-15 relative).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * TAU.ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised upper incomplete gamma function `Q(a, x) = 1 - P(a, x)`
/// (Numerical Recipes' `gammq`: the series of `P` below `x = a + 1`, the
/// continued fraction of `Q` by modified Lentz above).
fn gamma_q(a: f64, x: f64) -> f64 {
    assert!(a > 0.0 && x >= 0.0, "gamma_q({a}, {x})");
    if x == 0.0 {
        return 1.0;
    }
    let prefix = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut ap, mut del) = (a, 1.0 / a);
        let mut sum = del;
        for _ in 0..10_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * prefix).max(0.0)
    } else {
        const TINY: f64 = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (prefix * h).clamp(0.0, 1.0)
    }
}

/// The probability that a chi-square variable with `dof` degrees of freedom
/// is at least `stat`.
fn chi2_p_value(stat: f64, dof: usize) -> f64 {
    gamma_q(dof as f64 / 2.0, stat / 2.0)
}

/// The outcome of one chi-square test.
#[derive(Debug)]
struct Chi2 {
    stat: f64,
    dof: usize,
    p: f64,
    /// Cells merged into pooled groups.
    pooled: usize,
    /// The cells furthest from their expectation: (cell, observed, expected).
    worst: Vec<(usize, f64, f64)>,
}

impl Chi2 {
    /// Panics (with the worst cells) unless the test accepts at the
    /// Sidak-corrected significance.
    fn assert_accepts(&self, name: &str) {
        let alpha = sidak_alpha();
        println!(
            "{name}: chi2 = {:.1}, dof = {}, p = {:.4}",
            self.stat, self.dof, self.p
        );
        assert!(
            self.dof >= 1 && self.p > alpha,
            "{name}: chi-square rejects the sampler: chi2 = {:.1}, dof = {}, p = {:.3e} \
             <= alpha = {alpha:.3e} ({} cells pooled); worst cells (cell, observed, \
             expected): {:?}",
            self.stat,
            self.dof,
            self.p,
            self.pooled,
            self.worst
        );
    }
}

/// Pearson's chi-square of observed against expected counts, low cells
/// pooled (smallest expectations first) until every group expects at least
/// [`POOL_THRESHOLD`]. Observations in a cell expected to be empty reject
/// with `p = 0`.
fn chi2_test(obs: &[f64], exp: &[f64]) -> Chi2 {
    assert_eq!(obs.len(), exp.len());
    assert!(
        exp.iter().all(|e| e.is_finite() && *e >= 0.0),
        "bad expectation"
    );
    let mut order: Vec<usize> = (0..obs.len()).collect();
    order.sort_by(|&a, &b| exp[a].total_cmp(&exp[b]));
    let mut worst: Vec<(usize, f64, f64)> = (0..obs.len())
        .filter(|&i| obs[i] != exp[i])
        .map(|i| (i, obs[i], exp[i]))
        .collect();
    let z = |&(_, o, e): &(usize, f64, f64)| {
        if e > 0.0 {
            (o - e).abs() / e.sqrt()
        } else {
            f64::INFINITY
        }
    };
    worst.sort_by(|a, b| z(b).total_cmp(&z(a)));
    worst.truncate(6);

    let impossible: f64 = (0..obs.len())
        .filter(|&i| exp[i] == 0.0)
        .map(|i| obs[i])
        .sum();
    if impossible > 0.0 {
        return Chi2 {
            stat: f64::INFINITY,
            dof: 0,
            p: 0.0,
            pooled: 0,
            worst,
        };
    }
    let mut groups: Vec<(f64, f64)> = Vec::new();
    let (mut go, mut ge, mut pooled) = (0.0, 0.0, 0usize);
    for &i in order.iter().filter(|&&i| exp[i] > 0.0) {
        if exp[i] >= POOL_THRESHOLD && ge == 0.0 {
            groups.push((obs[i], exp[i]));
            continue;
        }
        go += obs[i];
        ge += exp[i];
        pooled += 1;
        if ge >= POOL_THRESHOLD {
            groups.push((go, ge));
            (go, ge) = (0.0, 0.0);
        }
    }
    if ge > 0.0 {
        match groups.last_mut() {
            Some(last) => {
                last.0 += go;
                last.1 += ge;
            }
            None => groups.push((go, ge)),
        }
    }
    let stat: f64 = groups.iter().map(|(o, e)| (o - e) * (o - e) / e).sum();
    let dof = groups.len().saturating_sub(1);
    let p = if dof == 0 {
        1.0
    } else {
        chi2_p_value(stat, dof)
    };
    Chi2 {
        stat,
        dof,
        p,
        pooled,
        worst,
    }
}

// ---------------------------------------------------------------------------
// Grids on the sphere and quadrature
// ---------------------------------------------------------------------------

/// 3-point Gauss-Legendre on [0, 1]: (node, weight).
const GL3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// An orthonormal basis completing the unit `n` (Duff et al. 2017), in f64.
fn basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// How a [`SphereGrid`]'s cos-theta bands are laid out.
#[derive(Clone, Copy, Debug)]
enum CosMap {
    /// Bands uniform in cos theta over `[lo, hi]`; directions outside are
    /// off the grid.
    Linear { lo: f64, hi: f64 },
    /// Band 0 is the opposite hemisphere (`cos < 0`); bands `1..` are
    /// uniform in `t = cos^e` over the axis' hemisphere.
    Power { e: f64 },
}

/// Cells `(cos theta band, phi sector)` around an axis.
struct SphereGrid {
    axis: DVec3,
    t: DVec3,
    b: DVec3,
    map: CosMap,
    n_cos: usize,
    n_phi: usize,
}

impl SphereGrid {
    fn new(axis: DVec3, map: CosMap, n_cos: usize, n_phi: usize) -> SphereGrid {
        let axis = axis.normalize();
        let (t, b) = basis(axis);
        assert!(n_cos >= 2 && n_phi >= 1);
        SphereGrid {
            axis,
            t,
            b,
            map,
            n_cos,
            n_phi,
        }
    }

    fn cells(&self) -> usize {
        self.n_cos * self.n_phi
    }

    /// At local coordinate `t` in [0, 1] of band `k`: `(cos, 1 - cos,
    /// dcos/dt)` (up to sign: the quadrature weight).
    ///
    /// The first band of the power map, `cos` in `[0, c1]`, is parametrised
    /// by `ln(1 - cos)` instead: for large `e` it spans `cos` from 0 to
    /// nearly 1, where `dcos/dt` is singular at `t = 0`, and the logarithm
    /// integrates both a lobe and a constant accurately.
    fn band_cos(&self, k: usize, t: f64) -> (f64, f64, f64) {
        match self.map {
            CosMap::Linear { lo, hi } => {
                let h = (hi - lo) / self.n_cos as f64;
                let c = lo + h * (k as f64 + t);
                (c, 1.0 - c, h)
            }
            CosMap::Power { e } => {
                let m = (self.n_cos - 1) as f64;
                if k == 0 {
                    (t - 1.0, 2.0 - t, 1.0)
                } else if k == 1 {
                    // 1 - cos from 1 (t = 0) down to 1 - c1 (t = 1).
                    let ln_x1 = (-((1.0 / m).ln() / e).exp_m1()).ln();
                    let omc = (t * ln_x1).exp();
                    (1.0 - omc, omc, omc * -ln_x1)
                } else {
                    let tau = (k as f64 - 1.0 + t) / m;
                    let l = tau.ln() / e;
                    let c = l.exp();
                    (c, -l.exp_m1(), c / (e * tau) / m)
                }
            }
        }
    }

    /// The unit direction at `(cos, 1 - cos, phi)`.
    fn dir(&self, c: f64, omc: f64, phi: f64) -> DVec3 {
        let sin = (omc * (1.0 + c)).max(0.0).sqrt();
        let (sp, cp) = phi.sin_cos();
        self.axis * c + (self.t * cp + self.b * sp) * sin
    }

    /// The cell of direction `w` (any length), `None` off the grid.
    fn cell(&self, w: Vec3) -> Option<usize> {
        let w = w.as_dvec3();
        let (z, x, y) = (w.dot(self.axis), w.dot(self.t), w.dot(self.b));
        // The angle from the cross product keeps 1 - cos accurate near the
        // axis, where sharp lobes live.
        let ang = x.hypot(y).atan2(z);
        let c = ang.cos();
        let omc = 2.0 * (0.5 * ang).sin().powi(2);
        let mut phi = y.atan2(x);
        if phi < 0.0 {
            phi += TAU;
        }
        let j = ((phi / TAU * self.n_phi as f64) as usize).min(self.n_phi - 1);
        let k = match self.map {
            CosMap::Linear { lo, hi } => {
                if c < lo || c > hi {
                    return None;
                }
                (((c - lo) / (hi - lo) * self.n_cos as f64) as usize).min(self.n_cos - 1)
            }
            CosMap::Power { e } => {
                if c < -BOUNDARY_TOL {
                    0
                } else if c <= 0.0 {
                    1
                } else {
                    let tau = (e * (-omc).ln_1p()).exp();
                    1 + ((tau * (self.n_cos - 1) as f64) as usize).min(self.n_cos - 2)
                }
            }
        };
        Some(k * self.n_phi + j)
    }

    /// The integral of `f` over every cell (solid angle).
    fn integrate(&self, quad: Quad, f: &dyn Fn(Vec3) -> f64) -> Vec<f64> {
        let mut out = vec![0.0; self.cells()];
        for k in 0..self.n_cos {
            for j in 0..self.n_phi {
                out[k * self.n_phi + j] = match quad {
                    Quad::Fixed(mt, mp) => {
                        // The first power band is the steep one: more steps.
                        let mt = if matches!(self.map, CosMap::Power { .. }) && k == 1 {
                            8 * mt
                        } else {
                            mt
                        };
                        let mut sum = 0.0;
                        for a in 0..mt {
                            for b in 0..mp {
                                let t = [a as f64 / mt as f64, (a + 1) as f64 / mt as f64];
                                let p = [(j * mp + b) as f64, (j * mp + b + 1) as f64]
                                    .map(|x| x * TAU / (self.n_phi * mp) as f64);
                                sum += self.rect(k, t, p, f).0;
                            }
                        }
                        sum
                    }
                    Quad::Adaptive {
                        min_depth,
                        max_depth,
                    } => {
                        let p = [j as f64, (j + 1) as f64].map(|x| x * TAU / self.n_phi as f64);
                        self.adaptive(k, [0.0, 1.0], p, f, 0, min_depth, max_depth)
                    }
                };
            }
        }
        out
    }

    /// 3 x 3 Gauss-Legendre over the rectangle `t x phi` of band `k`, and
    /// whether `f`'s support is mixed there (some of the nodes and corners
    /// zero, some not).
    fn rect(&self, k: usize, t: [f64; 2], phi: [f64; 2], f: &dyn Fn(Vec3) -> f64) -> (f64, bool) {
        let (ht, hp) = (t[1] - t[0], phi[1] - phi[0]);
        let (mut sum, mut zero, mut nonzero) = (0.0, false, false);
        let mut eval = |tt: f64, pp: f64| {
            let (c, omc, dc) = self.band_cos(k, tt);
            let v = f(self.dir(c, omc, pp).as_vec3());
            if v == 0.0 {
                zero = true;
            } else {
                nonzero = true;
            }
            v * dc
        };
        for (xt, wt) in GL3 {
            for (xp, wp) in GL3 {
                sum += wt * wp * eval(t[0] + xt * ht, phi[0] + xp * hp);
            }
        }
        for (tt, pp) in [
            (t[0], phi[0]),
            (t[0], phi[1]),
            (t[1], phi[0]),
            (t[1], phi[1]),
        ] {
            // Corners only tell the support (t = 0 may be singular).
            let tt = tt.clamp(1e-12, 1.0);
            eval(tt, pp);
        }
        (sum * ht * hp, zero && nonzero)
    }

    /// Adaptive cubature: split in four down to `min_depth`, and further
    /// (to `max_depth`) where the support of `f` has an edge.
    #[allow(clippy::too_many_arguments)]
    fn adaptive(
        &self,
        k: usize,
        t: [f64; 2],
        phi: [f64; 2],
        f: &dyn Fn(Vec3) -> f64,
        depth: u32,
        min_depth: u32,
        max_depth: u32,
    ) -> f64 {
        let (v, mixed) = self.rect(k, t, phi, f);
        if depth >= max_depth || (depth >= min_depth && !mixed) {
            return v;
        }
        let (tm, pm) = (0.5 * (t[0] + t[1]), 0.5 * (phi[0] + phi[1]));
        let mut sum = 0.0;
        for tt in [[t[0], tm], [tm, t[1]]] {
            for pp in [[phi[0], pm], [pm, phi[1]]] {
                sum += self.adaptive(k, tt, pp, f, depth + 1, min_depth, max_depth);
            }
        }
        sum
    }
}

/// How [`SphereGrid::integrate`] integrates over a cell.
#[derive(Clone, Copy, Debug)]
enum Quad {
    /// `(t, phi)` sub-intervals, each with 3 x 3 Gauss-Legendre nodes.
    Fixed(usize, usize),
    /// Quadtree refinement: uniformly to `min_depth`, then where the
    /// integrand's support has an edge, to `max_depth`.
    Adaptive { min_depth: u32, max_depth: u32 },
}

/// What the "rest" cell (samples declined or off the grid) expects.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rest {
    /// `N (1 - integral of the pdf over the grid)`.
    FromPdf,
    /// Nothing: the sampler must always give a direction on the grid.
    Never,
}

/// Runs a direction sampler `n` times and tests it against `pdf` on `grid`.
#[allow(clippy::too_many_arguments)]
fn chi2_directions(
    name: &str,
    grid: &SphereGrid,
    quad: Quad,
    rest: Rest,
    n: usize,
    seed: u64,
    sample: &mut dyn FnMut(&mut Rng) -> Option<Vec3>,
    pdf: &dyn Fn(Vec3) -> f64,
) -> Chi2 {
    let integral = grid.integrate(quad, pdf);
    let total: f64 = integral.iter().sum();
    assert!(
        total.is_finite() && total <= 1.0 + 1e-3,
        "{name}: the pdf integrates to {total} over the grid"
    );
    let nf = n as f64;
    let mut exp: Vec<f64> = integral.iter().map(|p| p * nf).collect();
    exp.push(match rest {
        Rest::FromPdf => ((1.0 - total) * nf).max(0.0),
        Rest::Never => 0.0,
    });
    let mut obs = vec![0.0; exp.len()];
    let mut rng = Rng::new(seed, 0);
    for _ in 0..n {
        match sample(&mut rng) {
            Some(w) => {
                assert!(w.is_finite(), "{name}: non-finite sample {w:?}");
                match grid.cell(w) {
                    Some(c) => obs[c] += 1.0,
                    None => *obs.last_mut().unwrap() += 1.0,
                }
            }
            None => *obs.last_mut().unwrap() += 1.0,
        }
    }
    chi2_test(&obs, &exp)
}

/// The integral of `f` over the sphere in the frame of `axis`: the
/// hemisphere around `axis` with nodes graded geometrically toward it (`1 -
/// cos` from 1e-14 to 1 on a log scale), so that lobes of any sharpness
/// around `axis` are resolved, and the opposite hemisphere uniformly in
/// cos (a lobe's support edge at `cos = 0` is a node boundary).
fn integrate_sphere_graded(axis: DVec3, f: &dyn Fn(Vec3) -> f64) -> f64 {
    let axis = axis.normalize();
    let (t, b) = basis(axis);
    let mp = 16;
    let ring = |c: f64, omc: f64| {
        let sin = (omc * (1.0 + c)).max(0.0).sqrt();
        let mut sum = 0.0;
        for j in 0..mp {
            for (xp, wp) in GL3 {
                let phi = (j as f64 + xp) * TAU / mp as f64;
                let (sp, cp) = phi.sin_cos();
                let d = axis * c + (t * cp + b * sp) * sin;
                sum += wp * TAU / mp as f64 * f(d.as_vec3());
            }
        }
        sum
    };
    let x_min = 1e-14f64;
    let m = 600;
    let h = -x_min.ln() / m as f64;
    let mut total = 0.0;
    for i in 0..m {
        for (x, w) in GL3 {
            let omc = (x_min.ln() + (i as f64 + x) * h).exp();
            // dcos = d(omc) = omc dy.
            total += w * h * omc * ring(1.0 - omc, omc);
        }
    }
    let m = 100;
    for i in 0..m {
        for (x, w) in GL3 {
            let c = -(i as f64 + x) / m as f64;
            total += w / m as f64 * ring(c, 1.0 - c);
        }
    }
    // The cap 1 - cos < x_min.
    total + f(axis.as_vec3()) * TAU * x_min
}

// ---------------------------------------------------------------------------
// Test helpers
// ---------------------------------------------------------------------------

/// The largest f32 below 1.
const ONE_MINUS: f32 = 1.0 - f32::EPSILON / 2.0;

fn phong(s: f32, albedo: Vec3, n: Vec3) -> Lobe {
    Lobe {
        kind: LobeKind::Phong { sharpness: s },
        albedo,
        n,
    }
}

fn diffuse(albedo: Vec3, n: Vec3) -> Lobe {
    Lobe {
        kind: LobeKind::Diffuse,
        albedo,
        n,
    }
}

/// A normal that is not a coordinate axis, so that frames are exercised.
fn tilted_normal() -> Vec3 {
    Vec3::new(0.3, -0.2, 0.9).normalize()
}

/// The unit direction at `cos` from `n`, azimuth `phi` in `n`'s frame.
fn dir_at(n: Vec3, cos: f32, phi: f32) -> Vec3 {
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    to_world(n, Vec3::new(sin * phi.cos(), sin * phi.sin(), cos))
}

/// The mirror of `wo` about `n`, in f64.
fn mirror64(n: Vec3, wo: Vec3) -> DVec3 {
    let (n, wo) = (n.as_dvec3(), wo.as_dvec3());
    (2.0 * n.dot(wo) * n - wo).normalize()
}

/// The two diffuse + phong(s = 20) sums of the BSDF tests, with their
/// outgoing cosines.
fn sum_configs() -> [(&'static str, Bsdf, f32); 2] {
    let n = tilted_normal();
    [
        (
            "d(.5,.3,.1)+p20(.2,.4,.6) at 60 deg",
            Bsdf {
                lobes: vec![
                    diffuse(Vec3::new(0.5, 0.3, 0.1), n),
                    phong(20.0, Vec3::new(0.2, 0.4, 0.6), n),
                ],
            },
            0.5,
        ),
        (
            "d(.1)+p20(.8,.7,.9) at 84 deg",
            Bsdf {
                lobes: vec![
                    diffuse(Vec3::splat(0.1), n),
                    phong(20.0, Vec3::new(0.8, 0.7, 0.9), n),
                ],
            },
            0.1,
        ),
    ]
}

/// SEMANTICS §5 in f64: `sum over the lobes of set of f(wo, wi) max(0,
/// n . wi)` (red channel) and the mixture pdf of the lobe sampler.
fn reference(bsdf: &Bsdf, set: LobeSet, wo: Vec3, wi: Vec3) -> (f64, f64) {
    let (wo, wi) = (wo.as_dvec3(), wi.as_dvec3());
    let (mut f, mut pdf, mut total) = (0.0, 0.0, 0.0);
    for l in bsdf.lobes.iter().filter(|l| set.contains(l)) {
        let n = l.n.as_dvec3();
        let a = l.albedo.as_dvec3();
        let weight = (a.x + a.y + a.z) / 3.0;
        let cos = n.dot(wi);
        let (fl, pl) = match l.kind {
            LobeKind::Diffuse => (a.x / PI, cos.max(0.0) / PI),
            LobeKind::Phong { sharpness } => {
                let s = sharpness as f64;
                let r = (2.0 * n.dot(wo) * n - wo).normalize();
                let ca = r.dot(wi).min(1.0);
                if ca <= 0.0 {
                    (0.0, 0.0)
                } else {
                    (
                        a.x * (s + 2.0) / TAU * ca.powf(s),
                        (s + 1.0) / TAU * ca.powf(s),
                    )
                }
            }
        };
        if cos > 0.0 {
            f += fl * cos;
        }
        pdf += weight * pl;
        total += weight;
    }
    (f, if total > 0.0 { pdf / total } else { 0.0 })
}

/// Mean and standard error of `Bsdf::sample`'s weight (red), declined
/// samples counting 0: the directional albedo.
fn albedo_by_sampling(bsdf: &Bsdf, wo: Vec3, ng: Vec3, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed, 7);
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let w = bsdf
            .sample(LobeSet::All, wo, ng, rng.uniform(), rng.uniform2())
            .map_or(0.0, |s| s.weight.x as f64);
        assert!(w.is_finite() && w >= 0.0, "weight {w}");
        sum += w;
        sum2 += w * w;
    }
    let mean = sum / n as f64;
    let var = (sum2 / n as f64 - mean * mean).max(0.0);
    (mean, (var / n as f64).sqrt())
}

// ---------------------------------------------------------------------------
// The harness itself
// ---------------------------------------------------------------------------

#[test]
fn incomplete_gamma_and_chi2_quantiles() {
    // dof 2: Q = exp(-x / 2).
    for x in [0.1, 1.0, 5.0, 30.0] {
        assert!((chi2_p_value(x, 2) - (-x / 2.0f64).exp()).abs() < 1e-12);
    }
    // Gamma(5) = 24, Gamma(1/2) = sqrt(pi).
    assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
    assert!((ln_gamma(0.5) - PI.sqrt().ln()).abs() < 1e-12);
    // Tabulated upper quantiles of the chi-square distribution.
    for (stat, dof, p) in [
        (3.841_459, 1, 0.05),
        (6.634_897, 1, 0.01),
        (23.209_25, 10, 0.01),
        (18.307_04, 10, 0.05),
        (135.806_7, 100, 0.01),
        (1_106.969, 1000, 0.01),
        (0.114_832, 3, 0.99),
    ] {
        let got = chi2_p_value(stat, dof);
        assert!(
            (got - p).abs() < 1e-5 * p.max(0.01),
            "{stat} {dof}: {got} vs {p}"
        );
    }
    assert!(sidak_alpha() < SIGNIFICANCE && sidak_alpha() > SIGNIFICANCE / CHI2_TESTS as f64);
}

#[test]
fn pooling_and_impossible_cells() {
    // Exact agreement: p = 1.
    let r = chi2_test(&[10.0, 20.0, 30.0], &[10.0, 20.0, 30.0]);
    assert!(r.stat == 0.0 && r.dof == 2 && r.p > 0.999);
    // Cells below 5 are pooled: 1 + 2 + 3 expected (6) forms one group.
    let r = chi2_test(&[1.0, 2.0, 3.0, 50.0], &[1.0, 2.0, 3.0, 50.0]);
    assert_eq!((r.dof, r.pooled), (1, 3));
    // A sample where none is expected rejects.
    let r = chi2_test(&[1.0, 99.0], &[0.0, 100.0]);
    assert_eq!(r.p, 0.0);
    // A gross mismatch rejects.
    let r = chi2_test(&[150.0, 50.0], &[100.0, 100.0]);
    assert!(r.p < 1e-10);
}

/// The grid maps, the cell lookup and the quadrature agree with each other.
#[test]
fn grid_cells_and_quadrature_are_consistent() {
    let axis = DVec3::new(0.2, 0.5, -0.8);
    for map in [
        CosMap::Linear { lo: -1.0, hi: 1.0 },
        CosMap::Power { e: 1.0 },
        CosMap::Power { e: 101.0 },
    ] {
        let g = SphereGrid::new(axis, map, 12, 10);
        // The area of the sphere.
        let area: f64 = g.integrate(Quad::Fixed(2, 2), &|_| 1.0).iter().sum();
        assert!((area - 4.0 * PI).abs() < 1e-6, "{map:?}: {area}");
        // Cell centres map back to their cells.
        for k in 0..12 {
            for j in 0..10 {
                let (c, omc, _) = g.band_cos(k, 0.5);
                let phi = (j as f64 + 0.5) * TAU / 10.0;
                let d = g.dir(c, omc, phi).as_vec3();
                assert_eq!(g.cell(d), Some(k * 10 + j), "{map:?} {k} {j}");
            }
        }
    }
}

/// The harness sees small errors: it must reject all of these.
#[test]
fn harness_rejects_mismatched_pdfs() {
    let n = 100_000;
    let z = DVec3::Z;
    // Sharpness 10 sampled, 11 claimed.
    let grid = SphereGrid::new(z, CosMap::Power { e: 11.0 }, 21, 20);
    let r = chi2_directions(
        "s=10 vs 11",
        &grid,
        Quad::Fixed(2, 2),
        Rest::FromPdf,
        n,
        1,
        &mut |rng| Some(sample_phong_lobe(10.0, rng.uniform2())),
        &|w| crate::sampling::phong_lobe_pdf(11.0, w.z) as f64,
    );
    assert!(r.p < 1e-6, "{r:?}");
    // Cosine sampled, uniform hemisphere claimed.
    let grid = SphereGrid::new(z, CosMap::Power { e: 1.0 }, 21, 20);
    let r = chi2_directions(
        "cosine vs uniform",
        &grid,
        Quad::Fixed(2, 2),
        Rest::FromPdf,
        n,
        2,
        &mut |rng| Some(sample_cosine_hemisphere(rng.uniform2())),
        &|w| if w.z > 0.0 { 1.0 / TAU } else { 0.0 },
    );
    assert!(r.p < 1e-6, "{r:?}");
    // A sharpness-100 lobe tilted by 2 degrees from the claimed axis.
    let tilt = 2f32.to_radians();
    let tilted = Vec3::new(tilt.sin(), 0.0, tilt.cos());
    let grid = SphereGrid::new(z, CosMap::Power { e: 101.0 }, 21, 20);
    let r = chi2_directions(
        "tilted lobe",
        &grid,
        Quad::Fixed(2, 2),
        Rest::FromPdf,
        n,
        3,
        &mut |rng| Some(to_world(tilted, sample_phong_lobe(100.0, rng.uniform2()))),
        &|w| crate::sampling::phong_lobe_pdf(100.0, w.z) as f64,
    );
    assert!(r.p < 1e-6, "{r:?}");
}

// ---------------------------------------------------------------------------
// Chi-square tests of the samplers
// ---------------------------------------------------------------------------

#[test]
fn chi2_uniform_sphere() {
    let grid = SphereGrid::new(
        DVec3::new(0.3, 0.4, 0.5),
        CosMap::Linear { lo: -1.0, hi: 1.0 },
        20,
        40,
    );
    chi2_directions(
        "uniform sphere",
        &grid,
        Quad::Fixed(1, 1),
        Rest::Never,
        200_000,
        10,
        &mut |rng| {
            let [a, b] = rng.uniform2();
            Some(sample_uniform_sphere(a, b))
        },
        &|_| 1.0 / (4.0 * PI),
    )
    .assert_accepts("uniform sphere");
}

#[test]
fn chi2_cosine_hemisphere() {
    let grid = SphereGrid::new(DVec3::Z, CosMap::Power { e: 1.0 }, 21, 40);
    chi2_directions(
        "sample_cosine_hemisphere",
        &grid,
        Quad::Fixed(2, 2),
        Rest::FromPdf,
        200_000,
        11,
        &mut |rng| Some(sample_cosine_hemisphere(rng.uniform2())),
        &|w| cosine_hemisphere_pdf(w.z) as f64,
    )
    .assert_accepts("sample_cosine_hemisphere");
    // The diffuse lobe around a tilted normal; wo does not matter.
    let n = tilted_normal();
    let lobe = diffuse(Vec3::splat(0.5), n);
    let wo = dir_at(n, 0.3, 1.0);
    let grid = SphereGrid::new(n.as_dvec3(), CosMap::Power { e: 2.0 }, 21, 40);
    chi2_directions(
        "diffuse lobe",
        &grid,
        Quad::Fixed(2, 2),
        Rest::FromPdf,
        200_000,
        12,
        &mut |rng| Some(lobe.sample_dir(wo, rng.uniform2())),
        &|w| lobe.pdf(wo, w) as f64,
    )
    .assert_accepts("diffuse lobe");
}

/// `Lobe::sample_dir` against `Lobe::pdf` for a phong lobe at outgoing
/// cosines 1, 0.5 and 0.02, on a grid around the mirror direction uniform
/// in the lobe's own cos^(s+1).
fn chi2_phong(s: f32, seed: u64) {
    let n = tilted_normal();
    let lobe = phong(s, Vec3::splat(0.8), n);
    for (i, cos_o) in [1.0f32, 0.5, 0.02].into_iter().enumerate() {
        let wo = dir_at(n, cos_o, 2.0);
        let grid = SphereGrid::new(mirror64(n, wo), CosMap::Power { e: s as f64 + 1.0 }, 21, 40);
        let name = format!("phong s={s} cos_o={cos_o}");
        chi2_directions(
            &name,
            &grid,
            Quad::Fixed(2, 2),
            Rest::FromPdf,
            150_000,
            seed * 16 + i as u64,
            &mut |rng| Some(lobe.sample_dir(wo, rng.uniform2())),
            &|w| lobe.pdf(wo, w) as f64,
        )
        .assert_accepts(&name);
    }
}

#[test]
fn chi2_phong_s0() {
    chi2_phong(0.0, 20);
}

#[test]
fn chi2_phong_s1() {
    chi2_phong(1.0, 21);
}

#[test]
fn chi2_phong_s10() {
    chi2_phong(10.0, 22);
}

#[test]
fn chi2_phong_s100() {
    chi2_phong(100.0, 23);
}

#[test]
fn chi2_phong_s10000() {
    chi2_phong(10_000.0, 24);
}

/// `Bsdf::sample` against `Bsdf::pdf` for diffuse + phong sums, over all
/// lobes and over the glossy lobe only. Directions are binned around the
/// normal (= geometric normal); declined samples (below the horizon) are
/// the rest cell, expected `N (1 - pdf mass above the horizon)`.
#[test]
fn chi2_bsdf_sums() {
    for (ci, (name, bsdf, cos_o)) in sum_configs().into_iter().enumerate() {
        let n = bsdf.lobes[0].n;
        let wo = dir_at(n, cos_o, 0.7);
        let grid = SphereGrid::new(n.as_dvec3(), CosMap::Power { e: 1.0 }, 21, 40);
        for (si, set) in [LobeSet::All, LobeSet::Glossy].into_iter().enumerate() {
            let label = format!("{name} {set:?}");
            chi2_directions(
                &label,
                &grid,
                Quad::Fixed(3, 3),
                Rest::FromPdf,
                200_000,
                30 + (ci * 2 + si) as u64,
                &mut |rng| {
                    bsdf.sample(set, wo, n, rng.uniform(), rng.uniform2())
                        .map(|s| s.wi)
                },
                &|w| {
                    if w.dot(n) > 0.0 {
                        bsdf.pdf(set, wo, w) as f64
                    } else {
                        0.0
                    }
                },
            )
            .assert_accepts(&label);
        }
    }
}

/// Two emitter triangles of different areas (2 and ~0.54, one tilted, at
/// different heights), raised by `lift`, above a floor.
struct LightScene {
    bytes: Vec<u8>,
    tris: [[DVec3; 3]; 2],
    radiance: f32,
}

fn light_scene(lift: f32) -> LightScene {
    let up = Vec3::new(0.0, 0.0, lift);
    let big = [
        Vec3::new(-1.0, -1.0, 2.0),
        Vec3::new(-1.0, 1.0, 2.0),
        Vec3::new(1.0, 1.0, 2.0),
    ]
    .map(|v| v + up);
    let small = [
        Vec3::new(1.2, -1.0, 1.5),
        Vec3::new(0.2, -1.0, 1.8),
        Vec3::new(1.2, 0.0, 1.8),
    ]
    .map(|v| v + up);
    let tris = [big, small].map(|t| t.map(|v| v.as_dvec3()));
    let areas = tris.map(|[a, b, c]| 0.5 * (b - a).cross(c - a).length());
    let area = areas[0] + areas[1];
    let radiance = 3.0;
    let mut b = SceneBuilder::new();
    b.quad_z(0.0, 10.0, 0);
    let null = b.material(Material {
        name: "null".into(),
        nodes: vec![BsdfNode::Sum(vec![])],
        root: 0,
    });
    let light = b.lights.len() as u32;
    let t0 = b.triangle(big, null, light);
    let t1 = b.triangle(small, null, light);
    b.emitters.push(EmitterTri {
        triangle: t0,
        cdf: (areas[0] / area) as f32,
    });
    b.emitters.push(EmitterTri {
        triangle: t1,
        cdf: 1.0,
    });
    b.light(Light::Area {
        power: [radiance * std::f32::consts::PI * area as f32; 3],
        attenuation: [0.0, 0.0, 1.0],
        radiance: [radiance; 3],
        area: area as f32,
        first: 0,
        count: 2,
    });
    LightScene {
        bytes: b.finish(),
        tris,
        radiance,
    }
}

/// The solid angle of a triangle seen from `o` (Van Oosterom and Strackee
/// 1983).
fn triangle_solid_angle(o: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let (a, b, c) = (a - o, b - o, c - o);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c)).abs();
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * num.atan2(den)
}

/// `lights::sample` on an area light of two triangles of different areas,
/// seen from the floor point `(x, y, 0)`, against the density the MIS side
/// reports for the same direction: a ray spawned from the floor point
/// along `w` meets the emitter, and `emitted_along(..).light_pdf` is the
/// density light sampling must have there. Checked: the chi-square of the
/// directions against that density (integrated adaptively, the support
/// having edges); each sample's `mis_pdf` equals it; `incident * mis_pdf =
/// L` (attenuation `0 0 1`: incident is `L d^2 / (att pdf)`); `E[1 /
/// mis_pdf]` is the solid angle of the emitter; the density integrates to
/// 1. None of these depends on how a point is drawn on a triangle.
///
/// With `wrong_choice`, the triangle is picked with probability 1/2 each
/// instead of by area (the first random number remapped), and the
/// chi-square must reject: the test sees the triangle choice.
fn chi2_area_light(lift: f32, x: f32, y: f32, seed: u64, wrong_choice: bool) {
    let name = format!("area light lift={lift} from ({x}, {y})");
    let scene = light_scene(lift);
    let buf = AlignedBuf::new(&scene.bytes);
    let blob = Blob::parse(buf.as_bytes()).unwrap();
    let accel = Accel::new(&blob);
    let ray = Ray::new(Vec3::new(x, y, 1.0), Vec3::NEG_Z);
    let hit = accel.closest_hit(&ray, f32::INFINITY).unwrap();
    let sp = SurfacePoint::new(&blob, &ray, &hit);
    assert_eq!(sp.light, formats::NO_LIGHT);
    let light = &blob.manifest.lights[0];
    let table = lights::Lights::new(&blob);
    let o = sp.p.as_dvec3();

    // The MIS side's density of direction w.
    let pdf = |w: Vec3| -> f64 {
        let ray = spawn_ray(sp.p, sp.p_err, sp.ng, w);
        let Some(hit) = accel.closest_hit(&ray, f32::INFINITY) else {
            return 0.0;
        };
        let esp = SurfacePoint::new(&blob, &ray, &hit);
        let d = hit.t * ray.d.length();
        lights::emitted_along(&blob, &esp, sp.p, d).map_or(0.0, |e| e.light_pdf as f64)
    };

    // Bin around the direction to the emitters' centroid, over the cone
    // that holds them (and a little more).
    let verts: Vec<DVec3> = scene.tris.iter().flatten().copied().collect();
    let centre = verts.iter().copied().sum::<DVec3>() / verts.len() as f64;
    let axis = (centre - o).normalize();
    let min_cos = verts
        .iter()
        .map(|v| (*v - o).normalize().dot(axis))
        .fold(1.0f64, f64::min);
    let lo = 1.0 - 1.2 * (1.0 - min_cos);
    let grid = SphereGrid::new(axis, CosMap::Linear { lo, hi: 1.0 }, 16, 32);
    let quad = Quad::Adaptive {
        min_depth: 2,
        max_depth: 6,
    };
    let cdf0 = blob.emitter_tris[0].cdf;
    let n = if wrong_choice { 50_000 } else { 200_000 };
    let (mut inv_sum, mut inv_sum2, mut checked) = (0.0f64, 0.0f64, 0usize);
    let r = chi2_directions(
        &name,
        &grid,
        quad,
        Rest::Never,
        n,
        seed,
        &mut |rng| {
            let mut u = [rng.uniform(), rng.uniform(), rng.uniform()];
            if wrong_choice {
                u[0] = if u[0] < 0.5 {
                    2.0 * u[0] * cdf0
                } else {
                    cdf0 + (2.0 * u[0] - 1.0) * (1.0 - cdf0)
                };
            }
            let s = lights::sample(&table, light, &sp, u)?;
            let mis = s.mis_pdf.expect("area lights have a solid-angle pdf") as f64;
            assert!(mis.is_finite() && mis > 0.0, "{name}: mis_pdf {mis}");
            inv_sum += 1.0 / mis;
            inv_sum2 += 1.0 / (mis * mis);
            let li = s.incident.x as f64 * mis;
            assert!(
                (li / scene.radiance as f64 - 1.0).abs() < 1e-3,
                "{name}: incident * mis_pdf = {li}, want L = {}",
                scene.radiance
            );
            let want = pdf(s.wi);
            if want > 0.0 {
                assert!(
                    (mis / want - 1.0).abs() < 1e-3,
                    "{name}: the sample's mis_pdf {mis} vs the MIS side's {want} at {:?}",
                    s.wi
                );
                checked += 1;
            }
            Some(s.wi)
        },
        &pdf,
    );
    if wrong_choice {
        assert!(r.p < 1e-6, "{name}: a wrong triangle choice passes: {r:?}");
        return;
    }
    // The extreme random numbers give finite samples on the emitter.
    let extremes = [0.0, f32::EPSILON, 0.5, ONE_MINUS];
    for a in extremes {
        for b in extremes {
            for c in extremes {
                let s = lights::sample(&table, light, &sp, [a, b, c]);
                let s = s.unwrap_or_else(|| panic!("{name}: no sample at u = {:?}", [a, b, c]));
                let mis = s.mis_pdf.unwrap_or(f32::NAN);
                assert!(
                    s.wi.is_finite() && s.incident.is_finite() && mis.is_finite() && mis > 0.0,
                    "{name}: u = {:?}: {s:?}",
                    [a, b, c]
                );
            }
        }
    }
    let total: f64 = grid.integrate(quad, &pdf).iter().sum();
    assert!(
        (total - 1.0).abs() < 2e-3,
        "{name}: the light's pdf integrates to {total}"
    );
    r.assert_accepts(&name);
    assert!(
        checked > n * 999 / 1000,
        "{name}: {checked} of {n} samples found again by a ray"
    );
    let omega: f64 = scene.tris.iter().map(|&t| triangle_solid_angle(o, t)).sum();
    let mean = inv_sum / n as f64;
    let se = ((inv_sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
    assert!(
        (mean - omega).abs() < 5.0 * se + 1e-4 * omega,
        "{name}: E[1 / mis_pdf] = {mean} +- {se}, solid angle {omega}"
    );
}

/// Close to the emitter: both triangles subtend a large solid angle (both
/// sampled by solid angle).
#[test]
fn chi2_area_light_near() {
    let scene = light_scene(0.0);
    let o = glam::DVec3::new(0.6, -0.4, 0.0);
    assert!(scene
        .tris
        .iter()
        .all(|&t| crate::sampling::SphericalTriangle::for_sampling(
            t,
            (t[1] - t[0]).cross(t[2] - t[0]),
            o
        )
        .is_some()));
    chi2_area_light(0.0, 0.6, -0.4, 40, false);
}

/// The harness sees triangles picked 50/50 instead of 79/21 by area.
#[test]
fn area_light_chi2_sees_a_wrong_triangle_choice() {
    chi2_area_light(0.0, 0.6, -0.4, 42, true);
}

/// Far below it (lifted by 58): the triangles subtend ~5e-4 and ~1.5e-4
/// sr, both sampled by area.
#[test]
fn chi2_area_light_far() {
    chi2_area_light(58.0, 0.3, 0.2, 41, false);
}

/// Lifted by 1: the big triangle is sampled by solid angle, the small one
/// by area (on both sides of `MIN_SPHERICAL_SAMPLE_AREA`), so one light
/// mixes both strategies.
#[test]
fn chi2_area_light_straddling_the_switch() {
    let scene = light_scene(1.0);
    let o = glam::DVec3::new(0.3, 0.2, 0.0);
    let uses: Vec<bool> = scene
        .tris
        .iter()
        .map(|&t| {
            crate::sampling::SphericalTriangle::for_sampling(t, (t[1] - t[0]).cross(t[2] - t[0]), o)
                .is_some()
        })
        .collect();
    assert_eq!(
        uses,
        [true, false],
        "the scene no longer straddles the switch"
    );
    chi2_area_light(1.0, 0.3, 0.2, 43, false);
}

/// `sample_uniform_triangle` is uniform in area: chi-square over a 20 x 20
/// grid of barycentric cells, in (b0, b1) and in (b1, b2).
#[test]
fn chi2_uniform_triangle() {
    let m = 20usize;
    let n = 200_000usize;
    let mut rng = Rng::new(50, 0);
    let mut obs = [vec![0.0; m * m + 1], vec![0.0; m * m + 1]];
    let cell = |x: f32, y: f32| {
        let (i, j) = ((x * m as f32) as usize, (y * m as f32) as usize);
        if i < m && j < m {
            i * m + j
        } else {
            m * m
        }
    };
    for _ in 0..n {
        let b = sample_uniform_triangle(rng.uniform2());
        assert!(b.iter().all(|x| x.is_finite() && *x >= 0.0), "{b:?}");
        obs[0][cell(b[0], b[1])] += 1.0;
        obs[1][cell(b[1], b[2])] += 1.0;
    }
    // Cell (i, j) lies inside the triangle x + y <= 1 when i + j + 2 <= m,
    // is halved by its diagonal when i + j + 1 = m, and is outside beyond.
    let mut exp = vec![0.0; m * m + 1];
    let cell_area = 1.0 / (m * m) as f64;
    for i in 0..m {
        for j in 0..m {
            let a = match (i + j + 1).cmp(&m) {
                std::cmp::Ordering::Less => cell_area,
                std::cmp::Ordering::Equal => 0.5 * cell_area,
                std::cmp::Ordering::Greater => 0.0,
            };
            exp[i * m + j] = a / 0.5 * n as f64;
        }
    }
    for (k, o) in obs.iter().enumerate() {
        chi2_test(o, &exp).assert_accepts(&format!("uniform triangle projection {k}"));
    }
}

// ---------------------------------------------------------------------------
// Normalisation
// ---------------------------------------------------------------------------

#[test]
fn pdfs_integrate_to_one() {
    let n = tilted_normal();
    let check = |name: &str, got: f64| {
        assert!(
            (got - 1.0).abs() < 1e-3,
            "{name}: the pdf integrates to {got}"
        );
    };
    check(
        "cosine_hemisphere_pdf",
        integrate_sphere_graded(DVec3::Z, &|w| cosine_hemisphere_pdf(w.z) as f64),
    );
    let wo = dir_at(n, 0.4, 0.5);
    let d = diffuse(Vec3::splat(0.5), n);
    check(
        "diffuse Lobe::pdf",
        integrate_sphere_graded(n.as_dvec3(), &|w| d.pdf(wo, w) as f64),
    );
    for s in [0.0, 1.0, 10.0, 100.0, 1000.0, 10_000.0] {
        for cos_o in [1.0, 0.3, 0.01] {
            let wo = dir_at(n, cos_o, 0.5);
            let l = phong(s, Vec3::ONE, n);
            let got = integrate_sphere_graded(mirror64(n, wo), &|w| l.pdf(wo, w) as f64);
            check(&format!("phong s={s} cos_o={cos_o}"), got);
        }
    }
    // The mixtures over the whole sphere (their lobes below the horizon
    // included).
    for (name, bsdf, cos_o) in sum_configs() {
        let wo = dir_at(n, cos_o, 0.7);
        let grid = SphereGrid::new(n.as_dvec3(), CosMap::Linear { lo: -1.0, hi: 1.0 }, 40, 80);
        for set in [LobeSet::All, LobeSet::Glossy] {
            let got: f64 = grid
                .integrate(Quad::Fixed(3, 3), &|w| bsdf.pdf(set, wo, w) as f64)
                .iter()
                .sum();
            check(&format!("{name} {set:?}"), got);
        }
    }
}

/// `E[1 / pdf]` over the samples is the measure of the support (here 2 pi)
/// for the samplers where this estimator has a finite mean and a variance
/// that grows at most logarithmically.
#[test]
fn inverse_pdf_estimates_the_support() {
    let n = 200_000;
    let nrm = tilted_normal();
    let wo = dir_at(nrm, 0.6, 0.1);
    let lobes = [
        ("phong s=0", phong(0.0, Vec3::ONE, nrm)),
        ("phong s=1", phong(1.0, Vec3::ONE, nrm)),
        ("diffuse", diffuse(Vec3::ONE, nrm)),
    ];
    let mut rng = Rng::new(60, 0);
    for (name, lobe) in lobes {
        let mut sum = 0.0f64;
        for _ in 0..n {
            let wi = lobe.sample_dir(wo, rng.uniform2());
            let p = lobe.pdf(wo, wi) as f64;
            if p > 0.0 {
                sum += 1.0 / p;
            }
        }
        let got = sum / n as f64;
        assert!(
            (got / TAU - 1.0).abs() < 0.02,
            "{name}: E[1/pdf] = {got}, want 2 pi"
        );
    }
    // Raw cosine sampling.
    let mut sum = 0.0f64;
    for _ in 0..n {
        let wi = sample_cosine_hemisphere(rng.uniform2());
        let p = cosine_hemisphere_pdf(wi.z) as f64;
        if p > 0.0 {
            sum += 1.0 / p;
        }
    }
    let got = sum / n as f64;
    assert!((got / TAU - 1.0).abs() < 0.02, "cosine: E[1/pdf] = {got}");
    // A diffuse + phong sum through Bsdf::sample: the accepted samples
    // cover the upper hemisphere.
    let (name, bsdf, cos_o) = sum_configs().into_iter().next().unwrap();
    let wo = dir_at(nrm, cos_o, 0.7);
    let mut sum = 0.0f64;
    for _ in 0..n {
        if let Some(s) = bsdf.sample(LobeSet::All, wo, nrm, rng.uniform(), rng.uniform2()) {
            sum += 1.0 / s.pdf as f64;
        }
    }
    let got = sum / n as f64;
    assert!((got / TAU - 1.0).abs() < 0.02, "{name}: E[1/pdf] = {got}");
}

// ---------------------------------------------------------------------------
// Energy
// ---------------------------------------------------------------------------

/// The directional albedo of a phong lobe (albedo 1) is at most 1 from
/// normal incidence to grazing, exactly 1 at normal incidence, and the
/// sampling estimate agrees with quadrature of `eval_cos` for small `s`.
#[test]
fn phong_directional_albedo_is_at_most_one() {
    let n = tilted_normal();
    let samples = 40_000;
    for (si, s) in [0.0f32, 1.0, 10.0, 100.0, 1e4, 1e6].into_iter().enumerate() {
        let bsdf = Bsdf {
            lobes: vec![phong(s, Vec3::ONE, n)],
        };
        for (ci, cos_o) in [1.0f32, 0.7, 0.3, 0.1, 0.01, 1e-3].into_iter().enumerate() {
            let wo = dir_at(n, cos_o, 0.4);
            let (mean, se) = albedo_by_sampling(&bsdf, wo, n, samples, (si * 8 + ci) as u64);
            let tol = 4.0 * se + 1e-3;
            assert!(
                mean <= 1.0 + tol,
                "phong s={s} cos_o={cos_o}: albedo {mean} +- {se} > 1"
            );
            if cos_o == 1.0 {
                assert!(
                    (mean - 1.0).abs() <= tol,
                    "phong s={s} at normal incidence: albedo {mean} +- {se}, want 1"
                );
            }
            if s <= 10.0 {
                let grid =
                    SphereGrid::new(mirror64(n, wo), CosMap::Power { e: s as f64 + 1.0 }, 40, 80);
                let quad: f64 = grid
                    .integrate(Quad::Fixed(2, 2), &|wi| bsdf.eval_cos(wo, wi).x as f64)
                    .iter()
                    .sum();
                assert!(
                    quad <= 1.0 + 1e-3,
                    "phong s={s} cos_o={cos_o}: quadrature {quad}"
                );
                assert!(
                    (mean - quad).abs() <= tol + 1e-3,
                    "phong s={s} cos_o={cos_o}: sampling {mean} +- {se} vs quadrature {quad}"
                );
            }
        }
    }
}

/// Diffuse albedo 1 reflects 1; diffuse + phong with albedos summing to 1
/// reflect at most 1 and exactly 1 at normal incidence.
#[test]
fn diffuse_and_sum_albedo() {
    let n = tilted_normal();
    let d = Bsdf {
        lobes: vec![diffuse(Vec3::ONE, n)],
    };
    for (i, cos_o) in [1.0f32, 0.5, 0.01, 1e-3].into_iter().enumerate() {
        let wo = dir_at(n, cos_o, 0.4);
        let (mean, se) = albedo_by_sampling(&d, wo, n, 40_000, 100 + i as u64);
        assert!(
            (mean - 1.0).abs() < 0.01,
            "diffuse albedo {mean} +- {se} at cos_o={cos_o}"
        );
    }
    for (si, s) in [20.0f32, 1e4].into_iter().enumerate() {
        let bsdf = Bsdf {
            lobes: vec![diffuse(Vec3::splat(0.4), n), phong(s, Vec3::splat(0.6), n)],
        };
        for (ci, cos_o) in [1.0f32, 0.7, 0.3, 0.1, 0.01, 1e-3].into_iter().enumerate() {
            let wo = dir_at(n, cos_o, 0.4);
            let (mean, se) = albedo_by_sampling(&bsdf, wo, n, 40_000, 200 + (si * 8 + ci) as u64);
            let tol = 4.0 * se + 1e-3;
            assert!(
                mean <= 1.0 + tol,
                "0.4 d + 0.6 p{s} cos_o={cos_o}: albedo {mean} +- {se}"
            );
            if cos_o == 1.0 {
                assert!(
                    (mean - 1.0).abs() <= tol,
                    "0.4 d + 0.6 p{s}: albedo {mean} +- {se}"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Robustness and consistency
// ---------------------------------------------------------------------------

/// Sampling and evaluation give finite values (or `None`) at sharpness 0 and
/// 1e6, at grazing and tangent outgoing directions, along the mirror
/// direction and the normal, and at the extreme random numbers.
#[test]
fn no_nan_or_inf_at_extremes() {
    let mut rng = Rng::new(70, 0);
    let extremes = [0.0, ONE_MINUS, 0.5, f32::EPSILON, 1e-30];
    for n in [Vec3::Z, tilted_normal()] {
        let (t, _) = crate::shading::frame::coordinate_system(n);
        let grazing = |c: f32| (t * (1.0 - c * c).sqrt() + n * c).normalize();
        let wos = [
            n,
            grazing(0.5),
            grazing(1e-7),
            // Exactly tangent for n = +z.
            t,
            // Just below the shading normal (a shading normal leaning away).
            grazing(-1e-3),
        ];
        let lobesets: Vec<Vec<Lobe>> = vec![
            vec![phong(1e6, Vec3::ONE, n)],
            vec![phong(0.0, Vec3::ONE, n)],
            vec![diffuse(Vec3::ONE, n)],
            vec![
                diffuse(Vec3::splat(0.5), n),
                phong(1e6, Vec3::splat(0.5), n),
            ],
            vec![
                diffuse(Vec3::splat(0.5), n),
                phong(0.0, Vec3::splat(0.5), n),
            ],
        ];
        for lobes in lobesets {
            let bsdf = Bsdf { lobes };
            for wo in wos {
                let mirror = bsdf.lobes.last().unwrap().mirror(wo).normalize();
                let mut wis = vec![mirror, n, -n, wo, t, grazing(1e-7), -mirror];
                for _ in 0..16 {
                    let [a, b] = rng.uniform2();
                    wis.push(sample_uniform_sphere(a, b));
                }
                for wi in wis {
                    let ctx = format!("{:?} wo={wo:?} wi={wi:?}", bsdf.lobes);
                    for l in &bsdf.lobes {
                        let f = l.f(wo, wi);
                        assert!(
                            f.is_finite() && f.cmpge(Vec3::ZERO).all(),
                            "f = {f:?}: {ctx}"
                        );
                        let p = l.pdf(wo, wi);
                        assert!(p.is_finite() && p >= 0.0, "lobe pdf = {p}: {ctx}");
                    }
                    let e = bsdf.eval_cos(wo, wi);
                    assert!(
                        e.is_finite() && e.cmpge(Vec3::ZERO).all(),
                        "eval_cos {e:?}: {ctx}"
                    );
                    for set in [LobeSet::All, LobeSet::Glossy] {
                        let p = bsdf.pdf(set, wo, wi);
                        assert!(p.is_finite() && p >= 0.0, "pdf {p}: {ctx}");
                        let e = bsdf.eval_cos_in(set, wo, wi);
                        assert!(e.is_finite(), "eval_cos_in {e:?}: {ctx}");
                    }
                }
                let mut us: Vec<(f32, [f32; 2])> = Vec::new();
                for &a in &extremes {
                    for &b in &extremes {
                        for &c in &[0.0, ONE_MINUS, 0.5] {
                            us.push((c, [a, b]));
                        }
                    }
                }
                for _ in 0..500 {
                    us.push((rng.uniform(), rng.uniform2()));
                }
                for (u_lobe, u) in us {
                    let ctx = format!("{:?} wo={wo:?} u_lobe={u_lobe} u={u:?}", bsdf.lobes);
                    for l in &bsdf.lobes {
                        let wi = l.sample_dir(wo, u);
                        assert!(
                            wi.is_finite() && (wi.length() - 1.0).abs() < 1e-4,
                            "sample_dir {wi:?}: {ctx}"
                        );
                    }
                    for set in [LobeSet::All, LobeSet::Glossy] {
                        if let Some(s) = bsdf.sample(set, wo, n, u_lobe, u) {
                            assert!(
                                s.wi.is_finite()
                                    && (s.wi.length() - 1.0).abs() < 1e-4
                                    && s.wi.dot(n) > 0.0,
                                "wi {:?}: {ctx}",
                                s.wi
                            );
                            assert!(
                                s.weight.is_finite() && s.weight.cmpge(Vec3::ZERO).all(),
                                "weight {:?}: {ctx}",
                                s.weight
                            );
                            assert!(s.pdf.is_finite() && s.pdf > 0.0, "pdf {}: {ctx}", s.pdf);
                        }
                    }
                }
            }
        }
    }
    // The raw samplers at the extreme numbers.
    for &a in &extremes {
        for &b in &extremes {
            let c = sample_cosine_hemisphere([a, b]);
            assert!(
                c.is_finite() && c.z >= 0.0 && (c.length() - 1.0).abs() < 1e-5,
                "{c:?}"
            );
            for s in [0.0, 1.0, 1e6, 1e9] {
                let p = sample_phong_lobe(s, [a, b]);
                assert!(
                    p.is_finite() && (p.length() - 1.0).abs() < 1e-5,
                    "s={s}: {p:?}"
                );
            }
        }
    }
}

/// At the `wi` it returns, `Bsdf::sample`'s weight is `eval_cos_in / pdf`
/// and its pdf is `Bsdf::pdf`; both, and `eval_cos_in` / `pdf` at random
/// `(wo, wi)`, match SEMANTICS §5 evaluated independently in f64.
#[test]
fn sample_weight_matches_eval_over_pdf() {
    let n = tilted_normal();
    let mut configs: Vec<Bsdf> = sum_configs().into_iter().map(|(_, b, _)| b).collect();
    for s in [1.0, 20.0, 100.0] {
        configs.push(Bsdf {
            lobes: vec![phong(s, Vec3::new(0.9, 0.5, 0.2), n)],
        });
    }
    configs.push(Bsdf {
        lobes: vec![diffuse(Vec3::new(0.9, 0.5, 0.2), n)],
    });
    let close =
        |a: f64, b: f64, rel: f64, abs: f64| (a - b).abs() <= rel * a.abs().max(b.abs()) + abs;
    let mut rng = Rng::new(80, 0);
    let mut sampled = 0;
    for bsdf in &configs {
        // The largest f cos and pdf values, for an absolute tolerance.
        let peak = bsdf
            .lobes
            .iter()
            .map(|l| match l.kind {
                LobeKind::Diffuse => 1.0,
                LobeKind::Phong { sharpness } => (sharpness as f64 + 2.0) / TAU,
            })
            .fold(0.0, f64::max);
        for _ in 0..3000 {
            let cos_o = rng.uniform().max(1e-3);
            let wo = dir_at(n, cos_o, TAU as f32 * rng.uniform());
            let [a, b] = rng.uniform2();
            let wi_random = sample_uniform_sphere(a, b);
            for set in [LobeSet::All, LobeSet::Glossy] {
                let ctx = format!("{:?} {set:?} wo={wo:?}", bsdf.lobes);
                // Random directions against the reference.
                let (rf, rp) = reference(bsdf, set, wo, wi_random);
                let f = bsdf.eval_cos_in(set, wo, wi_random).x as f64;
                let p = bsdf.pdf(set, wo, wi_random) as f64;
                assert!(
                    close(f, rf, 2e-3, 1e-6 * peak),
                    "eval_cos_in {f} vs {rf}: {ctx}"
                );
                assert!(close(p, rp, 2e-3, 1e-6 * peak), "pdf {p} vs {rp}: {ctx}");
                // Sampled directions.
                let Some(s) = bsdf.sample(set, wo, n, rng.uniform(), rng.uniform2()) else {
                    continue;
                };
                sampled += 1;
                let f = bsdf.eval_cos_in(set, wo, s.wi);
                let p = bsdf.pdf(set, wo, s.wi);
                assert!(
                    close(s.pdf as f64, p as f64, 1e-5, 0.0),
                    "pdf {} vs {p}: {ctx}",
                    s.pdf
                );
                for c in 0..3 {
                    let want = f[c] as f64 / p as f64;
                    assert!(
                        close(s.weight[c] as f64, want, 1e-4, 1e-7),
                        "weight[{c}] {} vs {want}: {ctx}",
                        s.weight[c]
                    );
                }
                let (rf, rp) = reference(bsdf, set, wo, s.wi);
                assert!(
                    close(f.x as f64, rf, 2e-3, 1e-6 * peak),
                    "f cos {} vs {rf}: {ctx}",
                    f.x
                );
                assert!(
                    close(p as f64, rp, 2e-3, 1e-6 * peak),
                    "pdf {p} vs {rp}: {ctx}"
                );
            }
        }
    }
    assert!(sampled > 10_000, "{sampled}");
}
