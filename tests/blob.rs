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
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..3000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mut b = blob.clone();
        let i = (x % b.len() as u64) as usize;
        b[i] ^= 1 << (x >> 60 & 7);
        // The header and table have their own checksum, every section
        // its own, and padding must be zero: no flip goes unnoticed.
        assert!(parse(&b).is_err(), "flipping byte {i} went unnoticed");
    }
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
