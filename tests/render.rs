//! Rendered images against closed forms, end to end (SEMANTICS §5-§9).
//!
//! Every scene is XML written as a user would, compiled by `scenec` and
//! rendered by the kernel library; the pixels are compared with values
//! worked out by hand:
//!
//! 1. furnaces: a closed sphere that emits `Le` everywhere inside and
//!    reflects with albedo `a` gives `Le / (1 - a)` with path tracing and
//!    `Le (1 + a)` with direct light only, at scales 1e-3 to 1e4;
//!    a phong furnace never gives more than the diffuse one (energy);
//! 2. a square area light over a plane: the irradiance of a uniform
//!    Lambertian rectangle (the form factor of a parallel rectangle),
//!    with every renderer;
//! 3. point, spot and directional lights: `I cos / att(d)` per pixel;
//! 4. a nearest-filtered sRGB texture under a directional light;
//! 5. no NaN or infinity in any image, at sharpness 1e6 and grazing angles;
//! 6. the same bytes at one and two threads.
//!
//! Tolerances are stated where they are used, with the noise they absorb.

use glam::DVec3;
use kernel::film::Image;
use kernel::render::{render, RenderOptions, RenderOutput};
use kiln_tests::compile_text;
use kiln_tests::mesh::{icosphere, v3};
use std::f64::consts::PI;

fn render_xml(xml: &str, extra: &[(&str, &[u8])], opts: &RenderOptions) -> RenderOutput {
    let (diags, out) = compile_text(xml, extra);
    let out = out.unwrap_or_else(|| panic!("the scene must compile:\n{diags}\n{xml}"));
    let buf = formats::AlignedBuf::new(&out.blob);
    let blob = formats::Blob::parse(buf.as_bytes()).expect("the compiler writes valid blobs");
    let r = render(&blob, opts).expect("the scene renders");
    assert_finite(&r.image);
    assert_eq!(r.stats.nonfinite_samples, 0, "non-finite samples");
    r
}

fn assert_finite(im: &Image) {
    for p in &im.pixels {
        assert!(
            p.iter().all(|v| v.is_finite() && *v >= 0.0),
            "pixel {p:?} is not a finite non-negative radiance"
        );
    }
}

fn mean(im: &Image) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for p in &im.pixels {
        for c in 0..3 {
            m[c] += p[c] as f64;
        }
    }
    m.map(|v| v / im.pixels.len() as f64)
}

fn seeded(seed: u64) -> RenderOptions {
    RenderOptions {
        seed,
        ..Default::default()
    }
}

// ---------------------------------------------------------------------------
// 1. Furnaces
// ---------------------------------------------------------------------------

/// A closed icosphere of `radius` whose faces all face inward, emitting
/// radiance 1 and reflecting with `material`, seen from its centre.
fn furnace(radius: f64, material: &str, renderer: &str) -> String {
    let mut m = icosphere(2);
    for f in &mut m.f {
        f.swap(1, 2);
    }
    for v in &mut m.v {
        *v *= radius;
    }
    let area: f64 =
        m.f.iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| m.v[i]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
    format!(
        r#"<scene>
  <camera eye="0 0 0" view="0.3 0.2 1" fov="90" width="12" height="12"/>
  {renderer}
  <light type="area" power="{power}">
    <material>{material}</material>
    <triangleMesh>{mesh}</triangleMesh>
  </light>
</scene>"#,
        power = PI * area,
        mesh = m.xml()
    )
}

