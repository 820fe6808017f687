//! The coverage table: every element and attribute of the scene format,
//! the valid input that uses it (its IR is snapshotted by `snapshots.rs`)
//! and the wrong input that shows its error (its diagnostic is snapshotted).
//! This test checks that each named file really uses that element and
//! attribute, and that `docs/coverage.md` lists the same rows.

/// (element, attribute or "" for the element itself, valid input, error case)
const TABLE: &[(&str, &str, &str, &str)] = &[
    ("scene", "", "tests/in/ok/empty-scene.xml", "tests/in/err/two-roots.xml"),
    ("camera", "", "scenes/cornell-box.xml", "tests/in/err/two-cameras.xml"),
    ("camera", "eye", "scenes/cornell-box.xml", "tests/in/err/multiple-errors.xml"),
    ("camera", "view", "scenes/instancing.xml", "tests/in/err/zero-view.xml"),
    ("camera", "up", "scenes/camera-auto.xml", "tests/in/err/up-parallel-view.xml"),
    ("camera", "fov", "scenes/cornell-box.xml", "tests/in/err/fov-out-of-range.xml"),
    ("camera", "width", "scenes/cornell-box.xml", "tests/in/err/width-out-of-range.xml"),
    ("camera", "height", "scenes/cornell-box.xml", "tests/in/err/width-out-of-range.xml"),
    ("camera", "auto", "scenes/camera-auto.xml", "tests/in/err/bad-bool.xml"),
    ("sceneGraphNode", "", "scenes/instancing.xml", "tests/in/err/element-in-wrong-place.xml"),
    ("sceneGraphNode", "id", "scenes/instancing.xml", "tests/in/err/duplicate-id.xml"),
    ("sceneGraphNode", "ref", "scenes/instancing.xml", "tests/in/err/unknown-ref.xml"),
    ("transformation", "", "scenes/transformations.xml", "tests/in/err/singular-transform.xml"),
    ("rotationX", "angle", "scenes/transformations.xml", "tests/in/err/rotation-without-angle.xml"),
    ("rotationY", "angle", "scenes/transformations.xml", "tests/in/err/rotation-without-angle.xml"),
    ("rotationZ", "angle", "scenes/transformations.xml", "tests/in/err/rotation-without-angle.xml"),
    ("rotation", "angle", "scenes/transformations.xml", "tests/in/err/zero-rotation-axis.xml"),
    ("rotation", "axis", "scenes/transformations.xml", "tests/in/err/zero-rotation-axis.xml"),
    ("translation", "offset", "scenes/transformations.xml", "tests/in/err/nan.xml"),
    ("scale", "scale", "scenes/transformations.xml", "tests/in/err/singular-transform.xml"),
    ("triangleMesh", "", "scenes/cornell-box.xml", "tests/in/err/missing-obj.xml"),
    ("triangleMesh", "id", "scenes/instancing.xml", "tests/in/err/ref-wrong-kind.xml"),
    ("triangleMesh", "ref", "scenes/camera-auto.xml", "tests/in/err/ref-wrong-kind.xml"),
    ("triangleMesh", "filename", "scenes/obj-mesh.xml", "tests/in/err/missing-obj.xml"),
    ("triangleMesh", "obj", "scenes/aliases.xml", "tests/in/err/obj-alias-missing.xml"),
    ("triangle", "", "scenes/cornell-box.xml", "tests/in/err/triangle-four-vertices.xml"),
    ("polygon", "", "scenes/polygon.xml", "tests/in/err/polygon-two-vertices.xml"),
    ("vertex", "v", "scenes/cornell-box.xml", "tests/in/err/wrong-arity-vec3.xml"),
    ("vertex", "n", "scenes/smooth-normals.xml", "tests/in/err/mixed-normals.xml"),
    ("vertex", "t", "scenes/texture-nearest.xml", "tests/in/err/wrong-arity-vec2.xml"),
    ("material", "", "scenes/cornell-box.xml", "tests/in/err/two-material-bindings.xml"),
    ("material", "id", "scenes/cornell-box.xml", "tests/in/err/material-cycle.xml"),
    ("material", "ref", "scenes/cornell-box.xml", "tests/in/err/material-cycle.xml"),
    ("compound", "", "scenes/compound-material.xml", "tests/in/err/compound-unknown-attribute.xml"),
    ("shadingFrameTransform", "type", "scenes/normal-map.xml", "tests/in/err/unknown-shading-frame-type.xml"),
    ("shadingFrameTransform", "scale", "scenes/bump-map.xml", "tests/in/err/bump-scale-not-a-number.xml"),
    ("shadingFrameTransform", "channel", "scenes/bump-map.xml", "tests/in/err/bump-scale-not-a-number.xml"),
    ("shadingFrameTransformation", "", "scenes/aliases.xml", "tests/in/err/alias-frame-without-texture.xml"),
    ("normalMap", "", "tests/in/ok/shading-frame-wrapper.xml", "tests/in/err/wrapper-two-textures.xml"),
    ("bumpMap", "", "tests/in/ok/shading-frame-wrapper.xml", "tests/in/err/bump-wrapper-unknown-child.xml"),
    ("diffuse", "", "scenes/cornell-box.xml", "tests/in/err/leaf-unknown-ref.xml"),
    ("diffuse", "id", "scenes/compound-material.xml", "tests/in/err/leaf-unknown-ref.xml"),
    ("diffuse", "ref", "scenes/normal-map.xml", "tests/in/err/leaf-unknown-ref.xml"),
    ("phong", "", "scenes/phong.xml", "tests/in/err/negative-sharpness.xml"),
    ("phong", "id", "scenes/compound-material.xml", "tests/in/err/leaf-unknown-ref.xml"),
    ("phong", "ref", "scenes/compound-material.xml", "tests/in/err/leaf-unknown-ref.xml"),
    ("albedo", "value", "scenes/cornell-box.xml", "tests/in/err/negative-color.xml"),
    ("sharpness", "value", "scenes/phong.xml", "tests/in/err/negative-sharpness.xml"),
    ("sharpness", "channel", "scenes/phong-sharpness-texture.xml", "tests/in/err/channel-out-of-range.xml"),
    ("light", "type", "scenes/light-point.xml", "tests/in/err/unknown-light-type.xml"),
    ("light", "direction", "scenes/light-spot.xml", "tests/in/err/attribute-of-other-light-type.xml"),
    ("light", "power", "scenes/light-point.xml", "tests/in/err/negative-power.xml"),
    ("light", "position", "scenes/light-point.xml", "tests/in/err/attenuation-all-zero.xml"),
    ("light", "cutoff", "scenes/light-spot.xml", "tests/in/err/cutoff-out-of-range.xml"),
    ("light", "sharpness", "scenes/light-spot.xml", "tests/in/err/attribute-of-other-light-type.xml"),
    ("light", "attenuation", "scenes/attenuation.xml", "tests/in/err/negative-attenuation.xml"),
    ("light", "attenutation", "scenes/aliases.xml", "tests/in/err/misspelt-attribute.xml"),
    ("intersector", "type", "scenes/intersector-linear.xml", "tests/in/err/unknown-intersector-type.xml"),
    ("texture", "type", "scenes/texture-nearest.xml", "tests/in/err/unknown-texture-type.xml"),
    ("texture", "filename", "scenes/texture-nearest.xml", "tests/in/err/missing-texture.xml"),
    ("texture", "repeat", "scenes/texture-clamp.xml", "tests/in/err/bad-repeat.xml"),
    ("renderer", "type", "scenes/renderers-raycasting.xml", "tests/in/err/unknown-renderer-type.xml"),
    ("renderer", "maxDepth", "scenes/renderers-recursive.xml", "tests/in/err/maxdepth-out-of-range.xml"),
    ("renderer", "samplesPerPixel", "scenes/renderers-recursive.xml", "tests/in/err/spp-out-of-range.xml"),
    ("renderer", "directOnly", "scenes/renderers-pathtracing-direct.xml", "tests/in/err/directonly-not-bool.xml"),
];

