//! Stage 2: element tree to [`Ir`]. Checks every element, attribute and
//! value against the format (SEMANTICS §1-§9), fills in defaults, binds ids
//! and refs (forward refs allowed, cycles reported with their path) and
//! records the element path of every message.
//!
//! Definitions are lowered lazily and memoised per (kind, id), so an
//! element with an `id` is lowered once however often it is referenced, and
//! a reference back into an element still being lowered is a cycle.

use crate::diag::{nearest, Diagnostic, Diagnostics, Span};
use crate::ir::*;
use crate::parse::Element;
use crate::values::{self, float_where, in_range_int, Attrs};
use formats::{ColorSpace, Filter, Intersector, Renderer};
use glam::{DMat4, DVec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The element kinds that have their own id namespace.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    Node,
    Mesh,
    Material,
    Diffuse,
    Phong,
}

impl Kind {
    fn of(name: &str) -> Option<Kind> {
        Some(match name {
            "sceneGraphNode" => Kind::Node,
            "triangleMesh" => Kind::Mesh,
            "material" | "compound" => Kind::Material,
            "diffuse" => Kind::Diffuse,
            "phong" => Kind::Phong,
            _ => return None,
        })
    }
    fn name(self) -> &'static str {
        match self {
            Kind::Node => "sceneGraphNode",
            Kind::Mesh => "triangleMesh",
            Kind::Material => "material",
            Kind::Diffuse => "diffuse",
            Kind::Phong => "phong",
        }
    }
}

/// Element names accepted with a warning.
const ELEMENT_ALIASES: &[(&str, &str)] = &[("shadingFrameTransformation", "shadingFrameTransform")];

/// Every element name of the format, for suggestions.
const ALL_ELEMENTS: &[&str] = &[
    "scene",
    "camera",
    "sceneGraphNode",
    "triangleMesh",
    "material",
    "compound",
    "light",
    "intersector",
    "texture",
    "renderer",
    "transformation",
    "rotationX",
    "rotationY",
    "rotationZ",
    "rotation",
    "translation",
    "scale",
    "triangle",
    "polygon",
    "vertex",
    "shadingFrameTransform",
    "normalMap",
    "bumpMap",
    "diffuse",
    "phong",
    "albedo",
    "sharpness",
];

/// Where an element belongs, for "not allowed here" help.
fn home_of(name: &str) -> &'static str {
    match name {
        "camera" | "light" | "intersector" | "renderer" => "directly inside `<scene>`",
        "transformation" => "inside `<sceneGraphNode>` or `<triangleMesh>`",
        "rotationX" | "rotationY" | "rotationZ" | "rotation" | "translation" | "scale" => {
            "inside `<transformation>`"
        }
        "triangle" | "polygon" => "inside `<triangleMesh>`",
        "vertex" => "inside `<triangle>` or `<polygon>`",
        "diffuse" | "phong" | "shadingFrameTransform" | "compound" => {
            "inside `<material>`, `<compound>` or `<shadingFrameTransform>`"
        }
        "albedo" => "inside `<diffuse>` or `<phong>`",
        "sharpness" => "inside `<phong>`",
        "texture" => "inside `<albedo>`, `<sharpness>`, `<shadingFrameTransform>` or `<scene>`",
        "normalMap" | "bumpMap" => "inside `<shadingFrameTransform>` of that type",
        "scene" => "at the top of the file",
        _ => "elsewhere",
    }
}

enum Memo<H> {
    InProgress,
    Done(Option<H>),
}

struct Def<'e> {
    el: &'e Element,
    path: Vec<String>,
}

/// Resolves `root` (the `<scene>` element). Paths in the scene are relative
/// to `base_dir`.
pub fn resolve(root: &Element, base_dir: &Path, diags: &mut Diagnostics) -> Ir {
    let mut r = Resolver {
        diags,
        base_dir: base_dir.to_path_buf(),
        ir: Ir::default(),
        defs: HashMap::new(),
        memo_nodes: HashMap::new(),
        memo_meshes: HashMap::new(),
        memo_materials: HashMap::new(),
        memo_diffuse: HashMap::new(),
        memo_phong: HashMap::new(),
        in_progress: Vec::new(),
        path: Vec::new(),
    };
    if root.name != "scene" {
        let mut d = Diagnostic::error(format!(
            "the root element is `<{}>`, not `<scene>`",
            root.name
        ))
        .at(root.name_span, "expected `<scene>`");
        d = d.help("wrap the whole scene in `<scene> ... </scene>`");
        r.diags.push(d);
        return r.ir;
    }
    r.path.push("scene".into());
    let mut path = vec!["scene".to_string()];
    r.collect_defs(root, &mut path);
    r.scene(root);
    r.check_preloads();
    r.ir
}

struct Resolver<'e, 'd> {
    diags: &'d mut Diagnostics,
    base_dir: PathBuf,
    ir: Ir,
    defs: HashMap<(Kind, String), Def<'e>>,
    memo_nodes: HashMap<String, Memo<Handle<Node>>>,
    memo_meshes: HashMap<String, Memo<Handle<Node>>>,
    memo_materials: HashMap<String, Memo<Handle<MaterialIr>>>,
    memo_diffuse: HashMap<String, Memo<Handle<DiffuseIr>>>,
    memo_phong: HashMap<String, Memo<Handle<PhongIr>>>,
    in_progress: Vec<(Kind, String)>,
    path: Vec<String>,
}

fn canonical_name(name: &str) -> &str {
    ELEMENT_ALIASES
        .iter()
        .find(|(a, _)| *a == name)
        .map_or(name, |(_, n)| n)
}

fn path_entry(el: &Element) -> String {
    let name = canonical_name(&el.name);
    if let Some(id) = el.attr("id") {
        format!("{name}#{}", id.value)
    } else if let Some(r) = el.attr("ref") {
        format!("{name}@{}", r.value)
    } else if let Some(t) = el.attr("type") {
        format!("{name}[{}]", t.value)
    } else {
        name.to_string()
    }
}

