//! SEMANTICS.md rules, one test each, checked on the compiled blob.

use formats::{AlignedBuf, Blob, BsdfNode, ColorSource, Intersector, Light, Renderer};
use kiln_tests::{compile_err, compile_ok, compile_text};

const TRI: &str =
    r#"<triangle><vertex v="0 0 0"/><vertex v="1 0 0"/><vertex v="0 1 0"/></triangle>"#;

fn with_blob<R>(out: &scenec::Output, f: impl FnOnce(&Blob) -> R) -> R {
    let buf = AlignedBuf::new(&out.blob);
    let blob = Blob::parse(buf.as_bytes()).expect("the compiler writes valid blobs");
    f(&blob)
}

fn close(a: [f32; 3], b: [f32; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
}

#[test]
fn transformation_children_multiply_left_to_right() {
    // Rz(90) * T(1,0,0): the translation acts first, then the rotation.
    let xml = format!(
        r#"<scene><triangleMesh><transformation><rotationZ angle="90"/><translation offset="1 0 0"/></transformation>{TRI}</triangleMesh></scene>"#
    );
    let (_, out) = compile_ok(&xml);
    with_blob(&out, |b| {
        assert!(
            close(b.triangles[0].v[0], [0.0, 1.0, 0.0]),
            "{:?}",
            b.triangles[0]
        );
        assert!(close(b.triangles[0].v[1], [0.0, 2.0, 0.0]));
    });
}

#[test]
fn transformations_anywhere_among_children_apply_to_all_geometry() {
    let xml = format!(
        r#"<scene><triangleMesh>{TRI}<transformation><translation offset="0 0 5"/></transformation><transformation><scale scale="2"/></transformation></triangleMesh></scene>"#
    );
    let (_, out) = compile_ok(&xml);
    // T * S: scale first, then translate.
    with_blob(&out, |b| {
        assert!(close(b.triangles[0].v[1], [2.0, 0.0, 5.0]))
    });
}

#[test]
fn world_is_parent_times_local() {
    let xml = format!(
        r#"<scene><sceneGraphNode><transformation><translation offset="10 0 0"/></transformation>
           <triangleMesh><transformation><scale scale="3"/></transformation>{TRI}</triangleMesh></sceneGraphNode></scene>"#
    );
    let (_, out) = compile_ok(&xml);
    with_blob(&out, |b| {
        assert!(close(b.triangles[0].v[1], [13.0, 0.0, 0.0]))
    });
}

#[test]
fn rotations_are_right_handed_in_degrees() {
    for (op, expect) in [
        (r#"<rotationX angle="90"/>"#, [0.0, 0.0, 1.0]), // y -> z
        (r#"<rotationY angle="90"/>"#, [0.0, 1.0, 0.0]),
        (r#"<rotation angle="90" axis="0 0 2"/>"#, [-1.0, 0.0, 0.0]), // y -> -x, axis normalised
    ] {
        let xml = format!(
            r#"<scene><triangleMesh><transformation>{op}</transformation>{TRI}</triangleMesh></scene>"#
        );
        let (_, out) = compile_ok(&xml);
        with_blob(&out, |b| {
            assert!(
                close(b.triangles[0].v[2], expect),
                "{op}: {:?}",
                b.triangles[0].v[2]
            )
        });
    }
}

fn geometric_normal(t: &formats::Triangle) -> [f32; 3] {
    let [a, b, c] = t.v.map(glam::Vec3::from);
    (b - a).cross(c - a).normalize().to_array()
}

#[test]
fn mirroring_keeps_the_front_face_and_normals_use_inverse_transpose() {
    let xml = r#"<scene><triangleMesh><transformation><scale scale="-1 2 1"/></transformation>
        <triangle><vertex v="0 0 0" n="0 0 1"/><vertex v="1 0 0" n="0 0 1"/><vertex v="0 1 0" n="1 1 1"/></triangle></triangleMesh></scene>"#;
    let (_, out) = compile_ok(xml);
    with_blob(&out, |b| {
        // Front (+z) stays front.
        assert!(close(geometric_normal(&b.triangles[0]), [0.0, 0.0, 1.0]));
        // The normal (1,1,1) under diag(-1,2,1)^-T = diag(-1, 1/2, 1), normalised.
        let n = glam::Vec3::new(-1.0, 0.5, 1.0).normalize().to_array();
        assert!(
            b.shading[0].n.iter().any(|v| close(*v, n)),
            "{:?}",
            b.shading[0].n
        );
    });
}

#[test]
fn ref_instances_under_the_referring_transform_and_the_definition_renders_too() {
    let xml = format!(
        r#"<scene>
          <sceneGraphNode><transformation><translation offset="5 0 0"/></transformation><sceneGraphNode ref="a"/></sceneGraphNode>
          <sceneGraphNode id="a"><triangleMesh>{TRI}</triangleMesh></sceneGraphNode>
        </scene>"#
    );
    let (_, out) = compile_ok(&xml);
    with_blob(&out, |b| {
        assert_eq!(b.triangles.len(), 2, "defined once, rendered twice");
        assert!(close(b.triangles[0].v[0], [5.0, 0.0, 0.0]));
        assert!(close(b.triangles[1].v[0], [0.0, 0.0, 0.0]));
    });
}

#[test]
fn nearest_material_binding_wins_and_unbound_geometry_gets_the_default() {
    let xml = format!(
        r#"<scene>
          <material id="red"><diffuse><albedo value="0.8 0 0"/></diffuse></material>
          <material id="blue"><diffuse><albedo value="0 0 0.8"/></diffuse></material>
          <sceneGraphNode><material ref="red"/>
            <triangleMesh>{TRI}</triangleMesh>
            <triangleMesh><material ref="blue"/>{TRI}</triangleMesh>
          </sceneGraphNode>
          <triangleMesh>{TRI}</triangleMesh>
        </scene>"#
    );
    let (diags, out) = compile_ok(&xml);
    assert!(diags.contains("default diffuse albedo 0.5"), "{diags}");
    with_blob(&out, |b| {
        let albedo =
            |i: usize| match &b.manifest.materials[b.tri_info[i].material as usize].nodes[0] {
                BsdfNode::Diffuse {
                    albedo: ColorSource::Const(c),
                } => *c,
                n => panic!("{n:?}"),
            };
        assert_eq!(albedo(0), [0.8, 0.0, 0.0]);
        assert_eq!(albedo(1), [0.0, 0.0, 0.8]);
        assert_eq!(albedo(2), [0.5, 0.5, 0.5]);
    });
}

#[test]
fn zero_area_triangles_are_dropped_with_one_counting_warning() {
    let degenerate =
        r#"<triangle><vertex v="0 0 0"/><vertex v="1 1 1"/><vertex v="2 2 2"/></triangle>"#;
    let xml =
        format!(r#"<scene><triangleMesh>{TRI}{degenerate}{degenerate}</triangleMesh></scene>"#);
    let (diags, out) = compile_ok(&xml);
    assert!(diags.contains("2 zero-area triangles dropped"), "{diags}");
    assert_eq!(out.triangles, 1);
}

#[test]
fn concave_polygons_are_ear_clipped() {
    // An L shape of area 3.
    let xml = r#"<scene><triangleMesh><polygon>
        <vertex v="0 0 0"/><vertex v="2 0 0"/><vertex v="2 1 0"/><vertex v="1 1 0"/><vertex v="1 2 0"/><vertex v="0 2 0"/>
        </polygon></triangleMesh></scene>"#;
    let (_, out) = compile_ok(xml);
    with_blob(&out, |b| {
        assert_eq!(b.triangles.len(), 4);
        let mut area = 0.0f32;
        for t in b.triangles {
            let [a, bb, c] = t.v.map(glam::Vec3::from);
            let n = (bb - a).cross(c - a);
            assert!(n.z > 0.0, "every triangle keeps the CCW winding");
            area += 0.5 * n.length();
        }
        assert!((area - 3.0).abs() < 1e-5, "{area}");
    });
}

#[test]
fn area_light_radiance_is_power_over_pi_area() {
    let xml = r#"<scene><light type="area" power="10 20 30">
        <triangleMesh><polygon><vertex v="0 0 0"/><vertex v="2 0 0"/><vertex v="2 2 0"/><vertex v="0 2 0"/></polygon></triangleMesh>
        </light></scene>"#;
    let (_, out) = compile_ok(xml);
    with_blob(&out, |b| match b.manifest.lights[0] {
        Light::Area {
            radiance,
            area,
            count,
            ..
        } => {
            assert!((area - 4.0).abs() < 1e-6);
            assert_eq!(count, 2);
            let pi = std::f32::consts::PI;
            assert!(close(
                radiance,
                [10.0 / (4.0 * pi), 20.0 / (4.0 * pi), 30.0 / (4.0 * pi)]
            ));
            // Without a material the light reflects nothing.
            let m = &b.manifest.materials[b.tri_info[0].material as usize];
            assert_eq!(m.nodes[m.root as usize], BsdfNode::Sum(vec![]));
        }
        l => panic!("{l:?}"),
    });
}

#[test]
fn defaults_fill_in() {
    let (_, out) = compile_ok(&format!(
        "<scene><triangleMesh>{TRI}</triangleMesh></scene>"
    ));
    with_blob(&out, |b| {
        let m = &b.manifest;
        assert_eq!(m.renderer, Renderer::Raycasting);
        assert_eq!(m.intersector, Intersector::Bvh);
        assert_eq!(
            (m.camera.width, m.camera.height, m.camera.fov_y_deg),
            (256, 256, 60.0)
        );
        assert_eq!(
            (m.camera.eye, m.camera.forward, m.camera.up),
            ([0.0; 3], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0])
        );
        // right = w x up = z x y = -x
        assert_eq!(m.camera.right, [-1.0, 0.0, 0.0]);
    });
    let (_, out) =
        compile_ok(r#"<scene><renderer type="pathtracing"/><light type="spot"/></scene>"#);
    with_blob(&out, |b| {
        assert_eq!(
            b.manifest.renderer,
            Renderer::Pathtracing {
                samples_per_pixel: 16,
                direct_only: false
            }
        );
        assert_eq!(
            b.manifest.lights[0],
            Light::Spot {
                position: [0.0; 3],
                direction: [0.0, 0.0, 1.0],
                power: [1.0; 3],
                cutoff_deg: 45.0,
                sharpness: 0.0,
                attenuation: [0.0, 0.0, 1.0]
            }
        );
    });
    let (_, out) = compile_ok(r#"<scene><renderer type="recursiveRaytracing"/></scene>"#);
    with_blob(&out, |b| {
        assert_eq!(
            b.manifest.renderer,
            Renderer::RecursiveRaytracing {
                max_depth: 5,
                samples_per_pixel: 1
            }
        )
    });
}

#[test]
fn auto_camera_fits_the_bounding_box_tightly() {
    let xml = r#"<scene><camera auto="true" fov="90" width="100" height="100" eye="0 0 50"/>
        <triangleMesh><polygon><vertex v="-1 -1 0"/><vertex v="1 -1 0"/><vertex v="1 1 0"/><vertex v="-1 1 0"/></polygon></triangleMesh></scene>"#;
    let (_, out) = compile_ok(xml);
    // A flat 2x2 square at z=0 seen along +z with a 90 degree fov: eye at z = -1.
    with_blob(&out, |b| {
        assert!(
            close(b.manifest.camera.eye, [0.0, 0.0, -1.0]),
            "{:?}",
            b.manifest.camera.eye
        )
    });
}

#[test]
fn warnings_for_aliases_unused_preloads_power_zero_energy_gain_and_ignored_ref_content() {
    let xml = format!(
        r#"<scene>
          <texture filename="t.png"/>
          <light type="point" attenutation="0 0 1" power="0"/>
          <material id="hot"><diffuse><albedo value="0.7"/></diffuse><phong><albedo value="0.6"/></phong></material>
          <sceneGraphNode id="n"><material ref="hot"/><triangleMesh>{TRI}</triangleMesh></sceneGraphNode>
          <sceneGraphNode ref="n"><triangleMesh>{TRI}</triangleMesh></sceneGraphNode>
        </scene>"#
    );
    let (diags, out) = compile_text(&xml, &[]);
    assert!(out.is_some(), "{diags}");
    for needle in [
        "`attenutation` is an old spelling of `attenuation`",
        "preloaded but never used",
        "light with power 0 is dropped",
        "energy gain",
        "ignores its other attributes and children",
    ] {
        assert!(diags.contains(needle), "missing `{needle}` in\n{diags}");
    }
    with_blob(out.as_ref().unwrap(), |b| {
        assert!(b.manifest.lights.is_empty());
        assert!(
            b.manifest.textures.is_empty(),
            "an unused preload is not loaded"
        );
    });
}

#[test]
fn all_errors_of_a_run_are_reported_with_locations() {
    let d = compile_err(
        r#"<scene>
  <camera fov="0"/>
  <light type="pointt"/>
  <sceneGraphNode ref="missing"/>
</scene>"#,
    );
    assert!(d.contains("scene.xml:2:16"), "{d}");
    assert!(d.contains("scene.xml:3:16"), "{d}");
    assert!(d.contains("did you mean `point`?"), "{d}");
    assert!(d.contains("scene.xml:4:24"), "{d}");
    assert!(d.contains("3 errors emitted"), "{d}");
}

#[test]
fn cycles_print_the_cycle() {
    let d = compile_err(
        r#"<scene><sceneGraphNode id="a"><sceneGraphNode id="b"><sceneGraphNode ref="a"/></sceneGraphNode></sceneGraphNode></scene>"#,
    );
    assert!(d.contains("reference cycle: a -> b -> a"), "{d}");
    let d = compile_err(r#"<scene><material id="m"><material ref="m"/></material></scene>"#);
    assert!(d.contains("reference cycle: m -> m"), "{d}");
}

#[test]
fn forward_refs_and_kind_namespaces() {
    let xml = format!(
        r#"<scene><triangleMesh ref="x"/><triangleMesh id="x">{TRI}</triangleMesh><sceneGraphNode id="x"/></scene>"#
    );
    let (_, out) = compile_ok(&xml);
    assert_eq!(out.triangles, 2);
    let d = compile_err(r#"<scene><sceneGraphNode ref="m"/><material id="m"/></scene>"#);
    assert!(d.contains("`m` is a material, not a sceneGraphNode"), "{d}");
}

#[test]
fn textured_faces_need_texture_coordinates() {
    let png = make_png();
    let xml = format!(
        r#"<scene><triangleMesh><material><diffuse><albedo><texture filename="t.png"/></albedo></diffuse></material>{TRI}</triangleMesh></scene>"#
    );
    let (d, out) = compile_text(&xml, &[("t.png", &png)]);
    assert!(out.is_none());
    assert!(
        d.contains("a textured face has no texture coordinates"),
        "{d}"
    );
}

fn make_png() -> Vec<u8> {
    let mut bytes = Vec::new();
    let img = image::RgbImage::from_pixel(2, 2, image::Rgb([255, 0, 0]));
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    bytes
}

#[test]
fn albedo_textures_are_srgb_decoded_and_cached_once_per_file_and_type() {
    let png = make_png();
    let tex = r#"<texture filename="t.png" type="nearest"/>"#;
    let tri = r#"<triangle><vertex v="0 0 0" t="0 0"/><vertex v="1 0 0" t="1 0"/><vertex v="0 1 0" t="0 1"/></triangle>"#;
    let xml = format!(
        r#"<scene>
          <triangleMesh><material><diffuse><albedo>{tex}</albedo></diffuse></material>{tri}</triangleMesh>
          <triangleMesh><material><diffuse><albedo>{tex}</albedo></diffuse></material>{tri}</triangleMesh>
        </scene>"#
    );
    let (d, out) = compile_text(&xml, &[("t.png", &png)]);
    let out = out.unwrap_or_else(|| panic!("{d}"));
    with_blob(&out, |b| {
        assert_eq!(
            b.manifest.textures.len(),
            1,
            "one texture for one (file, type)"
        );
        assert_eq!(b.texels.len(), 4);
        assert_eq!(b.texels[0].rgba, [1.0, 0.0, 0.0, 1.0]);
    });
}

#[test]
fn the_content_hash_covers_inputs_but_not_the_checkout_location() {
    let png = make_png();
    let tri = r#"<triangle><vertex v="0 0 0" t="0 0"/><vertex v="1 0 0" t="1 0"/><vertex v="0 1 0" t="0 1"/></triangle>"#;
    let xml = format!(
        r#"<scene><triangleMesh><material><diffuse><albedo><texture filename="t.png"/></albedo></diffuse></material>{tri}</triangleMesh></scene>"#
    );
    let hash = |png: &[u8]| {
        compile_text(&xml, &[("t.png", png)])
            .1
            .unwrap()
            .content_hash
    };
    // Two temporary folders: same hash.
    assert_eq!(hash(&png), hash(&png));
    // A changed texture: a different hash.
    let mut other = Vec::new();
    image::RgbImage::from_pixel(2, 2, image::Rgb([0, 255, 0]))
        .write_to(
            &mut std::io::Cursor::new(&mut other),
            image::ImageFormat::Png,
        )
        .unwrap();
    assert_ne!(hash(&png), hash(&other));
}

#[test]
fn obj_faces_keep_their_order_and_zero_area_ones_are_dropped() {
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 2 2\nf 1 2 3\nf 1 1 2\nf 2 3 1\nf 4 4 4\nf 3 1 2\n";
    let xml = r#"<scene><triangleMesh filename="m.obj"/></scene>"#;
    let (d, out) = compile_text(xml, &[("m.obj", obj)]);
    let out = out.unwrap_or_else(|| panic!("{d}"));
    assert!(d.contains("2 zero-area triangles dropped"), "{d}");
    with_blob(&out, |b| {
        let firsts: Vec<[f32; 3]> = b.triangles.iter().map(|t| t.v[0]).collect();
        assert_eq!(
            firsts,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
    });
}

/// Materials and textures nobody uses are not loaded or written: an unused
/// definition's texture file is never read (a broken one is no error) and
/// the blob holds only what the geometry uses, with a warning each.
#[test]
fn unused_materials_and_textures_are_not_loaded_or_written() {
    let xml = format!(
        r#"<scene>
  <material id="unused"><diffuse><albedo><texture filename="broken.png"/></albedo></diffuse></material>
  <texture filename="good.png" type="nearest"/>
  <triangleMesh><material><diffuse/></material>{TRI}</triangleMesh>
  <light type="point" position="0 0 1" power="1"/>
</scene>"#
    );
    let (d, out) = compile_text(
        &xml,
        &[("broken.png", b"not a png"), ("good.png", &make_png())],
    );
    let out = out.unwrap_or_else(|| panic!("compiles: {d}"));
    assert!(
        d.contains("material `unused` is defined but never used"),
        "{d}"
    );
    assert!(d.contains("is preloaded but never used"), "{d}");
    with_blob(&out, |b| {
        assert_eq!(b.manifest.materials.len(), 1);
        assert!(b.manifest.textures.is_empty() && b.texels.is_empty());
        assert!(b.manifest.inputs.is_empty(), "{:?}", b.manifest.inputs);
    });
}

/// The feature set names exactly what a scene uses: taking a feature out
/// of the scene takes it out of the set.
#[test]
fn removing_a_feature_from_a_scene_removes_it_from_the_set() {
    use formats::FeatureSet as F;
    let scene = |material: &str, light: &str| {
        format!(
            r#"<scene><triangleMesh><material>{material}</material>{TRI}</triangleMesh>{light}</scene>"#
        )
    };
    let point = r#"<light type="point" position="0 0 1" power="1"/>"#;
    let spot = r#"<light type="spot" position="0 0 1" direction="0 0 -1" power="1"/>"#;
    let sum = r#"<diffuse/><phong><albedo value="0.3"/></phong>"#;
    let full = compile_ok(&scene(sum, &format!("{point}{spot}")))
        .1
        .features;
    for f in [
        F::DIFFUSE,
        F::PHONG,
        F::SUM,
        F::POINT_LIGHT,
        F::SPOT_LIGHT,
        F::BVH,
    ] {
        assert!(full.contains(f), "{full:?} lacks {f:?}");
    }
    for (xml, gone) in [
        (
            scene("<diffuse/>", &format!("{point}{spot}")),
            [F::PHONG, F::SUM],
        ),
        (scene(sum, point), [F::SPOT_LIGHT, F::SPOT_LIGHT]),
        (scene(sum, spot), [F::POINT_LIGHT, F::POINT_LIGHT]),
        (
            format!(
                r#"<scene><intersector type="linear"/><triangleMesh><material>{sum}</material>{TRI}</triangleMesh>{point}{spot}</scene>"#
            ),
            [F::BVH, F::BVH],
        ),
    ] {
        let f = compile_ok(&xml).1.features;
        for g in gone {
            assert!(!f.contains(g), "{f:?} still has {g:?}");
        }
        assert_eq!(f.0 & !full.0, 0, "{f:?} gained a feature");
    }
}

/// `shadows`: set when a shadow ray may be blocked. A scene whose geometry
/// is one axis-aligned plane casts no shadows, unless a light sits within
/// rounding of that plane; a second plane, or no plane at all, casts them;
/// no light, no shadows.
#[test]
fn the_shadows_feature_follows_what_can_cast_a_shadow() {
    use formats::FeatureSet as F;
    let floor = r#"<triangleMesh><polygon><vertex v="-1 0 -1"/><vertex v="1 0 -1"/><vertex v="1 0 1"/><vertex v="-1 0 1"/></polygon></triangleMesh>"#;
    let block = r#"<triangleMesh><triangle><vertex v="0 0.5 0"/><vertex v="0.2 0.5 0"/><vertex v="0 0.5 0.2"/></triangle></triangleMesh>"#;
    let point = |y: &str| format!(r#"<light type="point" position="0 {y} 0" power="1"/>"#);
    let sun = |dir: &str| format!(r#"<light type="directional" direction="{dir}" power="1"/>"#);
    let features = |body: String| compile_ok(&format!("<scene>{body}</scene>")).1.features;
    for (body, shadows) in [
        (format!("{floor}{}", point("1")), false),
        (format!("{floor}{}", sun("0.3 -1 0")), false),
        (format!("{floor}{block}{}", point("1")), true),
        (format!("{TRI_MESH}{}", point("1")), false),
        // A light in the plane itself, or a sun along it.
        (format!("{floor}{}", point("0")), true),
        (format!("{floor}{}", sun("1 0 0")), true),
        (floor.to_string(), false),
    ] {
        assert_eq!(
            features(body.clone()).contains(F::SHADOWS),
            shadows,
            "{body}"
        );
    }
}

/// `emitter-seen`: an area light's front face in the camera's view. A light
/// facing away, or wholly behind the camera or beside the frustum, is not
/// seen.
#[test]
fn the_emitter_seen_feature_follows_the_camera() {
    use formats::FeatureSet as F;
    // The camera at the origin looks down -z; a quad at z = `z` facing +z
    // (toward the camera when z < 0) or -z, shifted by `x`.
    let scene = |z: f64, x: f64, facing_camera: bool| {
        let v = |a: f64, b: f64| format!(r#"<vertex v="{} {b} {z}"/>"#, a + x);
        let quad = if facing_camera {
            format!(
                "{}{}{}{}",
                v(-1.0, -1.0),
                v(1.0, -1.0),
                v(1.0, 1.0),
                v(-1.0, 1.0)
            )
        } else {
            format!(
                "{}{}{}{}",
                v(-1.0, 1.0),
                v(1.0, 1.0),
                v(1.0, -1.0),
                v(-1.0, -1.0)
            )
        };
        format!(
            r#"<scene><camera eye="0 0 0" view="0 0 -1" fov="60" width="64" height="64"/>
            <light type="area" power="1"><triangleMesh><polygon>{quad}</polygon></triangleMesh></light></scene>"#
        )
    };
    for (z, x, facing, seen) in [
        (-5.0, 0.0, true, true),
        (-5.0, 0.0, false, false),
        (5.0, 0.0, false, false),
        (-5.0, 50.0, true, false),
        (-5.0, 3.5, true, true),
    ] {
        let f = compile_ok(&scene(z, x, facing)).1.features;
        assert_eq!(
            f.contains(F::EMITTER_SEEN),
            seen,
            "z {z} x {x} facing {facing}: {f:?}"
        );
    }
}

const TRI_MESH: &str = r#"<triangleMesh><triangle><vertex v="0 0 0"/><vertex v="1 0 0"/><vertex v="0 0 1"/></triangle></triangleMesh>"#;
