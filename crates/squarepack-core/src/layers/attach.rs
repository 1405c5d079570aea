//! The rows themselves: between a wall loop and the nodes a mesh of the rest of the domain put
//! on the layer's inner edge, one column per such node, n rows of quads.

use super::offset::Offset;
use crate::error::{Error, Result};
use crate::geometry::Loop;
use crate::mesh::{BoundaryPos, Mesh, Point};
use crate::vec2::{add, cross, dist, dot, lerp, norm, point_segment, scale, sub};
use std::collections::HashMap;

/// A column whose wall position lies this close to a fan's corner, in units of the distance to
/// its neighbour on the other side, starts at the corner: its first quad would otherwise be a
/// sliver with one side this short.
const FAN_SNAP: f64 = 0.35;

/// What [`attach`] needs of one layer.
pub(crate) struct Rows<'a> {
    /// The wall loop's index in the domain (and the inner edge's in the mesh of the rest).
    pub loop_id: u32,
    /// The wall loop.
    pub wall: &'a Loop,
    /// The inner edge.
    pub offset: &'a Offset,
    /// Height of each row line above the wall: 0, h0, h0 + h0·r, …, the thickness.
    pub heights: &'a [f64],
}

/// Adds the rows of `rows` to `mesh`, a mesh of the domain less the layer whose boundary loop
/// `rows.loop_id` is the layer's inner edge: those nodes become interior, the wall nodes take
/// the boundary positions. Returns the columns, each its node ids from the wall up.
pub(crate) fn attach(mesh: &mut Mesh, rows: &Rows) -> Result<Vec<Vec<u32>>> {
    let mut top = edge_nodes(mesh, rows.loop_id);
    let length = rows.offset.length;
    let index = SideIndex::new(rows.offset);
    let mut feet: Vec<f64> = top
        .iter()
        .map(|&i| index.foot_of(mesh.points[i as usize]))
        .collect();
    check_order(&feet, rows, &mesh.points, &top)?;
    snap_to_corners(&mut feet, rows.offset);
    even_fans(&mut feet, length);
    // Start at a column that does not share its wall node with the one before it, so no run
    // of columns around one corner wraps past the end.
    let start = (0..feet.len())
        .find(|&j| feet[j] != feet[(j + feet.len() - 1) % feet.len()])
        .unwrap_or(0);
    top.rotate_left(start);
    feet.rotate_left(start);

    let n = rows.heights.len() - 1;
    let thickness = rows.heights[n];
    let mut columns: Vec<Vec<u32>> = Vec::with_capacity(top.len());
    for (j, (&t, &f)) in top.iter().zip(&feet).enumerate() {
        let wall_node = if j > 0 && feet[j - 1] == f {
            columns[j - 1][0]
        } else {
            let b = BoundaryPos {
                loop_id: rows.loop_id,
                s: f,
            };
            new_node(mesh, rows.wall.point_at(f), Some(b))
        };
        let (w, tp) = (mesh.points[wall_node as usize], mesh.points[t as usize]);
        let mut column = vec![wall_node];
        for &y in &rows.heights[1..n] {
            column.push(new_node(mesh, lerp(w, tp, y / thickness), None));
        }
        column.push(t);
        mesh.boundary[t as usize] = None;
        columns.push(column);
    }
    let first_new = (mesh.quads.len(), mesh.triangles.len());
    let m = columns.len();
    for j in 0..m {
        let (a, b) = (&columns[j], &columns[(j + 1) % m]);
        let wedge = a[0] == b[0];
        for k in usize::from(wedge)..n {
            mesh.quads.push([a[k], b[k], b[k + 1], a[k + 1]]);
        }
    }
    fan_tips(mesh, &columns, rows.heights);
    orient(mesh, first_new);
    Ok(columns)
}

fn new_node(mesh: &mut Mesh, p: Point, b: Option<BoundaryPos>) -> u32 {
    mesh.points.push(p);
    mesh.boundary.push(b);
    (mesh.points.len() - 1) as u32
}

/// The nodes on boundary loop `loop_id`, in arc-length order.
fn edge_nodes(mesh: &Mesh, loop_id: u32) -> Vec<u32> {
    let mut nodes: Vec<(f64, u32)> = mesh
        .boundary
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.filter(|b| b.loop_id == loop_id).map(|b| (b.s, i as u32)))
        .collect();
    nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
    nodes.into_iter().map(|(_, i)| i).collect()
}

