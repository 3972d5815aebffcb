//! Combustion on the branch surface and on leaves ([P17 §6], Eq. 4–13).
//!
//! - `pyrolysis`: front height, char, insulation, reaction and mass-loss rate (Eq. 4–8);
//! - `moisture`: heat-transfer coefficient and evaporation (Eq. 9–10);
//! - `sources`: smoke and heat given to the air (Eq. 11, 13);
//! - `heat_transfer`: surface temperature (Eq. 12);
//! - `element`: one element's frame, shared by bark and leaves;
//! - `blow_off`: a fast air stream strips the sub-grid flame off the wood;
//! - `flame_contact`: flame sheets climbing the bark (sub-grid flame spread);
//! - `radiation`: flames heating nearby fuel by radiation (point sources, off by default);
//! - `surface`: the SoA state of a tree's surface elements and the per-frame kernel;
//! - `leaves`: the same for leaves (no char insulation, no diffusion).

pub(crate) mod blow_off;
pub(crate) mod element;
pub(crate) mod flame_contact;
pub(crate) mod heat_transfer;
pub(crate) mod leaves;
pub(crate) mod moisture;
pub(crate) mod pyrolysis;
pub(crate) mod radiation;
pub(crate) mod sources;
pub(crate) mod surface;

pub use leaves::LeafState;
pub use surface::{SurfaceSources, SurfaceState};
