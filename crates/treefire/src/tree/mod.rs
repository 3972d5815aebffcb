//! Tree input ([P17 §4]): the skeletal graph, importers for real tree data, and
//! a procedural generator.
//!
//! - `graph`: [`TreeGraph`], always valid once built.
//! - [`import`]: treefire JSON, OBJ polylines, TreeQSM `cyl_data_*.txt`, OpenAlea MTG;
//!   [`load`] picks the format by extension, then by content.
//! - [`generate`]: deterministic presets `fir`, `deciduous`, `bush`, `stick`.

pub mod generate;
pub(crate) mod graph;
pub mod import;

pub use graph::{BuiltTree, GraphError, Leaf, RawTree, TreeGraph, TreeNode};
pub use graph::{MAX_COORDINATE, MAX_RADIUS};
pub use import::json::to_json_string;
pub use import::{load, load_as, load_with, ImportError, LoadOptions, LoadedTree, TreeFormat, Units};
