//! The nodes the triangulation can keep: a face node outside the polygon of the boundary
//! chords would fall outside the constrained triangulation, so the packing drops it.

use super::Packing;
use crate::geometry::Domain;
use crate::mesh::Point;

/// A face node can end outside the polygon of boundary chords where the boundary bulges
/// (between a chord and its arc); the triangulation could not keep it, so it goes.
///
/// Only a node near the boundary can be there: the region between a chord and its arc lies in
/// the convex hull of the arc, within half the arc's length of the arc's midpoint. So only
/// nodes the box tree puts within half the longest boundary gap get the polygon test, which
/// costs a pass over every chord: testing every node would grow as nodes × chords. A node farther out is
/// inside the polygon exactly when it is inside the domain, which the packing keeps every face
/// cell (the dynamics put a cell that leaves it back inside).
pub(super) fn drop_nodes_outside_chords(packing: &mut Packing, domain: &Domain) {
    let reach = 0.5
        * packing
            .loops
            .iter()
            .zip(&domain.loops)
            .flat_map(|(ids, lp)| {
                let pos = |k: usize| packing.boundary[ids[k] as usize].map_or(0.0, |b| b.s);
                (0..ids.len()).map(move |k| {
                    let next = if k + 1 == ids.len() { 0 } else { k + 1 };
                    (pos(next) - pos(k)).rem_euclid(lp.length())
                })
            })
            .fold(0.0, f64::max);
    let polygons: Vec<Vec<Point>> = packing
        .loops
        .iter()
        .map(|ids| ids.iter().map(|&i| packing.points[i as usize]).collect())
        .collect();
    let inside = |p: Point| {
        // Even-odd over all loops: inside the outer polygon and outside every hole polygon.
        let mut crossings = 0;
        for poly in &polygons {
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                if (a[1] > p[1]) != (b[1] > p[1])
                    && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
                {
                    crossings += 1;
                }
            }
        }
        crossings % 2 == 1
    };
    let keep: Vec<bool> = (0..packing.points.len())
        .map(|i| {
            let p = packing.points[i];
            packing.boundary[i].is_some() || !domain.maybe_within(p, reach) || inside(p)
        })
        .collect();
    if keep.iter().all(|&k| k) {
        return;
    }
    let mut new_index = vec![u32::MAX; keep.len()];
    let mut next = 0u32;
    for (i, &k) in keep.iter().enumerate() {
        if k {
            new_index[i] = next;
            next += 1;
        }
    }
    fn filter<T>(v: &mut Vec<T>, keep: &[bool]) {
        let mut k = 0;
        v.retain(|_| {
            k += 1;
            keep[k - 1]
        });
    }
    filter(&mut packing.points, &keep);
    filter(&mut packing.boundary, &keep);
    filter(&mut packing.side, &keep);
    filter(&mut packing.angle, &keep);
    for lp in &mut packing.loops {
        for id in lp.iter_mut() {
            *id = new_index[*id as usize];
        }
    }
}
