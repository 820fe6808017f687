//! The blob as untrusted input: every truncation and many corruptions of a
//! real compiled blob give an error from `Blob::parse`, never a panic, and
//! the specific checks (magic, version, length, checksum) say what is wrong.

use formats::{AlignedBuf, Blob, BlobError};
use kiln_tests::compile;
use std::path::Path;

fn cornell() -> Vec<u8> {
    let (d, out) = compile(Path::new("scenes/texture-nearest.xml"));
    out.unwrap_or_else(|| panic!("{d}")).blob
}

fn parse(bytes: &[u8]) -> Result<(), BlobError> {
    let buf = AlignedBuf::new(bytes);
    Blob::parse(buf.as_bytes()).map(|_| ())
}

#[test]
fn a_compiled_blob_parses() {
    parse(&cornell()).unwrap();
}

#[test]
fn every_truncation_is_an_error() {
    let blob = cornell();
    for len in 0..blob.len() {
        assert!(
            parse(&blob[..len]).is_err(),
            "truncated to {len} bytes parsed"
        );
    }
}

#[test]
fn flipped_bytes_are_errors_not_panics() {
    let blob = cornell();
    for (i, b) in bit_flips(&blob, 0x9e37_79b9_7f4a_7c15) {
        // The header and table have their own checksum, every section
        // its own, and padding must be zero: no flip goes unnoticed.
        assert!(parse(&b).is_err(), "flipping byte {i} went unnoticed");
    }
}

/// 3000 copies of `blob`, each with one bit flipped (xorshift from `seed`
/// picks it), with the index of the flipped byte.
fn bit_flips(blob: &[u8], seed: u64) -> impl Iterator<Item = (usize, Vec<u8>)> + '_ {
    let mut x = seed;
    (0..3000).map(move |_| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mut b = blob.to_vec();
        let i = (x % b.len() as u64) as usize;
        b[i] ^= 1 << (x >> 60 & 7);
        (i, b)
    })
}

#[test]
fn specific_errors_name_the_problem() {
    let blob = cornell();
    let mut b = blob.clone();
    b[0] = b'X';
    assert_eq!(parse(&b), Err(BlobError::BadMagic));
    let mut b = blob.clone();
    b[8] = 99;
    assert!(matches!(
        parse(&b),
        Err(BlobError::Version { found: 99, .. })
    ));
    let err = parse(&b).unwrap_err().to_string();
    assert!(err.contains("recompile with scenec"), "{err}");
    let mut b = blob.clone();
    b.extend_from_slice(&[0; 64]);
    assert!(matches!(parse(&b), Err(BlobError::Length { .. })));
    let mut b = blob.clone();
    let last = b.len() - 1;
    // The last section ends the file (texels here); corrupt its last byte.
    let buf = AlignedBuf::new(&blob);
    let sec = Blob::parse(buf.as_bytes())
        .unwrap()
        .sections
        .iter()
        .map(|s| s.offset + s.len)
        .max()
        .unwrap() as usize;
    b[sec.min(last + 1) - 1] ^= 0xff;
    assert!(
        matches!(parse(&b), Err(BlobError::Checksum(_))),
        "{:?}",
        parse(&b)
    );
}

/// `Blob::parse_trusted` (the kernel's own validated cache) skips the
/// checksums and finiteness scans but no structural or index check: every
/// truncation is still an error, a flipped byte gives an error or a blob
/// whose indices are all in range, never a panic, and a corrupted material
/// index or BVH child is caught as by `parse`.
#[test]
fn trusted_parsing_still_checks_every_index() {
    let trusted = |bytes: &[u8]| {
        let buf = AlignedBuf::new(bytes);
        Blob::parse_trusted(buf.as_bytes()).map(|b| {
            let (nm, nt) = (b.manifest.materials.len(), b.triangles.len());
            assert!(b.tri_info.iter().all(|t| (t.material as usize) < nm));
            assert_eq!(b.shading.len(), nt);
        })
    };
    let blob = cornell();
    trusted(&blob).unwrap();
    for len in 0..blob.len() {
        assert!(trusted(&blob[..len]).is_err(), "truncated to {len} bytes");
    }
    let mut accepted = 0;
    for (_, b) in bit_flips(&blob, 0x2545_f491_4f6c_dd1d) {
        accepted += trusted(&b).is_ok() as u32;
    }
    // Flips in vertex data are accepted (that is what trusting means).
    assert!(accepted > 0);
    // A material index out of range: found by both.
    let buf = AlignedBuf::new(&blob);
    let parsed = Blob::parse(buf.as_bytes()).unwrap();
    let info = parsed
        .sections
        .iter()
        .find(|e| e.kind == formats::SectionKind::TriInfo as u32)
        .unwrap();
    let mut b = blob.clone();
    let at = info.offset as usize;
    b[at..at + 4].copy_from_slice(&1000u32.to_le_bytes());
    let err = trusted(&b).unwrap_err().to_string();
    assert!(err.contains("names material 1000"), "{err}");
}
