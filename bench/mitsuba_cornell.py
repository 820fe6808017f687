"""kiln's Cornell box in Mitsuba 3, and the comparison of the two renders.

Driven by bench/mitsuba-cornell.sh; runs in its virtual environment
(mitsuba, numpy). Three subcommands:

  convert SCENE.xml OUTDIR
      Reads a kiln scene with ElementTree and writes OUTDIR/scene.json (the
      Mitsuba scene description, shapes as PLY files in OUTDIR). Handles the
      subset that scenes/cornell-box.xml uses and refuses anything else:
      a <camera> without `auto`, <renderer type="pathtracing">, <intersector>,
      <material>s that are one <diffuse> with a constant <albedo value>,
      <triangleMesh>es of inline <triangle>/<polygon> faces (positions only:
      no `n`, no `t`, no `filename`, no <transformation>), and area <light>s
      with the default attenuation "0 0 1" whose geometry is such meshes.

  render OUTDIR VARIANT SPP SEEDS OUTPREFIX [--threads N]
      Loads OUTDIR/scene.json in VARIANT and renders once per seed in SEEDS
      (comma separated), in this one process, each render timed alone;
      writes OUTPREFIX-sSEED.npy (float32, H x W x 3, row 0 the top) and
      prints one JSON line per render ("first": the first render of the
      process, which for llvm_ad_rgb includes tracing and JIT compilation).

  rr-check OUTDIR
      Which continuation rays Mitsuba's rr_depth puts under Russian
      roulette (see the equivalence notes): renders OUTDIR/scene.json at
      64x64, 4 spp, in scalar_rgb with max_depth m (m - 1 continuation
      rays) and rr_depth RR_DEPTH, against rr_depth 1000 (no roulette),
      same seed. Roulette draws its number whether or not it plays, so the
      images are bit for bit the same exactly when none of the m - 1
      continuations was under roulette. Exits 1 unless that holds for
      m - 1 = RR_DEPTH - 1 (kiln's three) and fails for m - 1 = RR_DEPTH.

  compare MANIFEST.json
      The metrics, a Markdown table and the PNGs; see the docstring of
      `compare`.

Equivalence (SEMANTICS.md §4, §5, §7, §8, §9 against Mitsuba's plugins):
- faces: a triangle as is; a polygon fan-triangulated (v0 vk vk+1), which
  keeps its winding and, for the planar convex polygons accepted here, its
  surface (kiln ear-clips; the diagonal may differ, the surface does not).
  Every triangle gets its own three vertices and `face_normals`, so Mitsuba
  shades with the geometric normal cross(v1 - v0, v2 - v0), kiln's front.
- diffuse albedo -> `diffuse` reflectance, inside `twosided` (kiln reflects
  on both sides).
- area light: radiance L = power / (pi A), A the summed area of its
  triangles, as an `area` emitter on its mesh (which emits on the side of
  that same normal, as kiln's front faces do) with the light's <material> as
  the mesh's bsdf.
- camera: `perspective`, fov_axis y, fov = kiln's full vertical fov,
  to_world = look_at(eye, eye + view, up). kiln's image x runs along
  normalize(view x up); Mitsuba's look_at puts camera +x on cross(up, view)
  and its film x runs along camera -x, i.e. the same direction: no flip (the
  renders agree, red wall x = 556 on the left in both).
- film: `hdrfilm`, rgb, float32, `box` filter (radius 0.5: each sample lands
  in its own pixel only, as kiln's per-pixel box filter).
- integrator: `path`, max_depth -1, rr_depth 4 (RR_DEPTH below: kiln's
  roulette after 3 bounces), hide_emitters false; sampler `independent`,
  sample_count = spp.
- Russian roulette: kiln's first three continuation rays are never under
  roulette, the fourth and later are (`RR_AFTER = 3` in
  kernel/src/render/path.rs: roulette where depth + 1 > 3, depth 0 at the
  camera ray's hit). Mitsuba's path.cpp increments the vertex depth before
  its test `depth >= rr_depth`, so rr_depth r puts continuation r and later
  under roulette: kiln's rule is rr_depth 4. (Until 2026-12-15 this script
  used rr_depth 3, which made Mitsuba's paths shorter than kiln's: it traced
  about 14% less per sample.) `rr-check` verifies the rule on the scene.
  Both take the survival probability from the throughput's largest
  component; Mitsuba caps it at 0.95, kiln at 1, and here it never exceeds
  the largest albedo, 0.78, so the cap never acts.
"""

