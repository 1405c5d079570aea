//! Every option of the pipeline, in one struct passed down it (no global option state).

use serde::{Deserialize, Serialize};

/// Which mesh the pipeline hands back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MeshKind {
    /// Step 7: every quad split into 4, every triangle into 3. Cells are packed at 2·d.
    #[default]
    AllQuad,
    /// Step 6: merged triangle pairs plus the triangles that found no partner. Cells at d.
    QuadDominant,
}

impl MeshKind {
    /// The kind named `all-quad` or `quad-dominant`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "all-quad" => Some(MeshKind::AllQuad),
            "quad-dominant" => Some(MeshKind::QuadDominant),
            _ => None,
        }
    }
    /// The kind's name in cases and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MeshKind::AllQuad => "all-quad",
            MeshKind::QuadDominant => "quad-dominant",
        }
    }
    /// Packing spacing over target edge length: the all-quad split halves every edge.
    pub fn spacing_factor(self) -> f64 {
        match self {
            MeshKind::AllQuad => 2.0,
            MeshKind::QuadDominant => 1.0,
        }
    }
}

/// How triangle pairs are chosen in step 6.
///
/// For all-quad output matching leaves fewer triangles to split and a lower ε_t, but the quads
/// it adds are the misaligned ones, so alignment away from the boundary and ε_g get worse. For
/// quad-dominant output, where the triangles stay in the mesh, matching cuts their share by a
/// third to a half. Hence [`MergeMode::Auto`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MergeMode {
    /// Matching for quad-dominant output, greedy for all-quad output (see above).
    #[default]
    Auto,
    /// The paper's priority queue, best Λ first.
    Greedy,
    /// Greedy, then augmenting paths that raise the number of quads (ties broken by Λ).
    Matching,
}

impl MergeMode {
    /// The mode to run for an output kind.
    pub fn resolve(self, kind: MeshKind) -> MergeMode {
        match (self, kind) {
            (MergeMode::Auto, MeshKind::QuadDominant) => MergeMode::Matching,
            (MergeMode::Auto, MeshKind::AllQuad) => MergeMode::Greedy,
            (mode, _) => mode,
        }
    }
}

/// The integrator for eq. (4).
///
/// The second-order one is the default: over the benchmark cases it converges in about two
/// thirds of the iterations of the first-order one (`examples/pack_case.rs` compares them), at
/// the same packing quality.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// x' = F (paper footnote 1): only the equilibrium matters.
    FirstOrder,
    /// m x'' + c x' = F, semi-implicit Euler.
    #[default]
    SecondOrder,
}

/// Where the face cells start (paper §4.3 uses a quadtree).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Seeding {
    /// A lattice grown from the point deepest inside the domain along the cross field, one
    /// side-by-side position at a time; the quadtree fills what it cannot reach.
    #[default]
    Lattice,
    /// The paper's quadtree sized by d, with the fractional counts carried between leaves.
    Quadtree,
}

/// Which reading of eq. (3) drives the cells (method README, "which reading packs squares").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ForceKind {
    /// The bubble force of the L^p distance in the pair's cross frame.
    #[default]
    LpNorm,
    /// The central potential plus four corner sub-potentials.
    Corners,
}

/// Options of the square-cell packing (steps 1–4).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PackingParams {
    /// How the dynamics step positions in time.
    pub integrator: Integrator,
    /// How the initial face cells are placed.
    pub seeding: Seeding,
    /// Which reading of the paper's eq. 3 the bubble force uses.
    pub force: ForceKind,
    /// Most iterations of the face dynamics; reaching it is reported, not an error.
    pub max_iterations: usize,
    /// Stop when the mean cell movement of one step falls below this fraction of the spacing.
    pub tolerance: f64,
    /// Exponent p of the L^p distance in the cross frame (method README: p = 8).
    pub norm_exponent: f64,
}

impl Default for PackingParams {
    fn default() -> Self {
        PackingParams {
            integrator: Integrator::SecondOrder,
            seeding: Seeding::Lattice,
            force: ForceKind::LpNorm,
            max_iterations: 600,
            tolerance: 2e-4,
            norm_exponent: 8.0,
        }
    }
}

/// Smoothing sweeps after the split, by default.
pub const DEFAULT_SMOOTHING: usize = 10;

/// Shape-optimisation sweeps after the smoothing, by default.
pub const DEFAULT_SHAPE_SWEEPS: usize = 4;

/// Options of the whole pipeline.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Overrides the case's `"mesh"` when `Some`.
    pub mesh: Option<MeshKind>,
    /// Seed of every random choice (initial jitter); same seed, same mesh.
    pub seed: u64,
    /// Refuse a case whose estimated element count passes this, before any heavy work.
    pub max_elements: f64,
    /// Options of the packing.
    pub packing: PackingParams,
    /// How triangle pairs are merged into quads.
    pub merge: MergeMode,
    /// Laplacian smoothing sweeps of interior nodes after the split (0 = the paper's raw mesh).
    /// The default of 10 sweeps lifts the smallest scaled Jacobian of every benchmark case well
    /// above 0.5 and lowers ε_g by about a quarter, at no cost in alignment.
    pub smoothing_iterations: usize,
    /// Sweeps of the local shape optimisation after the smoothing (0 = none): only the free
    /// nodes of elements whose scaled Jacobian is below `SHAPE_FLOOR` (0.5) move, each to raise
    /// the worst scaled Jacobian around it, so the rest of the mesh is untouched. It runs only
    /// with the smoothing: `smoothing_iterations` 0 still gives the raw mesh.
    pub shape_sweeps: usize,
    /// Sweeps of the smoothing along the direction cross after the Laplacian one and before
    /// the shape optimisation (0 = none; `smooth::CROSS_SWEEPS` by default): each free node is
    /// pulled toward where its neighbours predict it along the cross, never lowering the worst
    /// corner sine around it. Like the shape optimisation it runs only with the smoothing.
    pub cross_sweeps: usize,
    /// Element order of the output: 1 (linear quads and triangles) or 2 (quad9, or quad8 with
    /// `serendipity`, and tri6; mid-edge nodes on the curves).
    pub order: u32,
    /// At order 2, 8-node serendipity quads instead of 9-node Lagrange ones.
    pub serendipity: bool,
}

impl Params {
    /// Refuse options that are out of range, before any work.
    pub fn validate(&self) -> crate::error::Result<()> {
        if !(1..=2).contains(&self.order) {
            return Err(crate::error::Error::input(format!(
                "order must be 1 or 2, got {}",
                self.order
            )));
        }
        if self.serendipity && self.order != 2 {
            return Err(crate::error::Error::input(
                "serendipity elements are second-order: give order 2 with it",
            ));
        }
        Ok(())
    }
}

impl Default for Params {
    fn default() -> Self {
        Params {
            mesh: None,
            seed: 0,
            max_elements: 20e6,
            packing: PackingParams::default(),
            merge: MergeMode::default(),
            smoothing_iterations: DEFAULT_SMOOTHING,
            shape_sweeps: DEFAULT_SHAPE_SWEEPS,
            cross_sweeps: crate::smooth::CROSS_SWEEPS,
            order: 1,
            serendipity: false,
        }
    }
}
