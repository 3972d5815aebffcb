//! Cosserat rods on a tree ([P17 §4], §6.3.2, \[KS16\]).
//!
//! - `frame`: material frames, [P17 Eq. 1] and the discrete Darboux vector.
//! - `rest_state`: particles, elements and bend–twist pairs at rest.
//! - `stiffness`: E·A, G·A, E·I, G·J of a round element → XPBD compliances.
//! - `stretch_shear`, `bend_twist`: the two \[KS16\] constraints (XPBD).
//! - `solver`: [`RodState`] and the substep loop.
//! - `collision`, `grab`: ground, branch contacts, the user's pull.
//! - `breaking`: strain per particle and [P17 Eq. 15].

pub(crate) mod bend_twist;
pub(crate) mod block6;
pub(crate) mod breaking;
pub(crate) mod collision;
pub(crate) mod direct;
pub(crate) mod frame;
pub(crate) mod grab;
pub(crate) mod rest_state;
pub(crate) mod solver;
pub(crate) mod stiffness;
pub(crate) mod stretch_shear;

pub use frame::{d3, director};
pub use rest_state::{RodRestState, NO_ELEMENT};
pub use solver::RodState;
pub use solver::REFACTOR_ANGLE;
pub use stiffness::{area, second_moment};