import json
import math
import os
import struct
import sys
import time
import xml.etree.ElementTree as ET
import zlib

import numpy as np


class Unsupported(Exception):
    pass


def vec(s, n=3):
    parts = s.replace(",", " ").split()
    if len(parts) == 1:
        parts = parts * n
    if len(parts) != n:
        raise Unsupported(f"expected {n} numbers, got {s!r}")
    return [float(p) for p in parts]


def allow_attrs(el, allowed):
    extra = set(el.attrib) - set(allowed)
    if extra:
        raise Unsupported(f"<{el.tag}> attributes {sorted(extra)} are not handled by this converter")


def diffuse_of(mat_el, defs):
    """The albedo of a <material> that is one constant <diffuse>."""
    allow_attrs(mat_el, ("id", "ref"))
    if "ref" in mat_el.attrib:
        if len(mat_el):
            raise Unsupported("<material ref> with children")
        if mat_el.get("ref") not in defs:
            raise Unsupported(f"unknown material {mat_el.get('ref')!r}")
        return defs[mat_el.get("ref")]
    kids = list(mat_el)
    if len(kids) != 1 or kids[0].tag != "diffuse":
        raise Unsupported("only materials made of exactly one <diffuse> are handled")
    d = kids[0]
    allow_attrs(d, ())
    alb = list(d)
    if len(alb) != 1 or alb[0].tag != "albedo" or len(alb[0]) or set(alb[0].attrib) != {"value"}:
        raise Unsupported("only <diffuse><albedo value=.../></diffuse> is handled (no textures)")
    return vec(alb[0].get("value"))


def faces_of(mesh_el):
    """Triangles (3 x 3 floats each) of a <triangleMesh> of inline faces."""
    allow_attrs(mesh_el, ("id",))
    tris = []
    for f in mesh_el:
        if f.tag == "material":
            continue
        if f.tag not in ("triangle", "polygon"):
            raise Unsupported(f"<{f.tag}> in <triangleMesh> is not handled")
        vs = []
        for v in f:
            if v.tag != "vertex":
                raise Unsupported(f"<{v.tag}> in <{f.tag}>")
            allow_attrs(v, ("v",))  # no normals, no texture coordinates
            vs.append(np.array(vec(v.get("v")), dtype=np.float64))
        if f.tag == "triangle" and len(vs) != 3:
            raise Unsupported(f"<triangle> with {len(vs)} vertices")
        if len(vs) < 3:
            raise Unsupported(f"<polygon> with {len(vs)} vertices")
        n = np.cross(vs[1] - vs[0], vs[2] - vs[0])
        if np.linalg.norm(n) == 0:
            raise Unsupported("degenerate first triangle of a face")
        n /= np.linalg.norm(n)
        scale = max(np.linalg.norm(p - vs[0]) for p in vs)
        for k in range(len(vs)):  # planar and convex, so a fan is the same surface
            a, b, c = vs[k], vs[(k + 1) % len(vs)], vs[(k + 2) % len(vs)]
            if abs(np.dot(a - vs[0], n)) > 1e-6 * scale:
                raise Unsupported("non-planar polygon")
            if np.dot(np.cross(b - a, c - b), n) <= 0:
                raise Unsupported("concave polygon (kiln ear-clips it; a fan would differ)")
        for k in range(1, len(vs) - 1):
            tris.append([vs[0], vs[k], vs[k + 1]])
    if not tris:
        raise Unsupported("empty <triangleMesh>")
    return np.array(tris, dtype=np.float64)