fn diffuse(albedo: f64) -> String {
    format!(r#"<diffuse><albedo value="{albedo}"/></diffuse>"#)
}

#[test]
fn furnace_path_tracing_gives_le_over_one_minus_albedo() {
    // 144 pixels of 64 samples: the mean's noise (Russian roulette) is about
    // 0.3% for albedo 0.5 (0.5% for 0.8 at 128 samples).
    for (radius, albedo, spp) in [(1.0, 0.5, 64), (1e-3, 0.5, 64), (1e4, 0.8, 128)] {
        let xml = furnace(
            radius,
            &diffuse(albedo),
            &format!(r#"<renderer type="pathtracing" samplesPerPixel="{spp}"/>"#),
        );
        let out = render_xml(&xml, &[], &seeded(1));
        let want = 1.0 / (1.0 - albedo);
        for (c, m) in mean(&out.image).into_iter().enumerate() {
            assert!(
                (m - want).abs() < 0.01 * want,
                "radius {radius}, albedo {albedo}, channel {c}: {m} vs {want}"
            );
        }
        assert!(out.stats.bounce_rays > out.stats.camera_rays);
        assert_eq!(out.stats.depth_capped, 0);
    }
}

#[test]
fn russian_roulette_starts_after_three_bounces() {
    // Inside a closed sphere no ray escapes, so the first three
    // continuation rays of every path are traced (SEMANTICS §9: roulette
    // after 3 bounces). The fourth is the first under roulette, and with
    // albedo 1e-3 it survives with probability 1e-12 (the throughput's
    // largest component, 1e-3 to the fourth): exactly three bounce rays per
    // camera ray. (bench/mitsuba_cornell.py relies on this rule: Mitsuba's
    // rr_depth 4.)
    let xml = furnace(
        1.0,
        &diffuse(1e-3),
        r#"<renderer type="pathtracing" samplesPerPixel="8"/>"#,
    );
    let out = render_xml(&xml, &[], &seeded(3));
    assert_eq!(out.stats.bounce_rays, 3 * out.stats.camera_rays);
}

#[test]
fn furnace_direct_only_gives_le_times_one_plus_albedo() {
    for (radius, albedo) in [(1.0, 0.5), (1e-3, 0.3), (1e4, 0.9)] {
        for renderer in [
            r#"<renderer type="pathtracing" samplesPerPixel="16" directOnly="true"/>"#,
            // Diffuse interreflection is not traced by the recursive ray tracer.
            r#"<renderer type="recursiveRaytracing" samplesPerPixel="16" maxDepth="3"/>"#,
        ] {
            let out = render_xml(
                &furnace(radius, &diffuse(albedo), renderer),
                &[],
                &seeded(2),
            );
            let want = 1.0 + albedo;
            for m in mean(&out.image) {
                assert!(
                    (m - want).abs() < 0.01 * want,
                    "{renderer} radius {radius} albedo {albedo}: {m} vs {want}"
                );
            }
        }
    }
}

/// A phong surface reflects at most what a diffuse one of the same albedo
/// does (the lobe is normalised for normal incidence and loses energy
/// elsewhere), so its furnace stays between `Le` and `Le / (1 - a)`.
#[test]
fn phong_never_reflects_more_than_it_receives() {
    let albedo = 0.5;
    for s in [0.0, 1.0, 100.0, 1e6] {
        let material =
            format!(r#"<phong><albedo value="{albedo}"/><sharpness value="{s}"/></phong>"#);
        let xml = furnace(
            1.0,
            &material,
            r#"<renderer type="pathtracing" samplesPerPixel="8"/>"#,
        );
        let out = render_xml(&xml, &[], &seeded(3));
        for m in mean(&out.image) {
            assert!(
                m <= 1.0 / (1.0 - albedo) * 1.01 && m >= 1.0,
                "sharpness {s}: {m}"
            );
        }
    }
}

/// `recursiveRaytracing` follows the glossy part for `maxDepth` hits after
/// the first: in a furnace of a near-mirror (sharpness 1e6, albedo `a`,
/// seen from the centre at near-normal incidence, so each reflection keeps
/// `a' = a (s + 2)/(s + 1) cos`, cos between 0.9 and 1 here) it gives
/// `1 + a' + ... + a'^maxDepth`: the emission seen after `maxDepth`
/// reflections is only reachable by light sampling at the last hit, which
/// (almost) never lands in a lobe of 1e-6 sr. Every camera ray continues
/// exactly `maxDepth` times.
#[test]
fn recursive_ray_tracing_follows_glossy_reflection_max_depth_times() {
    let a = 0.5f64;
    let material = format!(r#"<phong><albedo value="{a}"/><sharpness value="1e6"/></phong>"#);
    for depth in [0u32, 1, 3] {
        let renderer = format!(
            r#"<renderer type="recursiveRaytracing" maxDepth="{depth}" samplesPerPixel="4"/>"#
        );
        let out = render_xml(&furnace(1.0, &material, &renderer), &[], &seeded(6));
        let series = |r: f64| (0..=depth).map(|j| r.powi(j as i32)).sum::<f64>();
        let m = mean(&out.image)[0];
        assert!(
            m <= series(a) * 1.001 + 0.01 && m >= series(0.9 * a),
            "maxDepth {depth}: {m} not in [{}, {}]",
            series(0.9 * a),
            series(a)
        );
        assert_eq!(
            out.stats.bounce_rays,
            depth as u64 * out.stats.camera_rays,
            "maxDepth {depth}"
        );
    }
}

// ---------------------------------------------------------------------------
// 2. A square area light over a plane
// ---------------------------------------------------------------------------

/// The form factor from a differential area to a parallel rectangle
/// `[0, a] x [0, b]` at height `c`, with a corner straight above it.
fn corner_form_factor(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

/// The same for the rectangle `[x0, x1] x [z0, z1]` (coordinates relative
/// to the point), by signed corner rectangles.
fn rect_form_factor(x0: f64, x1: f64, z0: f64, z1: f64, h: f64) -> f64 {
    let g = |x: f64, z: f64| x.signum() * z.signum() * corner_form_factor(x.abs(), z.abs(), h);
    g(x1, z1) - g(x0, z1) - g(x1, z0) + g(x0, z0)
}

/// A camera straight above the origin at `height`, looking down (`-y`) with
/// `+x` to the right and `-z` up in the image; its `n x n` pixel centres
/// meet the plane `y = 0` at these points.
fn floor_points(height: f64, fov_deg: f64, n: u32) -> Vec<DVec3> {
    let t = (fov_deg.to_radians() / 2.0).tan();
    let mut v = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let sx = (2.0 * (i as f64 + 0.5) / n as f64 - 1.0) * t;
            let sy = (1.0 - 2.0 * (j as f64 + 0.5) / n as f64) * t;
            v.push(DVec3::new(sx * height, 0.0, -sy * height));
        }
    }
    v
}

/// The camera of [`floor_points`] at height 50, seeing `[-1, 1]^2`.
fn down_camera(n: u32) -> String {
    format!(
        r#"<camera eye="0 50 0" view="0 -1 0" up="0 0 -1" fov="{FOV}" width="{n}" height="{n}"/>"#
    )
}

const FOV: f64 = 2.291525;

/// A 2 x 2 emitter at height 1 over `[1.2, 3.2] x [-1, 1]` (radiance 1,
/// facing down) beside the camera's view of `[-1, 1]^2` of a floor with
/// albedo 0.5: every pixel is `0.5 / pi * pi * F = 0.5 F`.
fn area_over_plane(renderer: &str, n: u32) -> String {
    format!(
        r#"<scene>
  {camera}
  {renderer}
  <triangleMesh>
    <material><diffuse><albedo value="0.5"/></diffuse></material>
    <polygon><vertex v="-20 0 -20"/><vertex v="-20 0 20"/><vertex v="20 0 20"/><vertex v="20 0 -20"/></polygon>
  </triangleMesh>
  <light type="area" power="{power}">
    <triangleMesh>
      <polygon><vertex v="1.2 1 -1"/><vertex v="3.2 1 -1"/><vertex v="3.2 1 1"/><vertex v="1.2 1 1"/></polygon>
    </triangleMesh>
  </light>
</scene>"#,
        camera = down_camera(n),
        power = PI * 4.0
    )
}

#[test]
fn area_light_over_a_plane_matches_the_rectangle_form_factor() {
    for (renderer, n, mean_tol, pixel_tol) in [
        // 1024 samples per pixel: the pixel noise is below 5% (measured at
        // 256: up to 12%), the mean's about 0.15%.
        (
            r#"<renderer type="pathtracing" samplesPerPixel="1024" directOnly="true"/>"#,
            16,
            0.01,
            0.3,
        ),
        (
            r#"<renderer type="pathtracing" samplesPerPixel="1024"/>"#,
            16,
            0.01,
            0.3,
        ),
        (
            r#"<renderer type="recursiveRaytracing" samplesPerPixel="1024" maxDepth="2"/>"#,
            16,
            0.01,
            0.3,
        ),
        // One light sample per pixel: noisy pixels (about 60%), right on
        // average over 96 x 96 of them (about 0.6%).
        (r#"<renderer type="raycasting"/>"#, 96, 0.025, f64::INFINITY),
    ] {
        let want: Vec<f64> = floor_points(50.0, FOV, n)
            .iter()
            .map(|p| 0.5 * rect_form_factor(1.2 - p.x, 3.2 - p.x, -1.0 - p.z, 1.0 - p.z, 1.0))
            .collect();
        let want_mean = want.iter().sum::<f64>() / want.len() as f64;
        let out = render_xml(&area_over_plane(renderer, n), &[], &seeded(4));
        let im = &out.image;
        let m = mean(im)[0];
        assert!(
            (m - want_mean).abs() < mean_tol * want_mean,
            "{renderer}: mean {m} vs {want_mean}"
        );
        for (k, (p, w)) in im.pixels.iter().zip(&want).enumerate() {
            assert_eq!(p[0], p[1]);
            // The pixel footprint (1/8 unit) averages a smooth irradiance:
            // its second-order difference to the centre value is < 0.5%.
            assert!(
                (p[0] as f64 - w).abs() < pixel_tol * w,
                "{renderer}: pixel {k}: {} vs {w}",
                p[0]
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 3. Point, spot and directional lights
// ---------------------------------------------------------------------------

fn lit_floor(light: &str) -> String {
    format!(
        r#"<scene>
  {camera}
  <renderer type="raycasting"/>
  <triangleMesh>
    <material><diffuse><albedo value="0.25 0.5 0.75"/></diffuse></material>
    <polygon><vertex v="-20 0 -20"/><vertex v="-20 0 20"/><vertex v="20 0 20"/><vertex v="20 0 -20"/></polygon>
  </triangleMesh>
  {light}
</scene>"#,
        camera = down_camera(16)
    )
}

/// Checks every pixel against `albedo / pi * E(p)`.
fn check_floor(light: &str, irradiance: impl Fn(DVec3) -> f64) {
    let out = render_xml(&lit_floor(light), &[], &seeded(0));
    let pts = floor_points(50.0, FOV, 16);
    let mut lit = 0;
    for (k, (px, p)) in out.image.pixels.iter().zip(&pts).enumerate() {
        let e = irradiance(*p);
        for (c, a) in [0.25, 0.5, 0.75].into_iter().enumerate() {
            let want = a / PI * e;
            // f32 shading against f64 here.
            assert!(
                (px[c] as f64 - want).abs() <= 1e-4 * want + 1e-7,
                "{light}: pixel {k} channel {c}: {} vs {want}",
                px[c]
            );
        }
        lit += (e > 0.0) as u32;
    }
    assert!(lit > 20, "{light}: only {lit} lit pixels");
}

#[test]
fn point_light_gives_intensity_cos_over_attenuation() {
    let pos = DVec3::new(0.3, 2.0, -0.4);
    let att = [0.5, 0.25, 1.0];
    check_floor(
        &format!(
            r#"<light type="point" position="{}" power="100" attenuation="0.5 0.25 1"/>"#,
            v3(pos)
        ),
        |p| {
            let d = (pos - p).length();
            let cos = pos.y / d;
            100.0 / (4.0 * PI) * cos / (att[0] + att[1] * d + att[2] * d * d)
        },
    );
}

#[test]
fn spot_light_is_masked_by_its_cone() {
    let pos = DVec3::new(0.0, 1.5, 0.0);
    let axis = DVec3::new(0.2, -1.0, 0.1).normalize();
    let (cutoff, sharpness) = (25.0f64, 3.0);
    check_floor(
        &format!(
            r#"<light type="spot" position="{}" direction="{}" power="80" cutoff="{cutoff}" sharpness="{sharpness}"/>"#,
            v3(pos),
            v3(axis)
        ),
        |p| {
            let to = p - pos;
            let d = to.length();
            let cos_axis = axis.dot(to / d);
            if cos_axis < cutoff.to_radians().cos() {
                return 0.0;
            }
            80.0 / (4.0 * PI) * cos_axis.powf(sharpness) * (pos.y / d) / (d * d)
        },
    );
}

#[test]
fn directional_light_gives_power_times_cos() {
    let dir = DVec3::new(0.5, -1.0, 0.2);
    let cos = dir.normalize().dot(DVec3::NEG_Y);
    check_floor(
        &format!(
            r#"<light type="directional" direction="{}" power="3"/>"#,
            v3(dir)
        ),
        |_| 3.0 * cos,
    );
}

// ---------------------------------------------------------------------------
// 4. A texture
// ---------------------------------------------------------------------------

fn srgb_to_linear(v: u8) -> f64 {
    let c = v as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A 2 x 2 sRGB image mapped once over `[-1, 1]^2` with nearest filtering:
/// each quarter of the view shows its texel's linear albedo / pi * E.
#[test]
fn nearest_texture_under_a_directional_light() {
    // Rows top to bottom; (0,0) of the uv square is the bottom-left.
    let texels = [
        [200u8, 10, 10],
        [10, 200, 10],
        [10, 10, 200],
        [128, 128, 128],
    ];
    let mut img = image::RgbImage::new(2, 2);
    for (k, t) in texels.iter().enumerate() {
        img.put_pixel(k as u32 % 2, k as u32 / 2, image::Rgb(*t));
    }
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    // The camera sees -z as up: uv (0,0) at (x=-1, z=1), v growing toward -z.
    let xml = format!(
        r#"<scene>
  {camera}
  <renderer type="pathtracing" samplesPerPixel="4" directOnly="true"/>
  <triangleMesh>
    <material><diffuse><albedo><texture filename="t.png" type="nearest"/></albedo></diffuse></material>
    <polygon>
      <vertex v="-1 0 1" t="0 0"/><vertex v="1 0 1" t="1 0"/><vertex v="1 0 -1" t="1 1"/><vertex v="-1 0 -1" t="0 1"/>
    </polygon>
  </triangleMesh>
  <light type="directional" direction="0 -1 0" power="2"/>
</scene>"#,
        camera = down_camera(16)
    );
    let out = render_xml(&xml, &[("t.png", &png)], &seeded(0));
    let im = &out.image;
    for (x, y, texel) in [(2, 2, 0), (13, 2, 1), (2, 13, 2), (13, 13, 3)] {
        let px = im.get(x, y);
        for c in 0..3 {
            let want = srgb_to_linear(texels[texel][c]) / PI * 2.0;
            assert!(
                (px[c] as f64 - want).abs() < 1e-4 * want,
                "pixel ({x},{y}) channel {c}: {} vs {want}",
                px[c]
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 5. Hard cases stay finite
// ---------------------------------------------------------------------------

#[test]
fn sharp_lobes_and_grazing_views_stay_finite() {
    for s in [0.0, 1e6] {
        for eye in ["0 0.001 -30", "0 5 -5"] {
            let xml = format!(
                r#"<scene>
  <camera eye="{eye}" view="0 0 1" width="24" height="16" fov="40"/>
  <renderer type="pathtracing" samplesPerPixel="4"/>
  <triangleMesh>
    <material>
      <phong><albedo value="0.7"/><sharpness value="{s}"/></phong>
      <diffuse><albedo value="0.2"/></diffuse>
    </material>
    <polygon><vertex v="-20 0 -40"/><vertex v="-20 0 20"/><vertex v="20 0 20"/><vertex v="20 0 -40"/></polygon>
  </triangleMesh>
  <light type="area" power="50">
    <triangleMesh>
      <polygon><vertex v="-1 3 1"/><vertex v="1 3 1"/><vertex v="1 3 3"/><vertex v="-1 3 3"/></polygon>
    </triangleMesh>
  </light>
  <light type="point" position="0 0.0001 5" power="10"/>
  <light type="directional" direction="0 -0.0001 1" power="1"/>
</scene>"#
            );
            let out = render_xml(&xml, &[], &seeded(5));
            assert_eq!(out.stats.guarded, 0, "sharpness {s}, eye {eye}");
        }
    }
}

// ---------------------------------------------------------------------------
// 6. Determinism
// ---------------------------------------------------------------------------

#[test]
fn the_image_does_not_depend_on_the_thread_count() {
    let xml = std::fs::read_to_string("scenes/cornell-box.xml").unwrap();
    let xml = xml
        .replace(r#"width="256" height="256""#, r#"width="40" height="36""#)
        .replace(r#"samplesPerPixel="16""#, r#"samplesPerPixel="2""#);
    let at = |threads| {
        render_xml(
            &xml,
            &[],
            &RenderOptions {
                seed: 11,
                threads: Some(threads),
                ..Default::default()
            },
        )
    };
    let (one, two) = (at(1), at(2));
    assert_eq!(one.image, two.image);
    assert_eq!(one.stats, two.stats);
    let other = render_xml(&xml, &[], &seeded(12));
    assert_ne!(one.image, other.image, "the seed changes the samples");
}

/// Path tracing traces a wavefront of paths through the intersector's
/// batch queries, which interleave rays on scenes large enough to wait on
/// memory (this one: 20,480 triangles, over the threshold). Tracing each
/// ray alone gives the same image and counts, at every thread count.
#[test]
fn interleaved_and_one_at_a_time_tracing_give_the_same_image() {
    let mut m = icosphere(5);
    for f in &mut m.f {
        f.swap(1, 2);
    }
    assert!(m.f.len() > 16 * 1024);
    let xml = format!(
        r#"<scene>
  <camera eye="0 0 0" view="0.3 0.2 1" fov="90" width="16" height="12"/>
  <renderer type="pathtracing" samplesPerPixel="3"/>
  <intersector type="bvh"/>
  <light type="point" position="0.2 -0.3 0.1" power="2"/>
  <light type="area" power="3">
    <material><diffuse><albedo value="0.4"/></diffuse><phong><albedo value="0.3"/><sharpness value="30"/></phong></material>
    <triangleMesh>{mesh}</triangleMesh>
  </light>
</scene>"#,
        mesh = m.xml()
    );
    let at = |threads, one_at_a_time| {
        render_xml(
            &xml,
            &[],
            &RenderOptions {
                seed: 5,
                threads: Some(threads),
                one_at_a_time,
                ..Default::default()
            },
        )
    };
    let base = at(1, true);
    assert_finite(&base.image);
    assert!(base.stats.shadow_rays > 0 && base.stats.bounce_rays > 0);
    for (threads, one) in [(1, false), (2, false), (2, true)] {
        let other = at(threads, one);
        assert_eq!(
            other.image, base.image,
            "{threads} threads, one at a time: {one}"
        );
        assert_eq!(
            other.stats, base.stats,
            "{threads} threads, one at a time: {one}"
        );
    }
}

/// Light samples and continuation rays finished in SIMD lanes (diffuse
/// variants) give the same image and counts, bit for bit, as the scalar
/// code: on every bundled diffuse scene (light sources of every kind,
/// attenuation, every renderer) and on two area lights and a point light,
/// at 1 and 2 threads.
#[test]
fn diffuse_shading_in_lanes_equals_the_scalar_code() {
    let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut diffuse = 0;
    let mut names: Vec<_> = std::fs::read_dir(&scenes)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    names.sort();
    // Two area lights (one attenuated) and a point light over a box.
    let extra = r#"<scene>
  <camera eye="0 1 -3" view="0 -0.2 1" fov="60" width="24" height="16"/>
  <renderer type="pathtracing" samplesPerPixel="4"/>
  <material id="w"><diffuse><albedo value="0.6 0.5 0.4"/></diffuse></material>
  <triangleMesh><material ref="w"/>
    <polygon><vertex v="-3 0 -3"/><vertex v="-3 0 3"/><vertex v="3 0 3"/><vertex v="3 0 -3"/></polygon>
    <polygon><vertex v="-1 0 0"/><vertex v="-1 1 0"/><vertex v="1 1 0"/><vertex v="1 0 0"/></polygon>
  </triangleMesh>
  <light type="area" power="40"><triangleMesh>
    <polygon><vertex v="-0.5 2 -0.5"/><vertex v="0.5 2 -0.5"/><vertex v="0.5 2 0.5"/><vertex v="-0.5 2 0.5"/></polygon>
  </triangleMesh></light>
  <light type="area" power="20 10 5" attenuation="0.5 0.2 1"><triangleMesh>
    <triangle><vertex v="-2 0.01 1"/><vertex v="-1.5 0.01 1"/><vertex v="-2 0.8 1.2"/></triangle>
  </triangleMesh></light>
  <light type="point" position="1 1.5 -1" power="30"/>
</scene>"#;
    let mut blobs: Vec<(String, Vec<u8>)> = names
        .iter()
        .filter_map(|p| Some((p.display().to_string(), scenec::compile(p).output?.blob)))
        .collect();
    let (diags, out) = compile_text(extra, &[]);
    blobs.push(("two area lights".into(), out.expect(&diags).blob));
    // Area lights only (whole rounds shaded in lanes), one attenuated and
    // in view, with a black material and one without a lobe, under each
    // renderer.
    let area_only = r#"<scene>
  <camera eye="0 1 -3" view="0 -0.2 1" fov="60" width="24" height="16"/>
  <renderer type="pathtracing" samplesPerPixel="4"/>
  <material id="w"><diffuse><albedo value="0.6 0.5 0.4"/></diffuse></material>
  <material id="k"><diffuse><albedo value="0 0 0"/></diffuse></material>
  <material id="n"><compound></compound></material>
  <triangleMesh><material ref="w"/>
    <polygon><vertex v="-3 0 -3"/><vertex v="-3 0 3"/><vertex v="3 0 3"/><vertex v="3 0 -3"/></polygon>
    <polygon><vertex v="-1 0 0"/><vertex v="1 0 0"/><vertex v="1 1 0"/><vertex v="-1 1 0"/></polygon>
  </triangleMesh>
  <triangleMesh><material ref="k"/>
    <polygon><vertex v="1.2 0 0"/><vertex v="1.2 1 0"/><vertex v="2 1 0.5"/><vertex v="2 0 0.5"/></polygon>
  </triangleMesh>
  <triangleMesh><material ref="n"/>
    <polygon><vertex v="-1.2 0 0"/><vertex v="-1.2 1 0"/><vertex v="-2 1 0.5"/><vertex v="-2 0 0.5"/></polygon>
  </triangleMesh>
  <light type="area" power="40"><triangleMesh>
    <polygon><vertex v="-0.5 2 -0.5"/><vertex v="0.5 2 -0.5"/><vertex v="0.5 2 0.5"/><vertex v="-0.5 2 0.5"/></polygon>
  </triangleMesh></light>
  <light type="area" power="20 10 5" attenuation="0.5 0.2 1"><triangleMesh>
    <triangle><vertex v="-0.4 0.01 -1"/><vertex v="0.4 0.01 -1"/><vertex v="-0.4 0.8 -1.2"/></triangle>
  </triangleMesh></light>
</scene>"#;
    for renderer in [
        r#"type="pathtracing" samplesPerPixel="4""#,
        r#"type="pathtracing" samplesPerPixel="4" directOnly="true""#,
        r#"type="recursiveRaytracing" maxDepth="2" samplesPerPixel="4""#,
    ] {
        let text = area_only.replace(r#"type="pathtracing" samplesPerPixel="4""#, renderer);
        let (diags, out) = compile_text(&text, &[]);
        blobs.push((
            format!("area lights only, {renderer}"),
            out.expect(&diags).blob,
        ));
    }
    // One light of many triangles (more than the lanes keep in a
    // register): a 14-gon.
    let gon: String = (0..14)
        .map(|k| {
            let a = k as f32 * std::f32::consts::TAU / 14.0;
            format!(r#"<vertex v="{} 2 {}"/>"#, 0.6 * a.cos(), -0.6 * a.sin())
        })
        .collect();
    let head = area_only.split("<light").next().unwrap();
    let one_light = format!(
        r#"{head}<light type="area" power="60"><triangleMesh><polygon>{gon}</polygon></triangleMesh></light></scene>"#
    );
    let (diags, out) = compile_text(&one_light, &[]);
    blobs.push(("one light of 12 triangles".into(), out.expect(&diags).blob));
    for (name, bytes) in &blobs {
        let buf = formats::AlignedBuf::new(bytes);
        let blob = formats::Blob::parse(buf.as_bytes()).unwrap();
        let v = kernel::variant::pick(blob.features);
        if v.handles().contains(formats::FeatureSet::PHONG) {
            continue;
        }
        diffuse += 1;
        for threads in [1, 2] {
            let at = |scalar| {
                render(
                    &blob,
                    &RenderOptions {
                        seed: 3,
                        threads: Some(threads),
                        spp: Some(4),
                        scalar_diffuse: scalar,
                        ..Default::default()
                    },
                )
                .unwrap()
            };
            let (a, b) = (at(false), at(true));
            assert_eq!(a.stats, b.stats, "{name}");
            let bits = |im: &Image| {
                im.pixels
                    .iter()
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            assert!(
                bits(&a.image) == bits(&b.image),
                "{name}: the images differ"
            );
        }
    }
    assert!(diffuse >= 12, "only {diffuse} diffuse scenes");
}
