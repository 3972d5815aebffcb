//! Exports. Every file is written atomically (temp file + rename):
//! - [`atomic`]: the temp-file-and-rename writer everything uses;
//! - [`npy`]: NumPy `.npy` fields with a JSON sidecar;
//! - [`slice_png`]: a colour-mapped PNG of a grid slice;
//! - [`vdb`]: OpenVDB float grids (fire temperature and smoke).

pub mod atomic;
pub mod npy;
pub mod slice_png;
pub mod vdb;

pub use atomic::{write_atomic, write_atomic_with, WriteError};