def write_ply(path, tris):
    """Binary PLY, three own vertices per triangle, in the triangles' winding."""
    v = tris.reshape(-1, 3).astype("<f4")
    nf = len(tris)
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
            "property float x\nproperty float y\nproperty float z\n"
            f"element face {nf}\nproperty list uchar int vertex_indices\nend_header\n")
    with open(path, "wb") as f:
        f.write(head.encode())
        f.write(v.tobytes())
        idx = np.arange(3 * nf, dtype="<i4").reshape(nf, 3)
        rec = np.zeros(nf, dtype=[("n", "u1"), ("i", "<i4", 3)])
        rec["n"] = 3
        rec["i"] = idx
        f.write(rec.tobytes())


def convert(xml_path, outdir):
    root = ET.parse(xml_path).getroot()
    if root.tag != "scene":
        raise Unsupported("root is not <scene>")
    defs, cam, shapes, renderer = {}, None, [], None
    os.makedirs(outdir, exist_ok=True)
    for el in root:  # definitions first (refs may come before them in the file)
        if el.tag == "material":
            if "id" not in el.attrib:
                raise Unsupported("<material> under <scene> without id")
            defs[el.get("id")] = diffuse_of(el, defs)
    for el in root:
        if el.tag == "material":
            continue
        if el.tag == "camera":
            allow_attrs(el, ("eye", "view", "up", "fov", "width", "height", "auto"))
            if el.get("auto", "false") != "false":
                raise Unsupported("camera auto placement is not handled")
            if cam is not None:
                raise Unsupported("two cameras")
            cam = dict(eye=vec(el.get("eye", "0 0 0")), view=vec(el.get("view", "0 0 1")),
                       up=vec(el.get("up", "0 1 0")), fov=float(el.get("fov", "60")),
                       width=int(el.get("width", "256")), height=int(el.get("height", "256")))
        elif el.tag == "renderer":
            allow_attrs(el, ("type", "samplesPerPixel", "directOnly"))
            if el.get("type") != "pathtracing" or el.get("directOnly", "false") != "false":
                raise Unsupported("only <renderer type=\"pathtracing\"> (not directOnly) is handled")
            renderer = dict(spp=int(el.get("samplesPerPixel", "16")))
        elif el.tag == "intersector":
            allow_attrs(el, ("type",))  # any: both return the same hits
        elif el.tag == "triangleMesh":
            mats = el.findall("material")
            if len(mats) != 1:
                raise Unsupported("a <triangleMesh> needs exactly one <material> here "
                                  "(kiln's default 0.5 is not handled)")
            shapes.append(dict(tris=faces_of(el), albedo=diffuse_of(mats[0], defs),
                               name=el.get("id")))
        elif el.tag == "light":
            allow_attrs(el, ("type", "power", "attenuation"))
            if el.get("type") != "area":
                raise Unsupported(f"light type {el.get('type')!r}")
            if vec(el.get("attenuation", "0 0 1")) != [0.0, 0.0, 1.0]:
                raise Unsupported("area light attenuation other than 0 0 1")
            power = np.array(vec(el.get("power")))
            mats = el.findall("material")
            if len(mats) > 1:
                raise Unsupported("light with two materials")
            albedo = diffuse_of(mats[0], defs) if mats else [0.0, 0.0, 0.0]
            meshes = []
            for g in el:
                if g.tag == "material":
                    continue
                if g.tag != "triangleMesh" or g.findall("material"):
                    raise Unsupported(f"<{g.tag}> in an area light")
                meshes.append(faces_of(g))
            tris = np.concatenate(meshes)
            area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1).sum()
            radiance = power / (math.pi * area)
            shapes.append(dict(tris=tris, albedo=albedo, radiance=radiance.tolist(), area=float(area),
                               power=power.tolist(), name="light"))
        else:
            raise Unsupported(f"<{el.tag}> under <scene> is not handled")
    if cam is None:
        raise Unsupported("no <camera> (kiln's defaults are not handled)")
    desc = dict(camera=cam, renderer=renderer, shapes=[])
    for i, s in enumerate(shapes):
        ply = os.path.join(outdir, f"shape{i}.ply")
        write_ply(ply, s["tris"])
        d = dict(ply=ply, albedo=s["albedo"], triangles=len(s["tris"]), name=s["name"])
        # Winding: report the face normals, so that the lamp's can be checked.
        n = np.cross(s["tris"][:, 1] - s["tris"][:, 0], s["tris"][:, 2] - s["tris"][:, 0])
        d["normals"] = sorted({tuple(np.round(x / np.linalg.norm(x), 3).tolist()) for x in n})
        for k in ("radiance", "area", "power"):
            if k in s:
                d[k] = s[k]
        desc["shapes"].append(d)
    with open(os.path.join(outdir, "scene.json"), "w") as f:
        json.dump(desc, f, indent=1)
    return desc


