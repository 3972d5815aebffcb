//! NumPy `.npy` writer (format version 1.0: magic, header dict padded to a
//! multiple of 64 bytes, little-endian `<f4`, C order) with a JSON sidecar
//! describing the grid. Writes are atomic: `name.tmp` in the same folder, then
//! rename.

use std::path::{Path, PathBuf};

/// An export that failed, with the path.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// I/O failure.
    #[error("writing `{path}`: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The data does not match the shape.
    #[error("`{path}`: {len} values do not fill shape {shape:?}")]
    Shape {
        /// The file.
        path: PathBuf,
        /// Values given.
        len: usize,
        /// Shape given.
        shape: Vec<usize>,
    },
    /// PNG encoding failure.
    #[error("encoding PNG `{path}`: {message}")]
    Png {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

/// Writes `bytes` to `path` atomically (see [`super::atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    super::atomic::write_atomic(path, bytes).map_err(|e| ExportError::Io { path: e.path, source: e.source })
}

/// The header of a `.npy` v1.0 file (magic, version, padded header dict) for
/// element type `descr` (e.g. `<f4`, `<u4`) and the C-order `shape`.
fn npy_header(descr: &str, shape: &[usize], payload: usize) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_txt = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_txt}, }}");
    // magic (6) + version (2) + header length (2) + header + '\n' ≡ 0 mod 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + payload);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out
}

/// The bytes of a `.npy` v1.0 file holding `data` (f32, little-endian) with
/// the C-order `shape` (slowest axis first).
pub fn npy_bytes(data: &[f32], shape: &[usize]) -> Vec<u8> {
    let mut out = npy_header("<f4", shape, 4 * data.len());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The bytes of a `.npy` v1.0 file holding `data` (u32, little-endian `<u4`).
pub fn npy_bytes_u32(data: &[u32], shape: &[usize]) -> Vec<u8> {
    let mut out = npy_header("<u4", shape, 4 * data.len());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Writes `data` as a `.npy` of `<u4` with the C-order `shape`.
pub fn write_npy_u32(path: &Path, data: &[u32], shape: &[usize]) -> Result<(), ExportError> {
    if shape.iter().product::<usize>() != data.len() {
        return Err(ExportError::Shape { path: path.to_path_buf(), len: data.len(), shape: shape.to_vec() });
    }
    write_atomic(path, &npy_bytes_u32(data, shape))
}

/// Writes `data` as `.npy` with the C-order `shape`.
pub fn write_npy(path: &Path, data: &[f32], shape: &[usize]) -> Result<(), ExportError> {
    if shape.iter().product::<usize>() != data.len() {
        return Err(ExportError::Shape { path: path.to_path_buf(), len: data.len(), shape: shape.to_vec() });
    }
    write_atomic(path, &npy_bytes(data, shape))
}

/// Description of a grid field for the JSON sidecar.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FieldMeta {
    /// Quantity, e.g. "temperature".
    pub quantity: String,
    /// Unit, e.g. "degC".
    pub units: String,
    /// World position of the grid's minimum corner (not the first cell centre), m.
    pub origin: [f32; 3],
    /// Cell size, m (cell centres at origin + (index + 0.5)·dx).
    pub dx: f32,
    /// Shape in C order: [nz, ny, nx].
    pub shape: [usize; 3],
    /// Axis order of `shape` and of the array.
    pub axis_order: String,
}

/// Writes a grid field stored x-fastest (`dims` = [nx, ny, nz]) as
/// `<stem>.npy` (shape `(nz, ny, nx)`) plus `<stem>.json`.
#[allow(clippy::too_many_arguments)]
pub fn write_field(
    dir: &Path,
    stem: &str,
    data: &[f32],
    dims: [usize; 3],
    origin: [f32; 3],
    dx: f32,
    quantity: &str,
    units: &str,
) -> Result<(), ExportError> {
    let shape = [dims[2], dims[1], dims[0]];
    write_npy(&dir.join(format!("{stem}.npy")), data, &shape)?;
    let meta = FieldMeta {
        quantity: quantity.into(),
        units: units.into(),
        origin,
        dx,
        shape,
        axis_order: "z, y, x (C order; x varies fastest; +Y is up)".into(),
    };
    let json = serde_json::to_vec_pretty(&meta).unwrap_or_default();
    write_atomic(&dir.join(format!("{stem}.json")), &json)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_data_little_endian() {
        let b = npy_bytes(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &[1, 2, 3]);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let h = std::str::from_utf8(&b[10..10 + hl]).unwrap();
        assert!(h.contains("'shape': (1, 2, 3)") && h.ends_with('\n'), "{h}");
        assert_eq!(&b[10 + hl..10 + hl + 4], &1.0f32.to_le_bytes());
        assert_eq!(b.len(), 10 + hl + 24);
    }

    #[test]
    fn shape_mismatch_is_an_error_and_write_is_atomic() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.npy");
        assert!(matches!(write_npy(&p, &[1.0], &[2]), Err(ExportError::Shape { .. })));
        write_field(dir.path(), "t", &[0.0; 8], [2, 2, 2], [0.0; 3], 0.1, "temperature", "degC").unwrap();
        assert!(dir.path().join("t.npy").exists() && dir.path().join("t.json").exists());
        assert_eq!(
            std::fs::read_dir(dir.path())
                .unwrap()
                .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(".tmp"))
                .count(),
            0
        );
    }
}
