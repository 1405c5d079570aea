//! squarepack-core: quadrilateral meshing with directionality control by packing square cells
//! (Shimada, Liao & Itoh, IMR 1998).
//!
//! The modules follow the pipeline, and data flows one way through them:
//!
//! ```text
//! case ──► geometry ──► fields ──► packing ──► triangulate ──► merge ──► split ──► quality
//! (spec)   (Domain)     (d, v)     (cells →    (CDT of the    (quad-    (all-     (report)
//!                                   nodes)      nodes)         dominant)  quad)
//! ```
//!
//! [`pipeline::generate`] runs the whole chain with one [`Params`]; every step is also public on
//! its own. No global state: options travel in [`Params`], randomness comes from `Params::seed`.
//! See ARCHITECTURE.md at the repository root for the rules between modules.

pub mod case;
pub mod error;
pub mod expr;
pub mod fields;
pub mod geometry;
pub mod grid;
pub mod merge;
pub mod mesh;
pub mod packing;
pub mod params;
pub mod pipeline;
pub mod polygon;
pub mod progress;
pub mod quality;
pub mod smooth;
pub mod split;
pub mod triangulate;
pub mod vec2;

pub use case::Case;
pub use error::{Error, Result};
pub use mesh::{BoundaryPos, Mesh, Point};
pub use params::{MergeMode, MeshKind, Params};
