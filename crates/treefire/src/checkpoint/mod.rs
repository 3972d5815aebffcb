//! Checkpoints: the full simulation state of a run, written atomically, read
//! back to continue the run bit for bit (`treefire run --checkpoint-every S`,
//! `treefire run --resume DIR`; `docs/formats.md`, "Checkpoints").
//!
//! - `visit`: the `StateVisitor` walk shared by writing and reading;
//! - `state`: the walks of surface, leaves, sources and rods;
//! - `format`: the versioned, checksummed binary container.
//!
//! What is stored: the resolved scene, the frame and time, every array of the
//! [`World`] that lives from one frame to the next (fire grids, surface and
//! leaf state, sources, skinned positions, rods) and the metrics rows so far.
//! The world is rebuilt from the scene (deterministic), then overwritten.
//! There is no random-number state: the generator draws only at build time.

pub(crate) mod format;
pub(crate) mod state;
pub(crate) mod visit;

use std::path::{Path, PathBuf};

use format::{Array, Container, Kind};
use visit::StateVisitor;

use crate::metrics::MetricsRow;
use crate::scene::Scene;
use crate::world::World;

/// The file name of a run's checkpoint inside its output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.tfck";

/// Why a checkpoint could not be written, read or applied.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading the file failed.
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    /// Anything wrong with a named checkpoint file.
    #[error("{}: {error}", path.display())]
    File { path: PathBuf, error: Box<CheckpointError> },
    /// The atomic write failed.
    #[error("{0}")]
    Write(crate::export::WriteError),
    /// The file does not start with the checkpoint magic.
    #[error("not a treefire checkpoint (wrong magic bytes)")]
    NotACheckpoint,
    /// Another layout version.
    #[error("checkpoint format version {found}, this treefire reads version {expected}")]
    Version { found: u32, expected: u32 },
    /// Written by another treefire release (results would differ).
    #[error("checkpoint written by treefire {found}, this is treefire {expected}: rerun the scene from the start")]
    Release { found: String, expected: String },
    /// Damaged or truncated.
    #[error("damaged checkpoint: {0}")]
    Corrupt(String),
    /// The checkpoint's state does not fit the world built from its scene.
    #[error("checkpoint does not match the scene: {0}")]
    Mismatch(String),
    /// The stored scene does not parse.
    #[error("the checkpoint's scene: {0}")]
    Scene(String),
    /// The metrics rows are malformed.
    #[error("damaged checkpoint: metrics rows: {0}")]
    Rows(String),
}

impl CheckpointError {
    fn at(self, path: &Path) -> CheckpointError {
        match self {
            CheckpointError::Io { .. } | CheckpointError::Write(_) | CheckpointError::File { .. } => self,
            other => CheckpointError::File { path: path.to_path_buf(), error: Box::new(other) },
        }
    }
}

/// A captured simulation state.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    container: Container,
    /// The metrics rows written so far (one per output step, in time order).
    pub rows: Vec<MetricsRow>,
}

/// Columns of a metrics row stored per row (f64 each; the count is exact below 2⁵³).
const ROW_COLUMNS: usize = 18;

fn row_to_f64s(r: &MetricsRow) -> [f64; ROW_COLUMNS] {
    [
        r.time_s,
        r.wood_mass_kg,
        r.leaf_mass_kg,
        r.mass_loss_rate_kg_s,
        r.heat_release_rate_w,
        r.burning_area_m2,
        r.burning_fraction,
        r.charred_fraction,
        r.mean_char_thickness_m,
        r.mean_pyrolysis_depth_m,
        r.max_surface_temp_c,
        r.mean_surface_temp_c,
        r.max_air_temp_c,
        r.mean_moisture,
        r.broken_elements as f64,
        r.tf_ms,
        r.tt_ms,
        r.tc_ms,
    ]
}

