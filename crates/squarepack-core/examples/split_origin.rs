//! Which elements of the quad-dominant mesh carry the all-quad mesh's alignment error (issue
//! 17). Two Markdown tables.
//!
//! First, per distance band of the quality report, the edges of the all-quad mesh by where they
//! were born: only in quads split from a quad (`Q`), only in quads split from a triangle (`T`),
//! or between the two (`Q+T`, the triangle's half-sides it shares with a quad). Per band and
//! class: edges, mean alignment angle, share of the band's summed angle, edges above 8° (and
//! their share of the band's). The `all` rows are checked against the report (`report`).
//!
//! Second, per case, the triangles the merge left: count and share of the quad-dominant
//! elements; how many have a side along a curve (both ends on a boundary or, in a case of
//! several regions, on any named curve) and how many share a side with another triangle (a
//! pair the merge refused or could not make across a curve); their centroids by band; the
//! edges along a curve in each band (fixed by the curve, whatever the cross); and, for a case
//! of several regions, the bands of the regions' own reports, where the distance is to the
//! region's boundary, its interfaces included.
//!
//! `cargo run --release -q --example split_origin -- [--greedy|--matching] [--unsmoothed] CASE.json ...`
//!
//! The angles are measured here as the report measures them: in the local frame, a case of
//! several regions against each region's own fields (rebuilt as the pipeline builds them). An
//! edge along an interface is given the first region containing its midpoint, as the report
//! does; rounding (the mesh comes back in the caller's coordinates) can give it the other one,
//! so on laminate_3ply the `all` row's ≥3·d mean is 6.54° against the report's 6.74°.
use std::collections::HashMap;

use squarepack_core::{
    generate_unchecked, Case, CrossField, Fields, MergeMode, MeshKind, MeshResult, Params, Point,
    Regions, Silent, SizeField,
};

const BAD_DEG: f64 = 8.0;
const BANDS: [&str; 3] = ["[0,1)·d", "[1,3)·d", "≥3·d"];

fn deviation_deg(edge_angle: f64, cross: f64) -> f64 {
    let q = std::f64::consts::FRAC_PI_2;
    let d = (edge_angle - cross).rem_euclid(q);
    d.min(q - d).to_degrees()
}

