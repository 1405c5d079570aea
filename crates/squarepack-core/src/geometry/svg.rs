//! SVG path data (one closed subpath, y up, every command absolute or relative) into exact
//! curves, through the `svgtypes` parser.

use crate::error::Result;
use crate::geometry::Curve;

/// The curves of one closed subpath, in path order. Errors name the command that is wrong.
pub fn parse_svg_loop(data: &str) -> Result<Vec<Curve>> {
    let _ = data;
    todo!()
}