# Mitsuba's rr_depth for kiln's roulette rule (see the equivalence notes).
RR_DEPTH = 4


def mitsuba_scene(mi, desc, spp):
    cam = desc["camera"]
    eye = np.array(cam["eye"])
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": -1, "rr_depth": RR_DEPTH, "hide_emitters": False},
        "sensor": {
            "type": "perspective",
            "fov_axis": "y",
            "fov": cam["fov"],
            "to_world": mi.ScalarTransform4f().look_at(
                origin=eye.tolist(), target=(eye + np.array(cam["view"])).tolist(), up=cam["up"]),
            "film": {"type": "hdrfilm", "width": cam["width"], "height": cam["height"],
                     "pixel_format": "rgb", "component_format": "float32",
                     "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": spp},
        },
    }
    for i, s in enumerate(desc["shapes"]):
        sh = {"type": "ply", "filename": s["ply"], "face_normals": True,
              "bsdf": {"type": "twosided",
                       "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": s["albedo"]}}}}
        if "radiance" in s:
            sh["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": s["radiance"]}}
        scene[f"shape{i}"] = sh
    return scene


def render(outdir, variant, spp, seeds, prefix, threads=None):
    t0 = time.perf_counter()
    import mitsuba as mi
    import drjit as dr
    mi.set_variant(variant)
    if threads:
        dr.set_thread_count(threads)
    t_import = time.perf_counter() - t0
    with open(os.path.join(outdir, "scene.json")) as f:
        desc = json.load(f)
    t0 = time.perf_counter()
    scene = mi.load_dict(mitsuba_scene(mi, desc, spp))
    t_load = time.perf_counter() - t0
    for k, seed in enumerate(seeds):
        t0 = time.perf_counter()
        img = mi.render(scene, spp=spp, seed=seed)
        a = np.array(img, dtype=np.float32)  # forces evaluation (llvm: runs the kernel)
        s = time.perf_counter() - t0
        np.save(f"{prefix}-s{seed}.npy", a)
        print(json.dumps(dict(who="mitsuba", variant=variant, spp=spp, seed=seed, seconds=s,
                              first=(k == 0), threads=dr.thread_count(), import_s=t_import,
                              load_s=t_load, version=mi.__version__, drjit=dr.__version__,
                              image=f"{prefix}-s{seed}.npy")), flush=True)


def rr_check(outdir):
    """The `rr-check` subcommand (see the module docstring)."""
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    with open(os.path.join(outdir, "scene.json")) as f:
        desc = json.load(f)

    def image(max_depth, rr_depth):
        d = mitsuba_scene(mi, desc, 4)
        d["integrator"] = {"type": "path", "max_depth": max_depth, "rr_depth": rr_depth}
        d["sensor"]["film"]["width"] = d["sensor"]["film"]["height"] = 64
        return np.array(mi.render(mi.load_dict(d), spp=4, seed=7))

    ok = True
    for continuations in (RR_DEPTH - 1, RR_DEPTH):
        m = continuations + 1
        same = np.array_equal(image(m, RR_DEPTH), image(m, 1000))
        want = continuations < RR_DEPTH
        print(f"rr-check: rr_depth {RR_DEPTH}, max_depth {m} ({continuations} continuation rays): "
              f"{'no' if same else 'some'} roulette (kiln: {'none' if want else 'on the last'})")
        ok &= same == want
    if not ok:
        sys.exit(f"rr-check: Mitsuba's rr_depth {RR_DEPTH} is not kiln's roulette after 3 bounces")


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    parts = data.split(b"\n", 3)
    if parts[0] != b"PF":
        raise ValueError(f"{path}: not a colour PFM")
    w, h = (int(x) for x in parts[1].split())
    scale = float(parts[2])
    a = np.frombuffer(parts[3], dtype="<f4" if scale < 0 else ">f4", count=w * h * 3)
    return a.reshape(h, w, 3)[::-1].astype(np.float32)  # PFM rows run bottom to top