impl<'e> Resolver<'e, '_> {
    fn path_str(&self) -> String {
        self.path.join(" > ")
    }

    fn attrs(&mut self, el: &'e Element, allowed: &[&str]) -> Attrs<'e> {
        let path = self.path_str();
        Attrs::new(el, path, allowed, self.diags)
    }

    fn enter(&mut self, el: &Element) {
        self.path.push(path_entry(el));
    }
    fn leave(&mut self) {
        self.path.pop();
    }

    /// Pass 1: every id of every kind, so refs may point forward.
    fn collect_defs(&mut self, el: &'e Element, path: &mut Vec<String>) {
        for child in &el.children {
            path.push(path_entry(child));
            let is_ref = child.attr("ref").is_some();
            if let (Some(kind), Some(id)) = (Kind::of(&child.name), child.attr("id")) {
                if !is_ref {
                    let key = (kind, id.value.clone());
                    if let Some(prev) = self.defs.get(&key) {
                        let prev_span = prev
                            .el
                            .attr("id")
                            .map_or(prev.el.name_span, |a| a.value_span);
                        self.diags.push(
                            Diagnostic::error(format!("duplicate {} id `{}`", kind.name(), id.value))
                                .at(id.value_span, "defined again here")
                                .also(prev_span, "first defined here")
                                .help("ids must be unique per element kind; rename one, or use `ref` to reuse the first")
                                .note(format!("in {}", path.join(" > "))),
                        );
                    } else {
                        self.defs.insert(
                            key,
                            Def {
                                el: child,
                                path: path.clone(),
                            },
                        );
                    }
                }
            }
            if !is_ref {
                self.collect_defs(child, path);
            }
            path.pop();
        }
    }

    /// Reports a child element that is not allowed in `parent`.
    fn unexpected(&mut self, parent: &Element, child: &Element, allowed: &[&str]) {
        let name = child.name.as_str();
        let known = ALL_ELEMENTS.contains(&name);
        let mut d = if known {
            Diagnostic::error(format!(
                "`<{name}>` is not allowed inside `<{}>`",
                canonical_name(&parent.name)
            ))
            .at(child.name_span, "not allowed here")
            .help(format!("`<{name}>` belongs {}", home_of(name)))
        } else {
            let d = Diagnostic::error(format!("unknown element `<{name}>`"))
                .at(child.name_span, "unknown element");
            match nearest(name, allowed.iter().copied())
                .or_else(|| nearest(name, ALL_ELEMENTS.iter().copied()))
            {
                Some(n) => d.help(format!("did you mean `<{n}>`?")),
                None => d,
            }
        };
        if !known || allowed.is_empty() {
            if allowed.is_empty() {
                d = d.note(format!(
                    "`<{}>` has no child elements",
                    canonical_name(&parent.name)
                ));
            } else {
                d = d.note(format!(
                    "`<{}>` may contain {}",
                    canonical_name(&parent.name),
                    allowed
                        .iter()
                        .map(|a| format!("`<{a}>`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        }
        let path = self.path_str();
        self.diags.push(d.note(format!("in {path}")));
    }

    /// The child's canonical name, warning for aliases.
    fn child_name<'c>(&mut self, child: &'c Element) -> &'c str {
        let name = canonical_name(&child.name);
        if name != child.name {
            let path = self.path_str();
            self.diags.push(
                Diagnostic::warning(format!(
                    "`<{}>` is an old spelling of `<{name}>`",
                    child.name
                ))
                .at(child.name_span, "accepted as an alias")
                .help(format!("write `<{name}>`"))
                .note(format!("in {path}")),
            );
        }
        name
    }

    fn no_children(&mut self, el: &Element) {
        for c in &el.children {
            self.unexpected(el, c, &[]);
        }
    }

    fn scene(&mut self, scene: &'e Element) {
        self.attrs(scene, &[]);
        let mut camera: Option<&Element> = None;
        let mut renderer: Option<&Element> = None;
        let mut intersector: Option<&Element> = None;
        for child in &scene.children {
            let name = self.child_name(child);
            let once = |slot: &mut Option<&'e Element>, diags: &mut Diagnostics, what: &str| {
                if let Some(first) = slot {
                    diags.push(
                        Diagnostic::error(format!("more than one `<{what}>`"))
                            .at(child.name_span, "second one here")
                            .also(first.name_span, "first one here")
                            .help(format!("a scene has at most one `<{what}>`; remove one")),
                    );
                    false
                } else {
                    *slot = Some(child);
                    true
                }
            };
            match name {
                "camera" => {
                    if once(&mut camera, self.diags, "camera") {
                        self.enter(child);
                        self.camera(child);
                        self.leave();
                    }
                }
                "renderer" => {
                    if once(&mut renderer, self.diags, "renderer") {
                        self.enter(child);
                        self.ir.renderer = self.renderer(child);
                        self.leave();
                    }
                }
                "intersector" => {
                    if once(&mut intersector, self.diags, "intersector") {
                        self.enter(child);
                        self.ir.intersector = self.intersector(child);
                        self.leave();
                    }
                }
                "sceneGraphNode" | "triangleMesh" => {
                    if let Some(h) = self.node_use(child) {
                        self.ir.roots.push(h);
                    }
                }
                "material" => {
                    // A definition only; lowered so that its errors show.
                    if let Some(h) = self.material_use(child) {
                        self.ir.material_defs.push(h);
                    }
                }
                "light" => {
                    self.enter(child);
                    self.light(child);
                    self.leave();
                }
                "texture" => {
                    self.enter(child);
                    if let Some(h) = self.texture(child, ColorSpace::Linear) {
                        self.ir.textures[h].preload = true;
                    }
                    self.leave();
                }
                _ => self.unexpected(
                    scene,
                    child,
                    &[
                        "camera",
                        "sceneGraphNode",
                        "triangleMesh",
                        "material",
                        "light",
                        "intersector",
                        "texture",
                        "renderer",
                    ],
                ),
            }
        }
    }

    fn camera(&mut self, el: &'e Element) {
        let a = self.attrs(el, &["eye", "view", "up", "fov", "width", "height", "auto"]);
        self.no_children(el);
        let d = CameraIr::default();
        let mut cam = CameraIr {
            eye: a.or(self.diags, "eye", d.eye, values::vec3, ""),
            view: a.or(self.diags, "view", d.view, values::vec3, ""),
            up: a.or(self.diags, "up", d.up, values::vec3, ""),
            fov: a.or(
                self.diags,
                "fov",
                d.fov,
                float_where(
                    |v| v > 0.0 && v < 180.0,
                    "fov is the full vertical angle in degrees, 0 < fov < 180",
                ),
                "",
            ),
            width: a.or(
                self.diags,
                "width",
                256,
                in_range_int(1, 16384),
                "width is in pixels, 1..=16384",
            ) as u32,
            height: a.or(
                self.diags,
                "height",
                256,
                in_range_int(1, 16384),
                "height is in pixels, 1..=16384",
            ) as u32,
            auto: a.or(self.diags, "auto", false, values::boolean, ""),
            span: Some(el.name_span),
        };
        let view_span = a.get("view").map_or(el.name_span, |x| x.value_span);
        if cam.view.length() == 0.0 {
            self.diags.push(
                Diagnostic::error("camera `view` is the zero vector")
                    .at(view_span, "zero direction")
                    .help("`view` is a direction (not a point), e.g. view=\"0 0 1\"")
                    .note(format!("in {}", a.path)),
            );
            cam.view = DVec3::Z;
        } else if cam.view.normalize().cross(cam.up).length() <= 1e-9 * cam.up.length() {
            let up_span = a.get("up").map_or(el.name_span, |x| x.value_span);
            self.diags.push(
                Diagnostic::error("camera `up` is parallel to `view` (or zero)")
                    .at(up_span, "parallel to view")
                    .also(view_span, "view")
                    .help("choose an `up` that is not parallel to `view`, e.g. up=\"0 1 0\" for a horizontal view")
                    .note(format!("in {}", a.path)),
            );
        }
        self.ir.camera = cam;
    }

    fn renderer(&mut self, el: &'e Element) -> Option<Renderer> {
        self.no_children(el);
        let types = ["raycasting", "recursiveRaytracing", "pathtracing"];
        let ty = el.attr("type").map(|t| t.value.trim().to_string());
        let allowed: &[&str] = match ty.as_deref() {
            Some("recursiveRaytracing") => &["type", "maxDepth", "samplesPerPixel"],
            Some("pathtracing") => &["type", "samplesPerPixel", "directOnly"],
            Some("raycasting") => &["type"],
            _ => &["type", "maxDepth", "samplesPerPixel", "directOnly"],
        };
        let a = self.attrs(el, allowed);
        let ty = a.choice(self.diags, "type", &types, None)?;
        let spp = |d: &mut Diagnostics, def| {
            a.or(
                d,
                "samplesPerPixel",
                def,
                in_range_int(1, 65536),
                "samplesPerPixel is 1..=65536",
            ) as u32
        };
        Some(match ty {
            "raycasting" => Renderer::Raycasting,
            "recursiveRaytracing" => Renderer::RecursiveRaytracing {
                max_depth: a.or(
                    self.diags,
                    "maxDepth",
                    5,
                    in_range_int(0, 1024),
                    "maxDepth is 0..=1024",
                ) as u32,
                samples_per_pixel: spp(self.diags, 1),
            },
            _ => Renderer::Pathtracing {
                samples_per_pixel: spp(self.diags, 16),
                direct_only: a.or(self.diags, "directOnly", false, values::boolean, ""),
            },
        })
    }

    fn intersector(&mut self, el: &'e Element) -> Option<Intersector> {
        self.no_children(el);
        let a = self.attrs(el, &["type"]);
        match a.choice(self.diags, "type", &["linear", "bvh"], None)? {
            "linear" => Some(Intersector::Linear),
            _ => Some(Intersector::Bvh),
        }
    }

    /// Warns when a `ref` element carries anything else, which is ignored.
    fn warn_ref_extras(&mut self, el: &Element) {
        let extra_attr = el.attrs.iter().find(|a| a.name != "ref");
        if extra_attr.is_some() || !el.children.is_empty() {
            let span = extra_attr.map_or_else(|| el.children[0].name_span, |a| a.name_span);
            let path = self.path_str();
            self.diags.push(
                Diagnostic::warning(format!("`<{}>` with `ref` ignores its other attributes and children", el.name))
                    .at(span, "ignored")
                    .help("a `ref` instances the named element as it was defined; move these to the definition")
                    .note(format!("in {path}")),
            );
        }
    }

    /// Common handling of `id`/`ref`: `Err(())` stops (both given);
    /// `Ok(Some(attr))` is a ref to follow.
    fn id_or_ref(&mut self, el: &'e Element) -> Result<Option<&'e crate::parse::Attr>, ()> {
        match (el.attr("id"), el.attr("ref")) {
            (Some(id), Some(r)) => {
                let path = self.path_str();
                self.diags.push(
                    Diagnostic::error(format!("`<{}>` has both `id` and `ref`", el.name))
                        .at(r.name_span, "ref here")
                        .also(id.name_span, "id here")
                        .help("use `id` to define an element and `ref` elsewhere to reuse it")
                        .note(format!("in {path}")),
                );
                Err(())
            }
            (None, Some(r)) => {
                self.warn_ref_extras(el);
                Ok(Some(r))
            }
            _ => Ok(None),
        }
    }

    /// Looks up a ref of `kind`; reports unknown ids with a suggestion.
    fn lookup(&mut self, kind: Kind, r: &crate::parse::Attr) -> Option<(&'e Element, Vec<String>)> {
        let id = r.value.clone();
        if let Some(def) = self.defs.get(&(kind, id.clone())) {
            return Some((def.el, def.path.clone()));
        }
        let same_kind: Vec<&str> = self
            .defs
            .keys()
            .filter(|(k, _)| *k == kind)
            .map(|(_, i)| i.as_str())
            .collect();
        let mut d = Diagnostic::error(format!("unknown {} `{id}`", kind.name()))
            .at(r.value_span, format!("no {} has id `{id}`", kind.name()));
        if let Some(n) = nearest(&id, same_kind.iter().copied()) {
            d = d.help(format!("did you mean `{n}`?"));
        } else if let Some((other, _)) = self.defs.keys().find(|(k, i)| *i == id && *k != kind) {
            d = d.help(format!(
                "`{id}` is a {}, not a {}",
                other.name(),
                kind.name()
            ));
        } else {
            d = d.help(format!(
                "define it somewhere with `<{} id=\"{id}\">`",
                kind.name()
            ));
        }
        let path = self.path_str();
        self.diags.push(d.note(format!("in {path}")));
        None
    }

    fn cycle(&mut self, kind: Kind, id: &str, at: Span) {
        let start = self
            .in_progress
            .iter()
            .position(|(k, i)| *k == kind && i == id)
            .unwrap_or(0);
        let mut chain: Vec<&str> = self.in_progress[start..]
            .iter()
            .map(|(_, i)| i.as_str())
            .collect();
        chain.push(id);
        let chain = chain.join(" -> ");
        let path = self.path_str();
        self.diags.push(
            Diagnostic::error(format!("reference cycle: {chain}"))
                .at(at, "refers back to an element that contains it")
                .help("an element cannot contain itself; break the cycle by removing one `ref`")
                .note(format!("in {path}")),
        );
    }

    /// What an element with `id`/`ref` stands for: itself (anonymous, or a
    /// duplicate id already reported) or a definition to lower once.
    fn target(&mut self, el: &'e Element, kind: Kind) -> Option<Target<'e>> {
        let r = self.id_or_ref(el).ok()?;
        let (def, path, at) = match (r, el.attr("id")) {
            (Some(r), _) => {
                let (def, path) = self.lookup(kind, r)?;
                (def, path, r.value_span)
            }
            (None, Some(id)) => match self.defs.get(&(kind, id.value.clone())) {
                Some(d) if std::ptr::eq(d.el, el) => (el, d.path.clone(), id.value_span),
                _ => return Some(Target::Itself(el)),
            },
            (None, None) => return Some(Target::Itself(el)),
        };
        let id = def.attr("id").map(|a| a.value.clone()).unwrap_or_default();
        Some(Target::Def(DefRef {
            kind,
            id,
            el: def,
            path,
            at,
        }))
    }

    /// Lowers `el` (anonymous) or its definition (memoised per id, with
    /// cycle detection).
    fn lower_target<H: Copy>(
        &mut self,
        el: &'e Element,
        kind: Kind,
        memo: fn(&mut Self) -> &mut HashMap<String, Memo<H>>,
        lower: fn(&mut Self, &'e Element) -> Option<H>,
    ) -> Option<H> {
        let d = match self.target(el, kind)? {
            Target::Itself(el) => return lower(self, el),
            Target::Def(d) => d,
        };
        match memo(self).get(&d.id) {
            Some(Memo::Done(h)) => return *h,
            Some(Memo::InProgress) => {
                self.cycle(d.kind, &d.id, d.at);
                return None;
            }
            None => {}
        }
        memo(self).insert(d.id.clone(), Memo::InProgress);
        self.in_progress.push((d.kind, d.id.clone()));
        let saved = std::mem::replace(&mut self.path, d.path);
        let h = lower(self, d.el);
        self.path = saved;
        self.in_progress.pop();
        memo(self).insert(d.id, Memo::Done(h));
        h
    }

    // ---- scene graph -------------------------------------------------

    /// A `sceneGraphNode` or `triangleMesh` element wherever it stands.
    fn node_use(&mut self, el: &'e Element) -> Option<Handle<Node>> {
        let kind = Kind::of(&el.name)?;
        self.enter(el);
        let h = self.node_use_inner(el, kind);
        self.leave();
        h
    }

    fn node_use_inner(&mut self, el: &'e Element, kind: Kind) -> Option<Handle<Node>> {
        let memo: fn(&mut Self) -> &mut HashMap<String, Memo<Handle<Node>>> = if kind == Kind::Node
        {
            |s| &mut s.memo_nodes
        } else {
            |s| &mut s.memo_meshes
        };
        self.lower_target(el, kind, memo, Self::lower_node)
    }

    fn lower_node(&mut self, el: &'e Element) -> Option<Handle<Node>> {
        let is_mesh = el.name == "triangleMesh";
        let a = if is_mesh {
            self.attrs(el, &["id", "ref", "filename"])
        } else {
            self.attrs(el, &["id", "ref"])
        };
        let obj = if is_mesh {
            a.get("filename").map(|f| ObjRef {
                name: f.value.clone(),
                path: self.base_dir.join(&f.value),
                span: f.value_span,
            })
        } else {
            None
        };
        let allowed: &[&str] = if is_mesh {
            &["transformation", "material", "triangle", "polygon"]
        } else {
            &[
                "transformation",
                "sceneGraphNode",
                "triangleMesh",
                "material",
            ]
        };
        let mut local = DMat4::IDENTITY;
        let mut material: Option<(Handle<MaterialIr>, Span)> = None;
        let mut children = Vec::new();
        let mut faces = Vec::new();
        let mut ok = true;
        for child in &el.children {
            let name = self.child_name(child);
            match name {
                "transformation" => {
                    self.enter(child);
                    match self.transformation(child) {
                        Some(m) => local *= m,
                        None => ok = false,
                    }
                    self.leave();
                }
                "sceneGraphNode" if !is_mesh => {
                    if let Some(h) = self.node_use(child) {
                        children.push(h);
                    }
                }
                "triangleMesh" if !is_mesh => {
                    if let Some(h) = self.node_use(child) {
                        children.push(h);
                    }
                }
                "material" => self.binding(child, &mut material),
                "triangle" | "polygon" if is_mesh => {
                    self.enter(child);
                    if let Some(f) = self.face(child) {
                        faces.push(f);
                    }
                    self.leave();
                }
                _ => self.unexpected(el, child, allowed),
            }
        }
        if !ok {
            return None;
        }
        let kind = if is_mesh {
            NodeKind::Mesh { obj, faces }
        } else {
            NodeKind::Group
        };
        Some(self.ir.nodes.push(Node {
            kind,
            id: el.attr("id").map(|a| a.value.clone()),
            local,
            material: material.map(|m| m.0),
            children,
            span: el.name_span,
        }))
    }

    /// A `<material>` child of a node: the node's binding (at most one).
    fn binding(&mut self, child: &'e Element, slot: &mut Option<(Handle<MaterialIr>, Span)>) {
        if let Some((_, first)) = slot {
            let first = *first;
            let path = self.path_str();
            self.diags.push(
                Diagnostic::error("more than one material bound to one node")
                    .at(child.name_span, "second binding")
                    .also(first, "first binding")
                    .help("a node binds at most one `<material>`; to add lobes, put them in one material (they are summed)")
                    .note(format!("in {path}")),
            );
            return;
        }
        if let Some(h) = self.material_use(child) {
            *slot = Some((h, child.name_span));
        }
    }

    fn transformation(&mut self, el: &'e Element) -> Option<DMat4> {
        self.attrs(el, &[]);
        let mut m = DMat4::IDENTITY;
        let mut ok = true;
        for child in &el.children {
            self.enter(child);
            let t = self.transform_op(el, child);
            self.leave();
            match t {
                Some(t) => m *= t,
                None => ok = false,
            }
        }
        ok.then_some(m)
    }

    fn transform_op(&mut self, parent: &Element, el: &'e Element) -> Option<DMat4> {
        self.no_children(el);
        let name = el.name.as_str();
        match name {
            "rotationX" | "rotationY" | "rotationZ" => {
                let a = self.attrs(el, &["angle"]);
                let deg = a.required(
                    self.diags,
                    "angle",
                    "90",
                    values::float,
                    "angles are in degrees",
                )?;
                let r = deg.to_radians();
                Some(match name {
                    "rotationX" => DMat4::from_rotation_x(r),
                    "rotationY" => DMat4::from_rotation_y(r),
                    _ => DMat4::from_rotation_z(r),
                })
            }
            "rotation" => {
                let a = self.attrs(el, &["angle", "axis"]);
                let deg = a.required(
                    self.diags,
                    "angle",
                    "90",
                    values::float,
                    "angles are in degrees",
                );
                let axis = a.or(self.diags, "axis", DVec3::Z, values::vec3, "");
                if axis.length() == 0.0 {
                    let span = a.get("axis").map_or(el.name_span, |x| x.value_span);
                    self.diags.push(
                        Diagnostic::error("rotation axis is the zero vector")
                            .at(span, "zero axis")
                            .help("give a non-zero axis, e.g. axis=\"0 1 0\"")
                            .note(format!("in {}", a.path)),
                    );
                    return None;
                }
                Some(DMat4::from_axis_angle(axis.normalize(), deg?.to_radians()))
            }
            "translation" => {
                let a = self.attrs(el, &["offset"]);
                let o = a.required(self.diags, "offset", "0 0 0", values::vec3, "")?;
                Some(DMat4::from_translation(o))
            }
            "scale" => {
                let a = self.attrs(el, &["scale"]);
                let s = a.required(self.diags, "scale", "1 1 1", values::vec3, "")?;
                if s.x * s.y * s.z == 0.0 {
                    let span = a.get("scale").map_or(el.name_span, |x| x.value_span);
                    self.diags.push(
                        Diagnostic::error("singular transformation: a scale factor is 0")
                            .at(span, "zero scale flattens the geometry")
                            .help("every scale component must be non-zero; remove the geometry instead of scaling it to nothing")
                            .note(format!("in {}", a.path)),
                    );
                    return None;
                }
                Some(DMat4::from_scale(s))
            }
            _ => {
                self.unexpected(
                    parent,
                    el,
                    &[
                        "rotationX",
                        "rotationY",
                        "rotationZ",
                        "rotation",
                        "translation",
                        "scale",
                    ],
                );
                None
            }
        }
    }

    fn face(&mut self, el: &'e Element) -> Option<Face> {
        self.attrs(el, &[]);
        let polygon = el.name == "polygon";
        let mut vertices = Vec::new();
        let mut spans = Vec::new();
        let mut ok = true;
        for child in &el.children {
            if child.name != "vertex" {
                self.unexpected(el, child, &["vertex"]);
                continue;
            }
            self.enter(child);
            self.no_children(child);
            let a = self.attrs(child, &["v", "n", "t"]);
            let p = a.required(self.diags, "v", "0 0 0", values::vec3, "");
            let n = a
                .get("n")
                .and_then(|_| a.required(self.diags, "n", "0 0 1", values::vec3, ""));
            let t = a
                .get("t")
                .and_then(|_| a.required(self.diags, "t", "0 0", values::vec2, ""));
            if let Some(nv) = n {
                if nv.length() == 0.0 {
                    self.diags.push(
                        Diagnostic::error("vertex normal `n` is the zero vector")
                            .at(a.get("n").map_or(child.name_span, |x| x.value_span), "zero normal")
                            .help("give a unit normal, or leave `n` out on every vertex for flat shading")
                            .note(format!("in {}", a.path)),
                    );
                    ok = false;
                }
            }
            self.leave();
            // An invalid `n` or `t` was reported; it still counts as given,
            // so the face is not also called mixed.
            let n = n.or_else(|| a.get("n").map(|_| DVec3::Z));
            let t = t.or_else(|| a.get("t").map(|_| glam::DVec2::ZERO));
            match p {
                Some(p) => {
                    vertices.push(Vertex { p, n, t });
                    spans.push(child.name_span);
                }
                None => ok = false,
            }
        }
        let path = self.path_str();
        let count = el.children.iter().filter(|c| c.name == "vertex").count();
        if !polygon && count != 3 {
            self.diags.push(
                Diagnostic::error(format!(
                    "a `<triangle>` has exactly 3 vertices, this one has {count}"
                ))
                .at(el.name_span, "wrong vertex count")
                .help("use `<polygon>` for faces with more than 3 vertices")
                .note(format!("in {path}")),
            );
            return None;
        }
        if polygon && count < 3 {
            self.diags.push(
                Diagnostic::error(format!(
                    "a `<polygon>` needs at least 3 vertices, this one has {count}"
                ))
                .at(el.name_span, "too few vertices")
                .help("add vertices, or remove the polygon")
                .note(format!("in {path}")),
            );
            return None;
        }
        for (what, has) in [
            (
                "n",
                vertices.iter().map(|v| v.n.is_some()).collect::<Vec<_>>(),
            ),
            ("t", vertices.iter().map(|v| v.t.is_some()).collect()),
        ] {
            if has.iter().any(|h| *h) && !has.iter().all(|h| *h) {
                let (i, _) = has
                    .iter()
                    .enumerate()
                    .find(|(_, h)| !**h)
                    .unwrap_or((0, &false));
                let span = spans.get(i).copied().unwrap_or(el.name_span);
                self.diags.push(
                    Diagnostic::error(format!(
                        "some vertices of this face have `{what}` and some do not"
                    ))
                    .at(span, format!("no `{what}` here"))
                    .also(el.name_span, "in this face")
                    .help(format!(
                        "give `{what}` on every vertex of the face or on none"
                    ))
                    .note(format!("in {path}")),
                );
                ok = false;
            }
        }
        ok.then_some(Face {
            vertices,
            polygon,
            span: el.name_span,
        })
    }

    // ---- materials ---------------------------------------------------

    /// A `<material>` or `<compound>` element wherever it stands.
    fn material_use(&mut self, el: &'e Element) -> Option<Handle<MaterialIr>> {
        self.enter(el);
        let h = self.material_use_inner(el);
        self.leave();
        h
    }

    fn material_use_inner(&mut self, el: &'e Element) -> Option<Handle<MaterialIr>> {
        self.lower_target(
            el,
            Kind::Material,
            |s| &mut s.memo_materials,
            Self::lower_material,
        )
    }

    fn lower_material(&mut self, el: &'e Element) -> Option<Handle<MaterialIr>> {
        self.attrs(el, &["id", "ref"]);
        let items = self.bsdf_items(el, &[])?;
        Some(self.ir.materials.push(MaterialIr {
            id: el.attr("id").map(|a| a.value.clone()),
            items,
            span: el.name_span,
        }))
    }

    /// The summed children of a material, compound or frame. `extra` names
    /// children the caller handles itself (skipped here).
    fn bsdf_items(&mut self, el: &'e Element, extra: &[&str]) -> Option<Vec<BsdfIr>> {
        let mut items = Vec::new();
        let mut ok = true;
        for child in &el.children {
            let name = self.child_name(child);
            if extra.contains(&name) {
                continue;
            }
            match name {
                "diffuse" => match self.leaf_use(child, Kind::Diffuse) {
                    Some(Leaf::Diffuse(h)) => items.push(BsdfIr::Diffuse(h)),
                    _ => ok = false,
                },
                "phong" => match self.leaf_use(child, Kind::Phong) {
                    Some(Leaf::Phong(h)) => items.push(BsdfIr::Phong(h)),
                    _ => ok = false,
                },
                "material" | "compound" => match self.material_use(child) {
                    Some(h) => items.push(BsdfIr::Material(h)),
                    None => ok = false,
                },
                "shadingFrameTransform" => {
                    self.enter(child);
                    let f = self.frame(child);
                    self.leave();
                    match f {
                        Some(f) => items.push(f),
                        None => ok = false,
                    }
                }
                _ => {
                    let mut allowed = vec![
                        "shadingFrameTransform",
                        "diffuse",
                        "phong",
                        "material",
                        "compound",
                    ];
                    allowed.extend_from_slice(extra);
                    self.unexpected(el, child, &allowed);
                }
            }
        }
        ok.then_some(items)
    }

    fn leaf_use(&mut self, el: &'e Element, kind: Kind) -> Option<Leaf> {
        self.enter(el);
        let h = self.leaf_use_inner(el, kind);
        self.leave();
        h
    }

    fn leaf_use_inner(&mut self, el: &'e Element, kind: Kind) -> Option<Leaf> {
        if kind == Kind::Diffuse {
            self.lower_target(el, kind, |s| &mut s.memo_diffuse, Self::lower_diffuse)
                .map(Leaf::Diffuse)
        } else {
            self.lower_target(el, kind, |s| &mut s.memo_phong, Self::lower_phong)
                .map(Leaf::Phong)
        }
    }

    fn lower_diffuse(&mut self, el: &'e Element) -> Option<Handle<DiffuseIr>> {
        self.attrs(el, &["id", "ref"]);
        let mut albedo = None;
        for child in &el.children {
            match child.name.as_str() {
                "albedo" => {
                    if self.once(&albedo, child) {
                        albedo = Some(self.albedo(child)?);
                    }
                }
                _ => self.unexpected(el, child, &["albedo"]),
            }
        }
        Some(self.ir.diffuse.push(DiffuseIr {
            id: el.attr("id").map(|a| a.value.clone()),
            albedo: albedo.unwrap_or(ColorIr::Const(DVec3::splat(DEFAULT_DIFFUSE_ALBEDO))),
            span: el.name_span,
        }))
    }

    fn lower_phong(&mut self, el: &'e Element) -> Option<Handle<PhongIr>> {
        self.attrs(el, &["id", "ref"]);
        let mut albedo = None;
        let mut sharpness = None;
        for child in &el.children {
            match child.name.as_str() {
                "albedo" => {
                    if self.once(&albedo, child) {
                        albedo = Some(self.albedo(child)?);
                    }
                }
                "sharpness" => {
                    if self.once(&sharpness, child) {
                        sharpness = Some(self.sharpness(child)?);
                    }
                }
                _ => self.unexpected(el, child, &["albedo", "sharpness"]),
            }
        }
        Some(self.ir.phong.push(PhongIr {
            id: el.attr("id").map(|a| a.value.clone()),
            albedo: albedo.unwrap_or(ColorIr::Const(DVec3::splat(DEFAULT_PHONG_ALBEDO))),
            sharpness: sharpness.unwrap_or(ScalarIr::Const(DEFAULT_PHONG_SHARPNESS)),
            span: el.name_span,
        }))
    }

    /// Reports a second occurrence of a child that may appear once.
    fn once<T>(&mut self, slot: &Option<T>, child: &Element) -> bool {
        if slot.is_some() {
            let path = self.path_str();
            self.diags.push(
                Diagnostic::error(format!("`<{}>` is given twice", child.name))
                    .at(child.name_span, "second one")
                    .help("remove one of them")
                    .note(format!("in {path}")),
            );
            false
        } else {
            true
        }
    }

    /// The single `<texture>` child of `el`, if any, lowered for `space`;
    /// `report_others`: other children are errors (else the caller checks them).
    fn texture_child(
        &mut self,
        el: &'e Element,
        space: ColorSpace,
        report_others: bool,
    ) -> Result<Option<Handle<TextureIr>>, ()> {
        let mut tex = None;
        let mut ok = true;
        let mut seen = false;
        for child in &el.children {
            if child.name == "texture" {
                if seen {
                    self.once(&Some(()), child);
                    ok = false;
                    continue;
                }
                seen = true;
                self.enter(child);
                tex = self.texture(child, space);
                self.leave();
                ok &= tex.is_some();
            } else if report_others {
                self.unexpected(el, child, &["texture"]);
            }
        }
        if ok {
            Ok(tex)
        } else {
            Err(())
        }
    }

    fn albedo(&mut self, el: &'e Element) -> Option<ColorIr> {
        self.enter(el);
        let a = self.attrs(el, &["value"]);
        let value = a
            .get("value")
            .and_then(|_| a.required(self.diags, "value", "0.5", values::color, ""));
        let had_value = a.get("value").is_some();
        let tex = self.texture_child(el, ColorSpace::Srgb, true);
        self.leave();
        match (tex.ok()?, value) {
            (Some(t), _) => {
                if had_value {
                    self.diags.push(
                        Diagnostic::warning(
                            "albedo has both a texture and a value; the texture is used",
                        )
                        .at(
                            a.get("value").map_or(el.name_span, |x| x.name_span),
                            "ignored",
                        )
                        .help("remove `value`, or remove the `<texture>` to use the constant")
                        .note(format!("in {}", a.path)),
                    );
                }
                Some(ColorIr::Texture(t))
            }
            (None, Some(v)) => {
                if v.max_element() > 1.0 {
                    self.diags.push(
                        Diagnostic::warning("albedo above 1 reflects more light than it receives")
                            .at(
                                a.get("value").map_or(el.name_span, |x| x.value_span),
                                "energy gain",
                            )
                            .help("albedos are reflectances in [0, 1]")
                            .note(format!("in {}", a.path)),
                    );
                }
                Some(ColorIr::Const(v))
            }
            (None, None) if had_value => None,
            (None, None) => {
                a.missing(self.diags, "value", "0.5");
                None
            }
        }
    }

    fn sharpness(&mut self, el: &'e Element) -> Option<ScalarIr> {
        self.enter(el);
        let a = self.attrs(el, &["value", "channel"]);
        let value = a.get("value").map(|_| {
            a.required(
                self.diags,
                "value",
                "10",
                float_where(|v| v >= 0.0, "sharpness >= 0"),
                "",
            )
        });
        let channel = a.get("channel").map(|_| {
            a.required(
                self.diags,
                "channel",
                "0",
                in_range_int(0, 3),
                "channel is 0..=3 (r, g, b, a)",
            )
        });
        let tex = self.texture_child(el, ColorSpace::Linear, true);
        self.leave();
        let tex = tex.ok()?;
        if matches!(value, Some(None)) || matches!(channel, Some(None)) {
            return None;
        }
        let value = value.flatten();
        let channel = channel.flatten();
        match tex {
            Some(texture) => Some(ScalarIr::Texture {
                texture,
                channel: channel.unwrap_or(0) as u8,
                scale: value.unwrap_or(1.0),
            }),
            None => {
                if channel.is_some() {
                    self.diags.push(
                        Diagnostic::warning("`channel` without a `<texture>` is ignored")
                            .at(
                                a.get("channel").map_or(el.name_span, |x| x.name_span),
                                "ignored",
                            )
                            .help("add a `<texture>` child, or remove `channel`")
                            .note(format!("in {}", a.path)),
                    );
                }
                match value {
                    Some(v) => Some(ScalarIr::Const(v)),
                    None => {
                        a.missing(self.diags, "value", "10");
                        None
                    }
                }
            }
        }
    }

    /// `<shadingFrameTransform type="normalMap|bumpMap">`.
    fn frame(&mut self, el: &'e Element) -> Option<BsdfIr> {
        let ty = el.attr("type").map(|t| t.value.trim().to_string());
        let allowed: &[&str] = if ty.as_deref() == Some("bumpMap") {
            &["type", "scale", "channel"]
        } else {
            &["type"]
        };
        let a = self.attrs(el, allowed);
        let ty = a.choice(self.diags, "type", &["normalMap", "bumpMap"], None);
        let scale = a.or(self.diags, "scale", 1.0, values::float, "");
        let channel = a.or(
            self.diags,
            "channel",
            0,
            in_range_int(0, 3),
            "channel is 0..=3 (r, g, b, a)",
        ) as u8;
        // The texture stands directly in the frame, or in a `<normalMap>` /
        // `<bumpMap>` child (the format text's wording) with the material.
        let wrapper = ty.unwrap_or("normalMap");
        let mut tex = self.texture_child(el, ColorSpace::Linear, false).ok()?;
        let mut items = self.bsdf_items(el, &["texture", wrapper])?;
        let mut ok = true;
        for w in el.children.iter().filter(|c| c.name == wrapper) {
            self.enter(w);
            self.attrs(w, &[]);
            match self.texture_child(w, ColorSpace::Linear, false) {
                Ok(Some(t)) if tex.is_none() => tex = Some(t),
                Ok(Some(_)) => {
                    let path = self.path_str();
                    self.diags.push(
                        Diagnostic::error("the shading frame has two textures")
                            .at(w.name_span, "second texture in here")
                            .help("give the `<texture>` once, in the frame or in its wrapper")
                            .note(format!("in {path}")),
                    );
                    ok = false;
                }
                Ok(None) => {}
                Err(()) => ok = false,
            }
            match self.bsdf_items(w, &["texture"]) {
                Some(more) => items.extend(more),
                None => ok = false,
            }
            self.leave();
        }
        let ty = ty?;
        let Some(texture) = tex else {
            self.diags.push(
                Diagnostic::error(format!("the `{ty}` shading frame has no `<texture>`"))
                    .at(el.name_span, "texture missing")
                    .help("add `<texture filename=\"...\"/>` holding the map")
                    .note(format!("in {}", a.path)),
            );
            return None;
        };
        if !ok {
            return None;
        }
        if items.is_empty() {
            self.diags.push(
                Diagnostic::warning(format!(
                    "the `{ty}` shading frame has no material to perturb; it reflects nothing"
                ))
                .at(el.name_span, "empty")
                .help("add the `<diffuse>`, `<phong>` or `<material>` it applies to")
                .note(format!("in {}", a.path)),
            );
        }
        let frame = if ty == "normalMap" {
            FrameIr::NormalMap { texture }
        } else {
            FrameIr::BumpMap {
                texture,
                scale,
                channel,
            }
        };
        Some(BsdfIr::Frame {
            frame,
            items,
            span: el.name_span,
        })
    }

    fn texture(&mut self, el: &'e Element, color_space: ColorSpace) -> Option<Handle<TextureIr>> {
        self.no_children(el);
        let a = self.attrs(el, &["type", "filename", "repeat"]);
        let filter = match a.choice(
            self.diags,
            "type",
            &["nearest", "bilinear"],
            Some("bilinear"),
        ) {
            Some("nearest") => Filter::Nearest,
            Some(_) => Filter::Bilinear,
            None => return None,
        };
        let repeat = a.or(self.diags, "repeat", true, values::boolean, "");
        let file = a.required(
            self.diags,
            "filename",
            "textures/wood.png",
            |s| {
                if s.trim().is_empty() {
                    Err("the file name is empty".to_string())
                } else {
                    Ok(s.to_string())
                }
            },
            "",
        )?;
        let file_span = a.get("filename").map_or(el.name_span, |f| f.value_span);
        Some(self.ir.textures.push(TextureIr {
            path: self.base_dir.join(&file),
            name: file,
            filter,
            repeat,
            color_space,
            preload: false,
            span: el.name_span,
            file_span,
        }))
    }

    fn check_preloads(&mut self) {
        for (_, t) in self.ir.textures.iter().filter(|(_, t)| t.preload) {
            let used = self
                .ir
                .textures
                .iter()
                .any(|(_, u)| !u.preload && u.path == t.path && u.filter == t.filter);
            if !used {
                self.diags.push(
                    Diagnostic::warning(format!("texture `{}` is preloaded but never used", t.name))
                        .at(t.file_span, "unused")
                        .help("a `<texture>` directly under `<scene>` only preloads; use the same file and type in an `<albedo>`, `<sharpness>` or shading frame, or remove it"),
                );
            }
        }
    }

    // ---- lights --------------------------------------------------------

    fn light(&mut self, el: &'e Element) {
        let ty = el.attr("type").map(|t| t.value.trim().to_string());
        let allowed: &[&str] = match ty.as_deref() {
            Some("directional") => &["type", "direction", "power"],
            Some("spot") => &[
                "type",
                "direction",
                "power",
                "position",
                "cutoff",
                "sharpness",
                "attenuation",
            ],
            Some("point") => &["type", "position", "power", "attenuation"],
            Some("area") => &["type", "power", "attenuation"],
            _ => &[
                "type",
                "direction",
                "power",
                "position",
                "cutoff",
                "sharpness",
                "attenuation",
            ],
        };
        let a = self.attrs(el, allowed);
        let Some(ty) = a.choice(
            self.diags,
            "type",
            &["directional", "spot", "point", "area"],
            None,
        ) else {
            return;
        };
        let power = a.or(
            self.diags,
            "power",
            DVec3::ONE,
            values::color,
            "power is linear RGB >= 0",
        );
        let position = a.or(self.diags, "position", DVec3::ZERO, values::vec3, "");
        let attenuation = a.or(
            self.diags,
            "attenuation",
            DVec3::new(0.0, 0.0, 1.0),
            |s| {
                let v = values::vec3(s)?;
                if v.min_element() < 0.0 {
                    Err("attenuation coefficients must be >= 0".into())
                } else if v.max_element() == 0.0 {
                    Err("attenuation `0 0 0` divides by zero".into())
                } else {
                    Ok(v)
                }
            },
            "attenuation is \"a0 a1 a2\" with att(d) = a0 + a1 d + a2 d^2; the default \"0 0 1\" is physically exact",
        );
        let mut direction = a.or(self.diags, "direction", DVec3::Z, values::vec3, "");
        if (ty == "spot" || ty == "directional") && direction.length() == 0.0 {
            self.diags.push(
                Diagnostic::error("light `direction` is the zero vector")
                    .at(
                        a.get("direction").map_or(el.name_span, |x| x.value_span),
                        "zero direction",
                    )
                    .help("give the direction the light travels, e.g. direction=\"0 -1 0\"")
                    .note(format!("in {}", a.path)),
            );
            return;
        }
        if direction.length() > 0.0 {
            direction = direction.normalize();
        }
        if ty != "area" {
            self.no_children(el);
        }
        if power == DVec3::ZERO {
            self.diags.push(
                Diagnostic::warning("light with power 0 is dropped")
                    .at(
                        a.get("power").map_or(el.name_span, |x| x.value_span),
                        "no power",
                    )
                    .help("give a positive power, or remove the light")
                    .note(format!("in {}", a.path)),
            );
            return;
        }
        let span = el.name_span;
        let light = match ty {
            "point" => LightIr::Point {
                position,
                power,
                attenuation,
                span,
            },
            "directional" => LightIr::Directional {
                direction,
                power,
                span,
            },
            "spot" => {
                let cutoff = a.or(
                    self.diags,
                    "cutoff",
                    45.0,
                    float_where(
                        |v| v > 0.0 && v <= 180.0,
                        "the cutoff half-angle is in degrees, 0 < cutoff <= 180",
                    ),
                    "",
                );
                let sharpness = a.or(
                    self.diags,
                    "sharpness",
                    0.0,
                    float_where(|v| v >= 0.0, "sharpness >= 0"),
                    "",
                );
                LightIr::Spot {
                    position,
                    direction,
                    power,
                    cutoff,
                    sharpness,
                    attenuation,
                    span,
                }
            }
            _ => {
                let mut material = None;
                let mut geometry = Vec::new();
                for child in &el.children {
                    match self.child_name(child) {
                        "material" => self.binding(child, &mut material),
                        "sceneGraphNode" | "triangleMesh" => {
                            if let Some(h) = self.node_use(child) {
                                geometry.push(h);
                            }
                        }
                        _ => self.unexpected(
                            el,
                            child,
                            &["material", "sceneGraphNode", "triangleMesh"],
                        ),
                    }
                }
                if geometry.is_empty()
                    && !el
                        .children
                        .iter()
                        .any(|c| c.name == "sceneGraphNode" || c.name == "triangleMesh")
                {
                    self.diags.push(
                        Diagnostic::error("an area light needs geometry")
                            .at(el.name_span, "no shape")
                            .help("add a `<triangleMesh>` or `<sceneGraphNode>` child giving the emitting surface")
                            .note(format!("in {}", a.path)),
                    );
                    return;
                }
                LightIr::Area {
                    power,
                    attenuation,
                    material: material.map(|m| m.0),
                    geometry,
                    span,
                }
            }
        };
        self.ir.lights.push(light);
    }
}

enum Target<'e> {
    Itself(&'e Element),
    Def(DefRef<'e>),
}

/// A definition reached through an `id` or a `ref` at `at`.
struct DefRef<'e> {
    kind: Kind,
    id: String,
    el: &'e Element,
    path: Vec<String>,
    at: Span,
}

enum Leaf {
    Diffuse(Handle<DiffuseIr>),
    Phong(Handle<PhongIr>),
}

/// Diffuse albedo when `<albedo>` is absent (and of the default material),
/// as Mitsuba 3's `diffuse`.
pub const DEFAULT_DIFFUSE_ALBEDO: f64 = 0.5;
/// Phong albedo when `<albedo>` is absent (Mitsuba 0.6 `phong` specularReflectance).
pub const DEFAULT_PHONG_ALBEDO: f64 = 0.2;
/// Phong sharpness when `<sharpness>` is absent (Mitsuba 0.6 `phong` exponent).
pub const DEFAULT_PHONG_SHARPNESS: f64 = 30.0;
