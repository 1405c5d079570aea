//! A fingerprint of every mesh squarepack makes of a folder of cases, in both mesh kinds: the
//! nodes' coordinate bits and the elements, hashed (FNV-1a, 64 bits). Two builds that print the
//! same lines make byte-identical meshes; refactors are checked with it.
//!
//! `cargo run --release --example fingerprint -- [CASES_DIR]` (default: `cases/`).
use squarepack_core::generate;
use squarepack_core::Silent;
use squarepack_core::{Case, MeshKind, Params};
use std::path::PathBuf;

/// FNV-1a: a hash whose value never changes with the Rust version, unlike `DefaultHasher`.
struct Fnv(u64);

impl Fnv {
    fn eat(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3);
        }
    }
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases")));
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    for path in paths {
        let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        for kind in [MeshKind::AllQuad, MeshKind::QuadDominant] {
            let params = Params {
                mesh: Some(kind),
                ..Params::default()
            };
            let result = generate(&case, &params, &Silent).unwrap_or_else(|e| panic!("{e}"));
            let mesh = &result.mesh;
            let mut h = Fnv(0xcbf2_9ce4_8422_2325);
            for p in &mesh.points {
                h.eat(&p[0].to_bits().to_le_bytes());
                h.eat(&p[1].to_bits().to_le_bytes());
            }
            for q in &mesh.quads {
                q.iter().for_each(|v| h.eat(&v.to_le_bytes()));
            }
            for t in &mesh.triangles {
                t.iter().for_each(|v| h.eat(&v.to_le_bytes()));
            }
            for b in &mesh.boundary {
                match b {
                    Some(b) => {
                        h.eat(&b.loop_id.to_le_bytes());
                        h.eat(&b.s.to_bits().to_le_bytes());
                    }
                    None => h.eat(&[0xff]),
                }
            }
            println!(
                "{:<20} {:<13} {:>6} nodes {:>6} quads {:>5} triangles  {:016x}",
                case.name,
                kind.name(),
                mesh.points.len(),
                mesh.quads.len(),
                mesh.triangles.len(),
                h.0
            );
        }
    }
}
