//! Fire: the 3D grid fluid of [P17] §5 (Eq. 2–3), after Fedkiw et al. 2001.
//!
//! One [`FluidSolver::step`]:
//! 1. emitters (fire jets, wind, held heat) — `emitter`;
//! 2. advect velocity (MacCormack + Selle 2008 limiter, RK2) — `advect`;
//! 3. forces: buoyancy, vorticity confinement, damping — `forces`;
//! 4. project: divergence → solve (Jacobi / multigrid / MG-PCG) → subtract gradient — `projection`;
//! 5. advect T and S (one fused pass) — `advect`;
//! 6. diffuse (molecular + sub-grid eddy, `turbulence`), cool and add the splatted sources s_T, s_S —
//!    `temperature`, `splat`.
//!
//! Layers (each module imports only from the layers below it): `grid`,
//! `simd` → `sample`, `stencil`, `tiles`, `velocity` → `trace`, `jacobi`,
//! `multigrid`, `temperature`, `emitter` → `kernels`, `projection`,
//! `turbulence` → `advect`, `forces` → `solver` → `splat`, `fields`. SIMD
//! code follows one convention (`simd` module doc): `x.rs` holds the scalar
//! reference and the dispatch, `x/avx2.rs` the intrinsics.

pub mod advect;
pub mod emitter;
pub mod fields;
pub mod forces;
pub mod grid;
pub mod jacobi;
mod kernels;
pub mod multigrid;
pub mod projection;
pub mod sample;
pub mod simd;
pub mod solver;
pub mod splat;
pub mod stencil;
pub mod temperature;
pub mod tiles;
pub mod trace;
pub mod turbulence;
pub mod velocity;

pub use emitter::{Emitter, FireEmitter, HeatCurve, HeatEmitter, WindEmitter};
pub use grid::{Dims, FluidDomain};
pub use solver::{FluidSolver, StageTimings};
pub use splat::{AIR_CP, AIR_DENSITY};