fn row_from_f64s(c: &[f64]) -> MetricsRow {
    MetricsRow {
        time_s: c[0],
        wood_mass_kg: c[1],
        leaf_mass_kg: c[2],
        mass_loss_rate_kg_s: c[3],
        heat_release_rate_w: c[4],
        burning_area_m2: c[5],
        burning_fraction: c[6],
        charred_fraction: c[7],
        mean_char_thickness_m: c[8],
        mean_pyrolysis_depth_m: c[9],
        max_surface_temp_c: c[10],
        mean_surface_temp_c: c[11],
        max_air_temp_c: c[12],
        mean_moisture: c[13],
        broken_elements: c[14] as u64,
        tf_ms: c[15],
        tt_ms: c[16],
        tc_ms: c[17],
    }
}

/// The name of the metrics-rows array.
const ROWS: &str = "metrics.rows";

impl Checkpoint {
    /// Captures `world` (built from `scene`) and the metrics rows so far.
    /// Takes `&mut` only because the walk is shared with reading; nothing changes.
    pub fn capture(world: &mut World, scene: &Scene, rows: &[MetricsRow]) -> Checkpoint {
        let mut w = Writer { arrays: Vec::new() };
        world.visit_state(&mut w);
        let mut flat: Vec<f64> = rows.iter().flat_map(row_to_f64s).collect();
        w.f64s(ROWS, &mut flat);
        Checkpoint {
            container: Container {
                treefire_version: env!("CARGO_PKG_VERSION").into(),
                scene_toml: scene.to_toml(),
                frame: world.frame,
                time: world.time,
                arrays: w.arrays,
            },
            rows: rows.to_vec(),
        }
    }

    /// Frames stepped when it was captured.
    pub fn frame(&self) -> u64 {
        self.container.frame
    }

    /// Simulated time when it was captured, s.
    pub fn time(&self) -> f64 {
        self.container.time
    }

    /// The resolved scene it was captured from, TOML.
    pub fn scene_toml(&self) -> &str {
        &self.container.scene_toml
    }

    /// The scene, parsed and validated (`origin` names the file in messages).
    pub fn scene(&self, origin: &Path) -> Result<Scene, CheckpointError> {
        Scene::parse(&self.container.scene_toml, origin).map_err(|e| CheckpointError::Scene(e.to_string()))
    }

    /// The file bytes (`format`).
    pub fn to_bytes(&self) -> Vec<u8> {
        format::encode(&self.container)
    }

    /// Parses file bytes; refuses another format version or treefire release.
    pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let container = format::decode(bytes)?;
        let expected = env!("CARGO_PKG_VERSION");
        if container.treefire_version != expected {
            return Err(CheckpointError::Release { found: container.treefire_version, expected: expected.into() });
        }
        let rows_array = container
            .arrays
            .iter()
            .find(|a| a.name == ROWS && a.kind == Kind::F64)
            .ok_or_else(|| CheckpointError::Rows("missing".into()))?;
        if rows_array.count() % ROW_COLUMNS != 0 {
            return Err(CheckpointError::Rows(format!(
                "{} values is not a multiple of {ROW_COLUMNS}",
                rows_array.count()
            )));
        }
        let flat: Vec<f64> =
            rows_array.data.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or_default())).collect();
        let rows = flat.chunks_exact(ROW_COLUMNS).map(row_from_f64s).collect();
        Ok(Checkpoint { container, rows })
    }

    /// Writes the checkpoint to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<(), CheckpointError> {
        crate::export::write_atomic(path, &self.to_bytes()).map_err(CheckpointError::Write)?;
        Ok(())
    }

    /// Reads a checkpoint file; errors name the file.
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|error| CheckpointError::Io { path: path.into(), error })?;
        Checkpoint::from_bytes(&bytes).map_err(|e| e.at(path))
    }

    /// Overwrites the state of `world` (freshly built from [`Checkpoint::scene`])
    /// with the captured one. Every array must match by name, type and length.
    pub fn restore(&self, world: &mut World) -> Result<(), CheckpointError> {
        let mut r = Reader { arrays: &self.container.arrays, next: 0, error: None };
        world.visit_state(&mut r);
        world.state_restored();
        if let Some(e) = r.error {
            return Err(CheckpointError::Mismatch(e));
        }
        match self.container.arrays.get(r.next) {
            Some(a) if a.name == ROWS && r.next + 1 == self.container.arrays.len() => Ok(()),
            Some(a) => Err(CheckpointError::Mismatch(format!("unexpected array `{}` after the world state", a.name))),
            None => Err(CheckpointError::Rows("missing".into())),
        }
    }
}