/// Each region's fields, as `face_fields` in pipeline/regions.rs builds them.
fn region_fields(case: &Case) -> Option<(Regions, Vec<Fields>)> {
    let spec = case.regions.as_ref()?;
    let regions = Regions::build(spec, &case.domain).unwrap();
    let factor = MeshKind::AllQuad.spacing_factor();
    let sizes: Vec<SizeField> = spec
        .regions
        .iter()
        .zip(&regions.faces)
        .map(|(rs, f)| {
            let s = rs.size.as_ref().unwrap_or(&case.size);
            SizeField::build_in_frame(&f.domain, s, factor).unwrap()
        })
        .collect();
    let d_min = sizes
        .iter()
        .map(SizeField::min)
        .fold(f64::INFINITY, f64::min);
    let fields = spec
        .regions
        .iter()
        .zip(&regions.faces)
        .zip(sizes)
        .map(|((rs, f), size)| {
            let d = rs.direction.as_ref().unwrap_or(&case.direction);
            Fields {
                size,
                direction: CrossField::build_in_frame(&f.domain, d, d_min).unwrap(),
                metric: None,
            }
        })
        .collect();
    Some((regions, fields))
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

fn mean(c: (usize, f64)) -> f64 {
    if c.0 > 0 {
        c.1 / c.0 as f64
    } else {
        f64::NAN
    }
}

/// The second table's row of one case.
fn triangle_row(r: &MeshResult, band_of: &dyn Fn(Point) -> usize, along: &[(usize, f64); 3]) {
    let qd = &r.quad_dominant;
    let (nq, nt) = (qd.quads.len(), qd.triangles.len());
    let mut uses: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    let elements = qd
        .quads
        .iter()
        .map(|q| q.as_slice())
        .chain(qd.triangles.iter().map(|t| t.as_slice()));
    for (e, el) in elements.enumerate() {
        for j in 0..el.len() {
            uses.entry(key(el[j], el[(j + 1) % el.len()]))
                .or_default()
                .push(e);
        }
    }
    let on_curve = |v: u32| r.mesh.boundary[v as usize].is_some();
    let frame = r.domain.frame;
    let (mut curve, mut beside, mut bands) = (0, 0, [0usize; 3]);
    for (i, t) in qd.triangles.iter().enumerate() {
        let sides = (0..3).map(|j| (t[j], t[(j + 1) % 3]));
        curve += usize::from(sides.clone().any(|(a, b)| on_curve(a) && on_curve(b)));
        beside += usize::from(
            sides
                .into_iter()
                .any(|(a, b)| uses[&key(a, b)].iter().any(|&o| o >= nq && o != nq + i)),
        );
        let c = t.iter().fold([0.0, 0.0], |s, &v| {
            let p = frame.to_local(r.mesh.points[v as usize]);
            [s[0] + p[0] / 3.0, s[1] + p[1] / 3.0]
        });
        bands[band_of(c)] += 1;
    }
    let along: Vec<String> = along
        .iter()
        .map(|&c| format!("{} at {:.2}°", c.0, mean(c)))
        .collect();
    let regions = r.regions.as_ref().map_or("-".to_string(), |reg| {
        (0..3)
            .map(|k| {
                let (n, sum) = reg.reports.iter().fold((0, 0.0), |(n, s), rep| {
                    let b = &rep.alignment_bands[k];
                    (n + b.edges, s + b.mean_deg.unwrap_or(0.0) * b.edges as f64)
                });
                format!("{:.2}", sum / n.max(1) as f64)
            })
            .collect::<Vec<_>>()
            .join(" / ")
    });
    println!(
        "| {} | {nq} | {nt} | {:.1}% | {curve} | {beside} | {} | {} | {regions} |",
        r.case.name,
        100.0 * nt as f64 / (nq + nt) as f64,
        bands.map(|n| n.to_string()).join(" / "),
        along.join(" / "),
    );
}

fn main() {
    let mut params = Params {
        mesh: Some(MeshKind::AllQuad),
        ..Params::default()
    };
    let mut paths = Vec::new();
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--greedy" => params.merge = MergeMode::Greedy,
            "--matching" => params.merge = MergeMode::Matching,
            "--unsmoothed" => {
                params.smoothing_iterations = 0;
                params.cross_sweeps = 0;
                params.shape_sweeps = 0;
            }
            _ => paths.push(a),
        }
    }
    let mut results = Vec::new();
    println!("| case | band | class | edges | mean ° | share of Σ angle | edges > 8° | share of > 8° | report mean ° |");
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|");
    for path in paths {
        let case = Case::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let r = generate_unchecked(&case, &params, None, &Silent)
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        let (nq, nt) = (r.quad_dominant.quads.len(), r.quad_dominant.triangles.len());
        assert_eq!(
            r.mesh.quads.len(),
            4 * nq + 3 * nt,
            "{path}: the all-quad mesh is not the split alone (layers?)"
        );
        // The split keeps the element order: each quad's 4 sub-quads, then each triangle's 3.
        // Bit 1: in a quad split from a quad; bit 2: from a triangle.
        let mut edges: HashMap<(u32, u32), u8> = HashMap::new();
        for (i, q) in r.mesh.quads.iter().enumerate() {
            let born = if i < 4 * nq { 1 } else { 2 };
            for j in 0..4 {
                *edges.entry(key(q[j], q[(j + 1) % 4])).or_default() |= born;
            }
        }
        let frame = r.domain.frame;
        let faces = region_fields(&case);
        let fields_at = |p: Point| -> &Fields {
            let Some((regions, fields)) = faces.as_ref() else {
                return &r.fields;
            };
            let f = regions
                .faces
                .iter()
                .position(|f| f.domain.contains(p))
                .unwrap_or_else(|| {
                    let d = |f: usize| regions.faces[f].domain.distance_to_boundary(p);
                    (0..regions.faces.len())
                        .min_by(|&a, &b| d(a).total_cmp(&d(b)))
                        .unwrap()
                });
            &fields[f]
        };
        let band_of = |p: Point| {
            let x = r.domain.distance_to_boundary(p).abs() / fields_at(p).size_at(p);
            if x.is_nan() || x < 1.0 {
                0
            } else if x < 3.0 {
                1
            } else {
                2
            }
        };
        let local: Vec<Point> = r.mesh.points.iter().map(|&p| frame.to_local(p)).collect();
        // [band][class] = (edges, Σ angle, edges > 8°); class 0 = Q, 1 = T, 2 = Q+T.
        let mut acc = [[(0usize, 0.0f64, 0usize); 3]; 3];
        let mut along = [(0usize, 0.0f64); 3];
        let mut sorted: Vec<_> = edges.into_iter().collect();
        sorted.sort_unstable();
        for ((a, b), born) in sorted {
            let (p, q) = (local[a as usize], local[b as usize]);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            let band = band_of(mid);
            let dev = deviation_deg(
                (q[1] - p[1]).atan2(q[0] - p[0]),
                fields_at(mid).angle_at(mid),
            );
            if r.mesh.boundary[a as usize].is_some() && r.mesh.boundary[b as usize].is_some() {
                along[band].0 += 1;
                along[band].1 += dev;
            }
            let c = &mut acc[band][usize::from(born) - 1];
            c.0 += 1;
            c.1 += dev;
            c.2 += usize::from(dev > BAD_DEG);
        }
        for (band, label) in BANDS.iter().enumerate() {
            let total = acc[band]
                .iter()
                .fold((0, 0.0, 0), |s, c| (s.0 + c.0, s.1 + c.1, s.2 + c.2));
            let rows = [
                ("Q", acc[band][0]),
                ("T", acc[band][1]),
                ("Q+T", acc[band][2]),
                ("all", total),
            ];
            for (class, c) in rows {
                let report = match (class, r.report.alignment_bands[band].mean_deg) {
                    ("all", Some(m)) => format!("{m:.2}"),
                    _ => String::new(),
                };
                println!(
                    "| {} | {label} | {class} | {} | {:.2} | {:.1}% | {} | {:.1}% | {report} |",
                    case.name,
                    c.0,
                    mean((c.0, c.1)),
                    100.0 * c.1 / total.1.max(1e-300),
                    c.2,
                    100.0 * c.2 as f64 / total.2.max(1) as f64,
                );
            }
        }
        results.push((r, along));
    }
    println!();
    println!("| case | QD quads | QD triangles | triangle share | triangles with a side along a curve | triangles beside a triangle | triangle centroids per band | edges along a curve per band (mean °) | per-region report bands, mean ° |");
    println!("|---|---:|---:|---:|---:|---:|---|---|---|");
    for (r, along) in &results {
        let faces = region_fields(&r.case);
        let band_of = |p: Point| {
            let size = match &faces {
                Some((regions, fields)) => {
                    let f = regions
                        .faces
                        .iter()
                        .position(|f| f.domain.contains(p))
                        .unwrap_or(0);
                    fields[f].size_at(p)
                }
                None => r.fields.size_at(p),
            };
            let x = r.domain.distance_to_boundary(p).abs() / size;
            usize::from(x >= 1.0) + usize::from(x >= 3.0)
        };
        triangle_row(r, &band_of, along);
    }
}
