//! treefire: interactive wood combustion for botanical tree models.
//!
//! Implements Pirk et al. 2017, "Interactive Wood Combustion for Botanical Tree
//! Models" ([P17]), with rods after Kugelstadt & Schömer 2016 ([KS16]).
//! One frame, `World::step(dt)`:
//! 1. user input and emitters (ignite, wind, drag targets);
//! 2. combustion: sample air temperature at every surface element and leaf,
//!    update T_s, W, M, H, H_c, A ([P17] Eq. 4–12), collect s_T, s_S (Eq. 11, 13);
//! 3. fluid: splat sources, advect, forces, project, advect T and S, diffuse, cool;
//! 4. rods: stiffness and mass from the burnt state, forces, solve, break (Eq. 15);
//! 5. mesh: skin to the rods, char deformation (Eq. 14), leaf positions.
//!
//! Crate layout: [`params`] (every parameter), [`tree`] (graph, importers,
//! generator), [`rod`], [`mesh`], [`fluid`], [`combustion`], [`coupling`], [`export`],
//! [`interact`] (the viewer's ignite, drag and wind tools, without a window).

pub mod checkpoint;
pub mod combustion;
pub mod coupling;
pub mod export;
pub mod fluid;
pub mod health;
pub mod interact;
pub mod mesh;
pub mod metrics;
pub mod model;
pub mod params;
pub mod rod;
pub mod run;
pub mod scene;
pub mod scene_checks;
pub mod scene_override;
pub mod table1;
pub mod tree;
pub mod validation;
pub mod world;
pub mod world_builder;

pub use glam;