fn without_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("<!--") {
        out.push_str(&rest[..i]);
        rest = rest[i..].find("-->").map_or("", |j| &rest[i + j + 3..]);
    }
    out.push_str(rest);
    out
}

/// Whether `file` has a `<element` tag carrying `attr=` (any attribute if "").
fn uses(file: &str, element: &str, attr: &str) -> bool {
    let text = without_comments(&std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{file}: {e}")));
    let open = format!("<{element}");
    text.match_indices(&open).any(|(i, _)| {
        let tag = &text[i + open.len()..];
        if !tag.starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/') {
            return false;
        }
        let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
        attr.is_empty()
            || tag
                .split_whitespace()
                .any(|w| w.split('=').next() == Some(attr) && w.contains('='))
    })
}

#[test]
fn every_element_and_attribute_has_a_valid_and_a_wrong_input() {
    let mut missing = Vec::new();
    for &(el, attr, ok, err) in TABLE {
        if !uses(ok, el, attr) {
            missing.push(format!("{ok} does not use <{el} {attr}>"));
        }
        if !uses(err, el, "") {
            missing.push(format!("{err} has no <{el}>"));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

#[test]
fn coverage_doc_lists_every_row() {
    let doc = std::fs::read_to_string("docs/coverage.md").unwrap();
    for &(el, attr, ok, err) in TABLE {
        let attr = if attr.is_empty() { "—" } else { attr };
        let row = format!("| `{el}` | {attr} | `{ok}` | `{err}` |");
        assert!(doc.contains(&row), "docs/coverage.md lacks\n{row}");
    }
}
