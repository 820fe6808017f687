//! Loads an OBJ file with plain `tobj` (the peer for the compile benchmark):
//! `cargo run --release -p scenec --example tobj_load -- mesh.obj`.

fn main() {
    let path = std::env::args().nth(1).expect("usage: tobj_load FILE.obj");
    let t = std::time::Instant::now();
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj(&path, &opts).expect("tobj failed");
    let tris: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
    println!(
        "tobj::load_obj: {tris} triangles in {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
}