/// The offset polygon's sides by the grid cells their bounding boxes cover, a cell as large as
/// the longest side: a point on the polygon lies in a cell its own side covers.
struct SideIndex<'a> {
    offset: &'a Offset,
    cell: f64,
    sides: HashMap<(i64, i64), Vec<usize>>,
}

impl<'a> SideIndex<'a> {
    fn new(offset: &'a Offset) -> SideIndex<'a> {
        let k = offset.points.len();
        let side = |i: usize| (offset.points[i], offset.points[(i + 1) % k]);
        let longest = (0..k)
            .map(|i| dist(side(i).0, side(i).1))
            .fold(0.0, f64::max);
        let cell = longest.max(f64::MIN_POSITIVE);
        let mut sides: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for i in 0..k {
            let (a, b) = side(i);
            let (lo, hi) = (
                key(cell, [a[0].min(b[0]), a[1].min(b[1])]),
                key(cell, [a[0].max(b[0]), a[1].max(b[1])]),
            );
            for x in lo.0..=hi.0 {
                for y in lo.1..=hi.1 {
                    sides.entry((x, y)).or_default().push(i);
                }
            }
        }
        SideIndex {
            offset,
            cell,
            sides,
        }
    }

    /// The wall arc length beneath `p`, a point on the offset polygon: interpolated along the
    /// nearest side, in [0, L). The sides through the cells about p's are enough; a point off
    /// them all (none is) would be matched against every side.
    fn foot_of(&self, p: Point) -> f64 {
        let (x, y) = key(self.cell, p);
        let near = (x - 1..=x + 1)
            .flat_map(|a| (y - 1..=y + 1).map(move |b| (a, b)))
            .filter_map(|c| self.sides.get(&c))
            .flatten()
            .copied();
        let best = self.nearest(p, near);
        if best.0 <= self.cell {
            return best.1;
        }
        self.nearest(p, 0..self.offset.points.len()).1
    }

    /// (distance, foot) of the nearest of `sides` to `p`; ties to the lowest side index.
    fn nearest(&self, p: Point, sides: impl Iterator<Item = usize>) -> (f64, f64) {
        let offset = self.offset;
        let k = offset.points.len();
        let mut best = (f64::INFINITY, usize::MAX, 0.0);
        for i in sides {
            let (d, t) = point_segment(p, offset.points[i], offset.points[(i + 1) % k]);
            if d < best.0 || (d == best.0 && i < best.1) {
                let fa = offset.foot[i];
                // The last side runs back to the loop's start.
                let fb = offset.foot[(i + 1) % k] + if i + 1 == k { offset.length } else { 0.0 };
                best = (d, i, fa + t * (fb - fa));
            }
        }
        (best.0, best.2.rem_euclid(offset.length))
    }
}

fn key(cell: f64, p: Point) -> (i64, i64) {
    ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64)
}

/// Columns must meet the wall in the inner edge's order, or they would cross.
fn check_order(feet: &[f64], rows: &Rows, points: &[Point], top: &[u32]) -> Result<()> {
    let length = rows.offset.length;
    let total: f64 = (0..feet.len())
        .map(|j| (feet[(j + 1) % feet.len()] - feet[j]).rem_euclid(length))
        .sum();
    if top.len() < 3 || (total - length).abs() > 1e-6 * length {
        let p = top.first().map_or([0.0; 2], |&i| points[i as usize]);
        return Err(Error::mesh(format!(
            "the boundary layer on {}: its columns would cross (the inner edge does not follow the wall near ({}, {}))",
            rows.wall.name, p[0], p[1]
        )));
    }
    Ok(())
}

/// Forward distance from `a` to `b` along a loop of length `l`.
fn ahead(a: f64, b: f64, l: f64) -> f64 {
    (b - a).rem_euclid(l)
}