/// Appends every visited array.
struct Writer {
    arrays: Vec<Array>,
}

impl Writer {
    fn push(&mut self, name: &str, kind: Kind, data: Vec<u8>) {
        self.arrays.push(Array { name: name.into(), kind, data });
    }
}

impl StateVisitor for Writer {
    fn f32s(&mut self, name: &str, v: &mut [f32]) {
        self.push(name, Kind::F32, v.iter().flat_map(|x| x.to_le_bytes()).collect());
    }
    fn f64s(&mut self, name: &str, v: &mut [f64]) {
        self.push(name, Kind::F64, v.iter().flat_map(|x| x.to_le_bytes()).collect());
    }
    fn u32s(&mut self, name: &str, v: &mut [u32]) {
        self.push(name, Kind::U32, v.iter().flat_map(|x| x.to_le_bytes()).collect());
    }
    fn u64s(&mut self, name: &str, v: &mut [u64]) {
        self.push(name, Kind::U64, v.iter().flat_map(|x| x.to_le_bytes()).collect());
    }
    fn vec_u32(&mut self, name: &str, v: &mut Vec<u32>) {
        self.u32s(name, v);
    }
}

/// Overwrites every visited array from the stored ones, in order; the first
/// mismatch is kept and the rest of the walk does nothing.
struct Reader<'a> {
    arrays: &'a [Array],
    next: usize,
    error: Option<String>,
}

impl Reader<'_> {
    /// The next stored array if it has this name and type, and (for fixed
    /// arrays) this length.
    fn next(&mut self, name: &str, kind: Kind, len: Option<usize>) -> Option<&[u8]> {
        if self.error.is_some() {
            return None;
        }
        let Some(a) = self.arrays.get(self.next) else {
            self.error = Some(format!("`{name}` is missing"));
            return None;
        };
        if a.name != name || a.kind != kind {
            self.error = Some(format!("expected `{name}`, found `{}`", a.name));
            return None;
        }
        if let Some(n) = len {
            if a.count() != n {
                self.error = Some(format!("`{name}` holds {} values, the scene's world has {n}", a.count()));
                return None;
            }
        }
        self.next += 1;
        Some(&a.data)
    }
}

macro_rules! read_into {
    ($self:ident, $name:ident, $v:ident, $kind:expr, $t:ty, $n:literal) => {
        if let Some(d) = $self.next($name, $kind, Some($v.len())) {
            for (x, b) in $v.iter_mut().zip(d.chunks_exact($n)) {
                *x = <$t>::from_le_bytes(b.try_into().unwrap_or_default());
            }
        }
    };
}

impl StateVisitor for Reader<'_> {
    fn f32s(&mut self, name: &str, v: &mut [f32]) {
        read_into!(self, name, v, Kind::F32, f32, 4);
    }
    fn f64s(&mut self, name: &str, v: &mut [f64]) {
        read_into!(self, name, v, Kind::F64, f64, 8);
    }
    fn u32s(&mut self, name: &str, v: &mut [u32]) {
        read_into!(self, name, v, Kind::U32, u32, 4);
    }
    fn u64s(&mut self, name: &str, v: &mut [u64]) {
        read_into!(self, name, v, Kind::U64, u64, 8);
    }
    fn vec_u32(&mut self, name: &str, v: &mut Vec<u32>) {
        if let Some(d) = self.next(name, Kind::U32, None) {
            v.clear();
            v.extend(d.chunks_exact(4).map(|b| u32::from_le_bytes(b.try_into().unwrap_or_default())));
        }
    }
}
