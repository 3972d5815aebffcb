//! PLY (Stanford polygon format) writer, `binary_little_endian 1.0`: a header
//! in ASCII naming each element (vertex, face, edge) and its typed
//! properties, then the rows of every element in order, each row its
//! properties packed little endian. Any PLY reader (Blender, MeshLab,
//! Open3D, Python's `plyfile`) reads custom per-vertex properties by name.

use std::io::Write;
use std::path::Path;

use super::npy::ExportError;

/// One property column of an element.
#[derive(Debug, Clone, Copy)]
pub enum Column<'a> {
    /// `float` (f32).
    F32(&'a str, &'a [f32]),
    /// `uint` (u32).
    U32(&'a str, &'a [u32]),
    /// `uchar` (u8).
    U8(&'a str, &'a [u8]),
    /// `list uchar uint` of three indices per row (triangles).
    Triangles(&'a str, &'a [[u32; 3]]),
}

impl Column<'_> {
    fn len(&self) -> usize {
        match self {
            Column::F32(_, v) => v.len(),
            Column::U32(_, v) => v.len(),
            Column::U8(_, v) => v.len(),
            Column::Triangles(_, v) => v.len(),
        }
    }

    fn header(&self) -> String {
        match self {
            Column::F32(n, _) => format!("property float {n}"),
            Column::U32(n, _) => format!("property uint {n}"),
            Column::U8(n, _) => format!("property uchar {n}"),
            Column::Triangles(n, _) => format!("property list uchar uint {n}"),
        }
    }

    fn write_row(&self, row: usize, out: &mut Vec<u8>) {
        match self {
            Column::F32(_, v) => out.extend_from_slice(&v[row].to_le_bytes()),
            Column::U32(_, v) => out.extend_from_slice(&v[row].to_le_bytes()),
            Column::U8(_, v) => out.push(v[row]),
            Column::Triangles(_, v) => {
                out.push(3);
                for i in v[row] {
                    out.extend_from_slice(&i.to_le_bytes());
                }
            }
        }
    }
}

/// One element (e.g. "vertex", "face", "edge") and its columns, all of equal length.
#[derive(Debug, Clone)]
pub struct Element<'a> {
    /// Element name.
    pub name: &'a str,
    /// Property columns.
    pub columns: Vec<Column<'a>>,
}

impl Element<'_> {
    fn count(&self) -> usize {
        self.columns.first().map(|c| c.len()).unwrap_or(0)
    }
}

/// The bytes of a binary little-endian PLY file with the elements in order,
/// `comments` as header comments; `None` if a column's length differs from
/// its element's first column.
pub fn ply_bytes(elements: &[Element], comments: &[String]) -> Option<Vec<u8>> {
    let mut out = Vec::new();
    let _ = writeln!(out, "ply\nformat binary_little_endian 1.0");
    for c in comments {
        let _ = writeln!(out, "comment {}", c.replace(['\n', '\r'], " "));
    }
    for e in elements {
        let n = e.count();
        if e.columns.iter().any(|c| c.len() != n) {
            return None;
        }
        let _ = writeln!(out, "element {} {n}", e.name);
        for c in &e.columns {
            let _ = writeln!(out, "{}", c.header());
        }
    }
    let _ = writeln!(out, "end_header");
    for e in elements {
        for row in 0..e.count() {
            for c in &e.columns {
                c.write_row(row, &mut out);
            }
        }
    }
    Some(out)
}

/// Writes a PLY file atomically (see [`ply_bytes`]).
pub fn write_ply(path: &Path, elements: &[Element], comments: &[String]) -> Result<(), ExportError> {
    match ply_bytes(elements, comments) {
        Some(b) => super::npy::write_atomic(path, &b),
        None => {
            let e = elements.iter().find(|e| e.columns.iter().any(|c| c.len() != e.count()));
            let len = e.map(|e| e.count()).unwrap_or(0);
            Err(ExportError::Shape { path: path.to_path_buf(), len, shape: vec![] })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_then_packed_rows() {
        let x = [1.0f32, 2.0];
        let t = [7u8, 9];
        let f = [[0u32, 1, 1]];
        let els = [
            Element { name: "vertex", columns: vec![Column::F32("x", &x), Column::U8("tree", &t)] },
            Element { name: "face", columns: vec![Column::Triangles("vertex_indices", &f)] },
        ];
        let b = ply_bytes(&els, &["hello".into()]).unwrap();
        let text = String::from_utf8_lossy(&b);
        let end = text.find("end_header\n").unwrap() + "end_header\n".len();
        assert!(text.starts_with("ply\nformat binary_little_endian 1.0\ncomment hello\nelement vertex 2\n"));
        assert!(text[..end].contains("property list uchar uint vertex_indices"));
        let body = &b[end..];
        assert_eq!(body.len(), 2 * 5 + 1 + 12);
        assert_eq!(&body[..4], &1.0f32.to_le_bytes());
        assert_eq!(body[4], 7);
        assert_eq!(body[10], 3);
    }

    #[test]
    fn ragged_columns_are_rejected() {
        let x = [1.0f32, 2.0];
        let t = [7u8];
        let els = [Element { name: "vertex", columns: vec![Column::F32("x", &x), Column::U8("t", &t)] }];
        assert!(ply_bytes(&els, &[]).is_none());
        let dir = tempfile::tempdir().unwrap();
        assert!(write_ply(&dir.path().join("a.ply"), &els, &[]).is_err());
    }
}