/// Every wall corner gets a column: the nearest one moves onto it if none is there. Next to a
/// fan's corner, a column much closer to it than to its other neighbour moves onto it too.
fn snap_to_corners(feet: &mut [f64], offset: &Offset) {
    let (m, l) = (feet.len(), offset.length);
    for &c in &offset.corners {
        if feet.contains(&c) {
            continue;
        }
        let nearest = (0..m)
            .min_by(|&a, &b| {
                let da = ahead(feet[a], c, l).min(ahead(c, feet[a], l));
                let db = ahead(feet[b], c, l).min(ahead(c, feet[b], l));
                da.total_cmp(&db)
            })
            .unwrap_or(0);
        feet[nearest] = c;
    }
    for &c in &offset.fans {
        for j in 0..m {
            let (prev, next) = (feet[(j + m - 1) % m], feet[(j + 1) % m]);
            let f = feet[j];
            if f == c {
                continue;
            }
            let after_fan = prev == c && ahead(c, f, l) < FAN_SNAP * ahead(f, next, l);
            let before_fan = next == c && ahead(f, c, l) < FAN_SNAP * ahead(prev, f, l);
            if after_fan || before_fan {
                feet[j] = c;
            }
        }
    }
}

/// A run of columns on one wall node has one wedge fewer than columns; its first-row wedges
/// pair into quads, so a run with an odd number of them takes in its nearer neighbour.
fn even_fans(feet: &mut [f64], l: f64) {
    let m = feet.len();
    let mut j = 0;
    while j < m {
        let f = feet[j];
        let mut end = j;
        while end + 1 < m && feet[end + 1] == f {
            end += 1;
        }
        let wedges = end - j;
        if wedges % 2 == 1 {
            let (before, after) = ((j + m - 1) % m, (end + 1) % m);
            let free = |i: usize, feet: &[f64]| {
                feet[i] != feet[(i + m - 1) % m] && feet[i] != feet[(i + 1) % m]
            };
            let gap_before = ahead(feet[before], f, l);
            let gap_after = ahead(f, feet[after], l);
            if free(after, feet) && (gap_after <= gap_before || !free(before, feet)) {
                feet[after] = f;
                end += 1;
            } else if free(before, feet) {
                feet[before] = f;
            }
        }
        j = end + 1;
    }
}

/// The first row of a fan: its wedges, triangles on the corner, taken two by two into quads,
/// the middle column's first node pushed out so that its quad has right angles at the two
/// outer ones (as far as the second row allows). An odd wedge left is a triangle.
fn fan_tips(mesh: &mut Mesh, columns: &[Vec<u32>], heights: &[f64]) {
    let m = columns.len();
    let n = heights.len() - 1;
    let mut j = 0;
    while j < m {
        let c = columns[j][0];
        let mut end = j;
        while end + 1 < m && columns[end + 1][0] == c {
            end += 1;
        }
        let mut k = j;
        while k + 2 <= end {
            let (a, b, d) = (columns[k][1], columns[k + 1][1], columns[k + 2][1]);
            mesh.quads.push([c, d, b, a]);
            if n >= 2 {
                let pc = mesh.points[c as usize];
                let (va, vd) = (
                    sub(mesh.points[a as usize], pc),
                    sub(mesh.points[d as usize], pc),
                );
                let half = 0.5 * cross(va, vd).atan2(dot(va, vd)).abs();
                let rho = (heights[1] / half.cos()).min(0.5 * (heights[1] + heights[2]));
                let vb = sub(mesh.points[b as usize], pc);
                mesh.points[b as usize] = add(pc, scale(vb, rho / norm(vb)));
            }
            k += 2;
        }
        if k < end {
            mesh.triangles.push([c, columns[k + 1][1], columns[k][1]]);
        }
        j = end + 1;
    }
}

/// The new elements (from these quad and triangle indices on) turned to run as the mesh's own
/// (counter-clockwise) if they do not.
fn orient(mesh: &mut Mesh, first_new: (usize, usize)) {
    let area: f64 = mesh.quads[first_new.0..]
        .iter()
        .map(|q| {
            let p = |i: usize| mesh.points[q[i] as usize];
            0.5 * (cross(p(0), p(1)) + cross(p(1), p(2)) + cross(p(2), p(3)) + cross(p(3), p(0)))
        })
        .sum();
    if area < 0.0 {
        for q in &mut mesh.quads[first_new.0..] {
            q.reverse();
        }
        for t in &mut mesh.triangles[first_new.1..] {
            t.reverse();
        }
    }
}
