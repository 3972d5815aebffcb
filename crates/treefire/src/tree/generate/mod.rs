//! Procedural trees, deterministic by seed: the presets `fir` ([P17 Fig. 10]),
//! `deciduous`, `bush` (Fig. 11) and `stick` (Fig. 12).
//!
//! Pipeline of [`generate`]:
//! 1. grow a branch skeleton (polylines) for the preset: `fir` (whorled,
//!    monopodial), `growth` (stochastic sympodial rule, deciduous and bush,
//!    with main branches kept apart by `clearance`);
//!    the lateral spacing is tuned by bisection so that the skeleton has about
//!    one branch per [`NODES_PER_BRANCH`] requested particles, then the
//!    shortest twigs are pruned if needed;
//! 2. scale it to the requested height (it is grown at the preset's default
//!    height, so the habit does not change with size);
//! 3. sample it into exactly `particles` nodes (`resample`);
//! 4. radii by the pipe model (`pipe_model`);
//! 5. leaves on the terminal twigs (`leaves`);
//! 6. validate through [`TreeGraph::from_parents`].
//!
//! The same [`GeneratorSpec`] always gives the bit-identical tree on the same
//! platform: the random numbers are our own SplitMix64 (`rng`); the floating
//! point uses the platform's `sin`, `cos` and `powf`.

use serde::{Deserialize, Serialize};

use super::graph::{GraphError, RawTree, TreeGraph, TreeNode};

pub(crate) mod clearance;
pub(crate) mod fir;
pub(crate) mod growth;
pub(crate) mod leaves;
pub(crate) mod pipe_model;
pub(crate) mod presets;
pub(crate) mod resample;
pub(crate) mod rng;
pub(crate) mod skeleton;
pub(crate) mod stick;

pub use pipe_model::PIPE_EXPONENT;
pub use presets::{ParsePresetError, Preset, PresetDefaults};
pub use stick::StickSpec;

/// Fewest and most particles a spec may ask for.
pub const PARTICLE_RANGE: (usize, usize) = (5, 200_000);
/// Most leaves a spec may ask for.
pub const MAX_LEAVES: usize = 2_000_000;
/// Allowed tree height, metres.
pub const HEIGHT_RANGE: (f32, f32) = (0.1, 100.0);
/// Target mean number of nodes per skeleton branch: ~4 keeps twigs of one or
/// two segments and main axes finely sampled.
pub const NODES_PER_BRANCH: usize = 4;

/// What to generate. Every `None` takes the preset's default
/// ([`Preset::defaults`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeneratorSpec {
    /// Kind of plant (default `fir`).
    pub preset: Preset,
    /// Random seed (default 0); the same seed gives the same tree.
    pub seed: u64,
    /// Node (particle) count, in [5, 200 000]; the result has exactly this many
    /// nodes. Default: [P17 Table 1] for the preset (fir 900, deciduous 8700,
    /// bush 1300, stick 5).
    pub particles: Option<usize>,
    /// Leaf count, exactly; 0 = none. Default: the preset's [P17 Table 1] ratio
    /// times the particle count (fir 4.44, deciduous 1.26, bush 1.54 per
    /// particle; the stick has none and accepts only 0).
    pub leaves: Option<usize>,
    /// Height of the tree, metres, in [0.1, 100] (default fir and deciduous
    /// 4.5 m, bush 1.5 m). Ignored by the stick, whose size is `stick`.
    pub height: Option<f32>,
    /// Geometry of the `stick` preset.
    pub stick: StickSpec,
}

impl Default for GeneratorSpec {
    fn default() -> Self {
        GeneratorSpec {
            preset: Preset::Fir,
            seed: 0,
            particles: None,
            leaves: None,
            height: None,
            stick: StickSpec::default(),
        }
    }
}

impl GeneratorSpec {
    /// The default spec of `preset` with `seed`.
    pub fn new(preset: Preset, seed: u64) -> Self {
        GeneratorSpec { preset, seed, ..Default::default() }
    }

    /// The particle count that will be generated.
    pub fn particle_count(&self) -> usize {
        self.particles.unwrap_or(self.preset.defaults().particles)
    }

    /// The leaf count that will be generated.
    pub fn leaf_count(&self) -> usize {
        let d = self.preset.defaults();
        self.leaves.unwrap_or_else(|| (d.leaves_per_particle * self.particle_count() as f32).round() as usize)
    }