def write_png(path, rgb8):
    h, w, _ = rgb8.shape
    raw = b"".join(b"\x00" + rgb8[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def srgb8(lin):
    x = np.clip(lin, 0.0, 1.0)
    s = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.round(s * 255).astype(np.uint8)


EPS = 1e-2  # radiance units; walls are ~0.1-1, the lamp 4-17


def relmse(a, b):
    """Symmetric per-pixel relative MSE: mean over pixels and channels of
    (a - b)^2 / (((a + b) / 2)^2 + EPS). For two independent unbiased renders
    its expectation is about var(a)/m^2 + var(b)/m^2 (+ bias^2/m^2), so the
    kiln-vs-Mitsuba figure should equal the mean of kiln-vs-kiln and
    Mitsuba-vs-Mitsuba (each 2 var / m^2) when both converge to one image."""
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    return float(np.mean((a - b) ** 2 / (((a + b) / 2) ** 2 + EPS)))


def blocks(a, k):
    h, w, c = a.shape
    return a[: h // k * k, : w // k * k].reshape(h // k, k, w // k, k, c).mean(axis=(1, 3))


def block_test(imgs, x, y, ref, v0, spp, ref_spp, k=16):
    """(relative difference of the means, its z per channel, block z map) of
    X = (x-s1 + x-s2) / 2 against Y = (y-s1 + y-s2) / 2 or the reference.
    A pixel's variance at spp comes from its seed pair: (a1 - a2)^2 / 2."""
    g = lambda name: imgs[name].astype(np.float64)
    if not all(f"{n}-s{s}" in imgs for n in (x, y or v0) for s in (1, 2)) or (ref and ref not in imgs):
        return None, None, None
    x1, x2 = g(f"{x}-s1"), g(f"{x}-s2")
    X, vx = (x1 + x2) / 2, (x1 - x2) ** 2 / 4  # var of X per pixel
    if ref:
        m1, m2 = g(f"{v0}-s1"), g(f"{v0}-s2")
        Y, vy = g(ref), (m1 - m2) ** 2 / 2 * spp / ref_spp
    else:
        y1, y2 = g(f"{y}-s1"), g(f"{y}-s2")
        Y, vy = (y1 + y2) / 2, (y1 - y2) ** 2 / 4
    n = k * k
    z = (blocks(X, k) - blocks(Y, k)) / np.sqrt((blocks(vx, k) + blocks(vy, k)) / n + 1e-30)
    N = X.shape[0] * X.shape[1]
    mx, my = X.reshape(-1, 3).mean(0), Y.reshape(-1, 3).mean(0)
    zm = (mx - my) / np.sqrt((vx.reshape(-1, 3).sum(0) + vy.reshape(-1, 3).sum(0)) / N ** 2)
    return (mx - my) / my, zm, z


def compare(manifest_path):
    """Figures from the renders listed in the manifest:
    - means per channel of each image and the relative difference of the
      means, kiln against Mitsuba and seed against seed;
    - relMSE (see `relmse`) between pairs: kiln s1/kiln s2, Mitsuba s1/s2,
      kiln/Mitsuba (both seed pairings), each against the high-spp reference;
    - a block test (see `block_test`): 16 x 16-pixel block means of kiln -
      Mitsuba and of each against the reference, in units of their standard
      error from the seed-to-seed variance: a bias shows as large |z| in a
      cluster of blocks, noise alone gives mean z^2 ~ 1 and ~no |z| > 4;
    - the timings; PNGs of kiln, Mitsuba, and their difference."""
    with open(manifest_path) as f:
        m = json.load(f)
    load = lambda p: read_pfm(p) if p.endswith(".pfm") else np.load(p)
    out = []
    P = lambda s="": out.append(s)
    imgs = {k: load(v) for k, v in m["images"].items()}
    for k, v in imgs.items():
        if not np.all(np.isfinite(v)):
            P(f"warning: {k} has non-finite pixels")
    spp = m["spp"]
    P(f"### Images: {m['width']}x{m['height']}, {spp} spp (reference: {m.get('ref_spp', '-')} spp)")
    P()
    P("| image | mean R | mean G | mean B |")
    P("|---|---|---|---|")
    for k, v in imgs.items():
        mu = v.reshape(-1, 3).mean(axis=0)
        P(f"| {k} | {mu[0]:.5f} | {mu[1]:.5f} | {mu[2]:.5f} |")
    P()

    def mean_rel(a, b):
        ma, mb = imgs[a].reshape(-1, 3).mean(0), imgs[b].reshape(-1, 3).mean(0)
        return (ma - mb) / mb

    pairs = []
    have = lambda *ks: all(k in imgs for k in ks)
    for v in m["mitsuba_variants"]:
        pairs.append((f"kiln s1 vs {v} s1", "kiln-s1", f"{v}-s1", "kiln vs Mitsuba"))
        pairs.append((f"kiln s2 vs {v} s2", "kiln-s2", f"{v}-s2", "kiln vs Mitsuba"))
    pairs.append(("kiln s1 vs kiln s2", "kiln-s1", "kiln-s2", "noise floor"))
    for v in m["mitsuba_variants"]:
        pairs.append((f"{v} s1 vs {v} s2", f"{v}-s1", f"{v}-s2", "noise floor"))
    if len(m["mitsuba_variants"]) > 1:
        v0, v1 = m["mitsuba_variants"][:2]
        pairs.append((f"{v0} s1 vs {v1} s1", f"{v0}-s1", f"{v1}-s1", "Mitsuba vs Mitsuba"))
    if "ref" in imgs:
        for k in imgs:
            if k != "ref":
                pairs.append((f"{k} vs reference", k, "ref", "against the reference"))
    P("| pair | kind | relMSE | rel. diff. of means R | G | B |")
    P("|---|---|---|---|---|---|")
    for label, a, b, kind in pairs:
        if not have(a, b):
            continue
        d = mean_rel(a, b)
        P(f"| {label} | {kind} | {relmse(imgs[a], imgs[b]):.5f} | {d[0]:+.4%} | {d[1]:+.4%} | {d[2]:+.4%} |")
    P()
    v0 = m["mitsuba_variants"][0]
    if have("kiln-s1", "kiln-s2", f"{v0}-s1", f"{v0}-s2"):
        floor_k = relmse(imgs["kiln-s1"], imgs["kiln-s2"])
        floor_m = relmse(imgs[f"{v0}-s1"], imgs[f"{v0}-s2"])
        km = 0.5 * (relmse(imgs["kiln-s1"], imgs[f"{v0}-s1"]) + relmse(imgs["kiln-s2"], imgs[f"{v0}-s2"]))
        expect = 0.5 * (floor_k + floor_m)
        P(f"kiln vs {v0}: relMSE {km:.5f}; expected from noise alone (mean of the two seed-vs-seed floors) "
          f"{expect:.5f}; ratio {km / expect:.3f} (1 = same image within noise)")
        P()
    tests = []
    for v in m["mitsuba_variants"]:
        tests.append((f"kiln vs {v}", "kiln", v, None))
    if "ref" in imgs:
        tests.append(("kiln vs reference", "kiln", None, "ref"))
        for v in m["mitsuba_variants"]:
            tests.append((f"{v} vs reference", v, None, "ref"))
    rows = [(label, *block_test(imgs, x, y, r, v0, m["spp"], m.get("ref_spp") or 1))
            for label, x, y, r in tests]
    rows = [r for r in rows if r[1] is not None]
    if rows:
        P("Block test: 16 x 16-pixel block means of the difference (each side the mean of its two seeds),")
        P("divided by their standard error from the per-pixel seed-to-seed variance; for the reference, the")
        P(f"variance of {v0} scaled by spp / reference spp. Noise alone: mean z^2 ~ 1, |z| > 4 in ~0 blocks.")
        P("Whole image: the same for the image means (z of the mean).")
        P()
        P("| test | rel. diff. of means R | G | B | z of the mean (pixels independent) R | G | B | mean z^2 of blocks | blocks |z| > 3 | > 4 |")
        P("|---|---|---|---|---|---|---|---|---|---|")
        for label, rel, zm, z in rows:
            P(f"| {label} | {rel[0]:+.3%} | {rel[1]:+.3%} | {rel[2]:+.3%} | {zm[0]:+.2f} | {zm[1]:+.2f} | {zm[2]:+.2f} | "
              f"{np.mean(z ** 2):.2f} | {int((np.abs(z) > 3).sum())} | {int((np.abs(z) > 4).sum())} of {z.size} |")
        P()
        for label, rel, zm, z in rows:
            for by, bx, c in np.argwhere(np.abs(z) > 4)[:10]:
                P(f"  {label}: block x {bx * 16}-{bx * 16 + 15}, y {by * 16}-{by * 16 + 15}, {'RGB'[c]}: z {z[by, bx, c]:+.1f}")
        P()
    if m.get("times") and os.path.exists(m["times"]):
        timings(m, P)
    if m.get("gallery"):
        g = m["gallery"]
        os.makedirs(g, exist_ok=True)
        written = []
        if "kiln-s1" in imgs:
            write_png(os.path.join(g, "cornell-kiln.png"), srgb8(imgs["kiln-s1"]))
            written.append("cornell-kiln.png")
        if f"{v0}-s1" in imgs:
            write_png(os.path.join(g, "cornell-mitsuba.png"), srgb8(imgs[f"{v0}-s1"]))
            written.append("cornell-mitsuba.png")
        if have("kiln-s1", f"{v0}-s1"):
            # Signed difference of luminance, relative to the mean of the two:
            # red where kiln is brighter, blue where Mitsuba is; full colour at 50 %.
            lum = lambda x: x.astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722])
            a, b = lum(imgs["kiln-s1"]), lum(imgs[f"{v0}-s1"])
            r = np.clip((a - b) / ((a + b) / 2 + EPS) / 0.5, -1, 1)
            rgb = np.stack([np.clip(r, 0, 1), np.zeros_like(r), np.clip(-r, 0, 1)], axis=-1)
            write_png(os.path.join(g, "cornell-diff.png"), np.round(rgb * 255).astype(np.uint8))
            written.append("cornell-diff.png")
        for w in written:
            P(f"wrote {os.path.join(g, w)} ({os.path.getsize(os.path.join(g, w)) // 1024} KiB)")
        P()
    print("\n".join(out))


def timings(m, P):
    """Wall-time table: medians; Mitsuba's first render of a process apart."""
    import re
    import statistics
    recs = [json.loads(l) for l in open(m["times"]) if l.strip()]
    med = statistics.median
    kiln = {t: [r["seconds"] for r in recs if r["who"] == "kiln" and r["threads"] == t] for t in (1, 2)}
    own = {1: [], 2: []}
    summ = os.path.join(os.path.dirname(m["times"]), "kiln-summaries.txt")
    if os.path.exists(summ):
        for line in open(summ):
            t = re.match(r"threads (\d+):.* in ([0-9.]+) s", line)
            if t:
                own[int(t.group(1))].append(float(t.group(2)))
    rows = []
    for t in (2, 1):
        if kiln[t]:
            note = f"kernel's own line: {med(own[t]):.2f} s" if own[t] else ""
            rows.append(("kiln `kernel`", t, None, med(kiln[t]), min(kiln[t]), len(kiln[t]), note))
    for v in m["mitsuba_variants"]:
        for pinned in (False, True):
            rs = [r for r in recs if r["who"] == "mitsuba" and r["variant"] == v and bool(r.get("pinned")) == pinned]
            if not rs:
                continue
            first = [r["seconds"] for r in rs if r["first"]]
            warm = [r["seconds"] for r in rs if not r["first"]]
            note = (f"process start: import {rs[0]['import_s']:.2f} s, load_dict {rs[0]['load_s']:.2f} s"
                    if not pinned else "")
            rows.append((f"Mitsuba {rs[0]['version']} `{v}`", rs[0]["threads"],
                         None if pinned else first[0], med(warm), min(warm), len(warm), note))
    ref = [r for r in recs if r["who"] == "reference"]
    P(f"### Wall time of one render, {m['width']}x{m['height']}, {m['spp']} spp (medians)")
    P()
    P("| renderer | threads | cold s (first render, empty JIT cache) | warm s | best s | runs | warm / kiln same threads | best / best | note |")
    P("|---|---|---|---|---|---|---|---|---|")
    for name, t, cold, warm, best, n, note in rows:
        k = med(kiln[t]) if kiln.get(t) else None
        ratio = f"{warm / k:.2f}" if k and not name.startswith("kiln") else ("1" if k else "n/a")
        kb = min(kiln[t]) if kiln.get(t) else None
        bratio = f"{best / kb:.2f}" if kb and not name.startswith("kiln") else ("1" if kb else "n/a")
        cold_s = f"{cold:.3f}" if cold is not None else "-"
        if cold is not None and k and not name.startswith("kiln"):
            cold_s += f" ({cold / k:.2f}x kiln)"
        P(f"| {name} | {t} | {cold_s} | {warm:.3f} | {best:.3f} | {n} | {ratio} | {bratio} | {note} |")
    if kiln[1] and kiln[2]:
        P()
        P(f"kiln 2-thread speed-up: {med(kiln[1]) / med(kiln[2]):.2f}x")
    # kiln's runs before and after Mitsuba's: how far the machine's speed
    # moved while the others ran (the ratios above are uncertain by about
    # as much).
    for t in (2, 1):
        ph = {p: [r["seconds"] for r in recs if r["who"] == "kiln" and r["threads"] == t
                  and r.get("phase") == p] for p in ("before", "after")}
        if ph["before"] and ph["after"]:
            b, a = med(ph["before"]), med(ph["after"])
            drift = (a - b) / b
            P(f"kiln {t} thread{'s' if t > 1 else ''}: median {b:.3f} s before Mitsuba's runs, "
              f"{a:.3f} s after ({drift:+.1%})"
              + ("; the machine's speed changed during the run: compare the ratios with care"
                 if abs(drift) > 0.03 else ""))
    for r in ref:
        P(f"reference: Mitsuba `{r['variant']}` {r['spp']} spp seed {r['seed']}, {r['threads']} threads: {r['seconds']:.2f} s")
    P()


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    try:
        if cmd == "convert":
            d = convert(sys.argv[2], sys.argv[3])
            for s in d["shapes"]:
                extra = f", radiance {s['radiance']}, area {s['area']}" if "radiance" in s else ""
                print(f"  {s['name'] or '-'}: {s['triangles']} triangles, albedo {s['albedo']}, "
                      f"normals {s['normals']}{extra}", file=sys.stderr)
        elif cmd == "render":
            args = sys.argv[2:]
            threads = None
            if "--threads" in args:
                i = args.index("--threads")
                threads = int(args[i + 1])
                del args[i:i + 2]
            outdir, variant, spp, seeds, prefix = args
            render(outdir, variant, int(spp), [int(s) for s in seeds.split(",")], prefix, threads)
        elif cmd == "rr-check":
            rr_check(sys.argv[2])
        elif cmd == "compare":
            compare(sys.argv[2])
        else:
            sys.exit(__doc__)
    except Unsupported as e:
        sys.exit(f"mitsuba_cornell.py: unsupported scene: {e}")
