//! Gives the compiler a build identity, `KILN_SOURCE_HASH`: a hash of the
//! sources that decide what a blob holds (this crate's and `formats`'s,
//! and the lock file that pins the decoders), so that a blob compiled by
//! an earlier build of the same version is not taken as up to date
//! (`fresh::content_hash`).

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let inputs = [
        root.join("src"),
        root.join("Cargo.toml"),
        root.join("../formats/src"),
        root.join("../formats/Cargo.toml"),
        root.join("../Cargo.lock"),
    ];
    let mut all = Vec::new();
    for i in &inputs {
        println!("cargo:rerun-if-changed={}", i.display());
        if i.is_dir() {
            files(i, &mut all);
        } else {
            all.push(i.clone());
        }
    }
    // Sorted by path relative to the crate, so that the hash does not
    // depend on where the checkout is or on directory order.
    let mut named: Vec<(String, PathBuf)> = all
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(&root)
                .unwrap_or(&p)
                .to_string_lossy()
                .replace('\\', "/");
            (rel, p)
        })
        .collect();
    named.sort();
    // FNV-1a, 64 bits: an identity, not a defence against collisions
    // crafted on purpose.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for (rel, p) in &named {
        let bytes = std::fs::read(p).unwrap_or_default();
        eat(rel.as_bytes());
        eat(&(bytes.len() as u64).to_le_bytes());
        eat(&bytes);
    }
    println!("cargo:rustc-env=KILN_SOURCE_HASH={h:016x}");
}