    /// The height that will be generated, metres (the stick's is its vertical extent).
    pub fn tree_height(&self) -> f32 {
        match self.preset {
            Preset::Stick => self.stick.length * self.stick.tilt_deg.to_radians().cos(),
            p => self.height.unwrap_or(p.defaults().height),
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), GenerateError> {
        let bad = |field: &'static str, value: String, reason: &str| {
            Err(GenerateError::InvalidField { field, value, reason: reason.to_string() })
        };
        let n = self.particle_count();
        if !(PARTICLE_RANGE.0..=PARTICLE_RANGE.1).contains(&n) {
            return bad("particles", n.to_string(), "must be in [5, 200000]");
        }
        let leaves = self.leaf_count();
        if leaves > MAX_LEAVES {
            return bad("leaves", leaves.to_string(), "must be at most 2000000");
        }
        if self.preset == Preset::Stick && leaves > 0 {
            return bad("leaves", leaves.to_string(), "the stick preset has no leaves (use 0)");
        }
        if let Some(h) = self.height {
            if !(h.is_finite() && (HEIGHT_RANGE.0..=HEIGHT_RANGE.1).contains(&h)) {
                return bad("height", h.to_string(), "must be a number of metres in [0.1, 100]");
            }
        }
        let s = &self.stick;
        if !(s.length.is_finite() && s.length > 0.0 && s.length <= 100.0) {
            return bad("stick.length", s.length.to_string(), "must be a number of metres in (0, 100]");
        }
        if !(s.radius.is_finite() && s.radius > 0.0 && s.radius <= 1.0 && s.radius < s.length) {
            return bad(
                "stick.radius",
                s.radius.to_string(),
                "must be a number of metres in (0, 1] and below the length",
            );
        }
        if !(s.tilt_deg.is_finite() && (0.0..=90.0).contains(&s.tilt_deg)) {
            return bad("stick.tilt_deg", s.tilt_deg.to_string(), "must be a number of degrees in [0, 90]");
        }
        Ok(())
    }
}

/// Why [`generate`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenerateError {
    /// A field of the spec is out of range or not a number.
    #[error("generator spec: {field} = {value}: {reason}")]
    InvalidField {
        /// Field name, e.g. `particles` or `stick.radius`.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        reason: String,
    },
    /// The generated graph failed validation (a generator bug; please report).
    #[error("generated tree is invalid: {0}")]
    Graph(#[from] GraphError),
}

/// Generates the tree described by `spec`: +Y up, metres, root at the origin,
/// exactly `spec.particle_count()` nodes and `spec.leaf_count()` leaves.
pub fn generate(spec: &GeneratorSpec) -> Result<TreeGraph, GenerateError> {
    spec.validate()?;
    let particles = spec.particle_count();
    let raw = match spec.preset {
        Preset::Stick => stick::stick(&spec.stick, particles),
        preset => grow_tree(spec, preset, particles),
    };
    Ok(TreeGraph::from_parents(raw)?.graph)
}

/// Steps 1–5 of the pipeline for the branching presets.
fn grow_tree(spec: &GeneratorSpec, preset: Preset, particles: usize) -> RawTree {
    let d = preset.defaults();
    let height = spec.tree_height();
    let key = rng::child_key(spec.seed, preset as u64);
    let budget = ((particles - 1) / NODES_PER_BRANCH).max(1);
    // Grown at the preset's reference height, then scaled: the habit (droop,
    // crown shape) is the same at every height.
    let mut sk = tune_skeleton(preset, key, d.height, budget);
    sk.prune_to(budget);
    let h = sk.height();
    if h > 0.0 {
        sk.scale(height / h);
    }
    let nodes = resample::sample(&sk, particles);
    let radii =
        pipe_model::pipe_radii(&nodes.positions, &nodes.parents, d.base_radius_per_height * height, d.tip_radius);
    let terminal = sk.terminal_flags();
    let kind = if preset == Preset::Fir { leaves::LeafKind::Needles } else { leaves::LeafKind::Broadleaf };
    let mut lr = rng::Rng::derive(key, 0x1EAF);
    let leaves = leaves::place_leaves(&nodes, &terminal, spec.leaf_count(), d.leaf_area, d.leaf_zone, kind, &mut lr);
    let tree_nodes =
        nodes.positions.iter().zip(&radii).map(|(&position, &radius)| TreeNode { position, radius }).collect();
    RawTree { nodes: tree_nodes, parents: nodes.parents, leaves }
}

/// The skeleton with the smallest lateral spacing that keeps at most `budget`
/// branches (bisection on log spacing between H/500 and 2H).
fn tune_skeleton(preset: Preset, key: u64, height: f32, budget: usize) -> skeleton::Skeleton {
    let cap = 2 * budget + 64;
    let build = |spacing: f32, cap: usize| match preset {
        Preset::Fir => fir::fir(key, height, spacing, cap),
        Preset::Deciduous => presets::deciduous(key, height, spacing, cap),
        _ => presets::bush(key, height, spacing, cap),
    };
    let (mut lo, mut hi) = (height / 500.0, 2.0 * height);
    // Uncapped, so it cannot fail; an empty skeleton would fail validation later.
    let mut best = build(hi, usize::MAX).unwrap_or_default();
    if best.branches.len() > budget {
        return best;
    }
    for _ in 0..18 {
        let mid = (lo * hi).sqrt();
        match build(mid, cap) {
            Ok(s) if s.branches.len() <= budget => {
                hi = mid;
                best = s;
            }
            _ => lo = mid,
        }
    }
    best
}
