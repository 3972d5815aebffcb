//! The checkpoint file: a versioned binary container of named arrays
//! (documented in `docs/formats.md`, "Checkpoints").
//!
//! ```text
//! magic        8 bytes  "TFCHKPT\n"
//! version      u32      FORMAT_VERSION
//! treefire     str      crate version that wrote it
//! scene        str      the resolved scene (TOML)
//! frame        u64      frames stepped
//! time         f64      simulated time, s
//! arrays       u32      count, then per array:
//!   name       str
//!   type       u8       1 f32, 2 f64, 3 u32, 4 u64
//!   count      u64      values
//!   data       count × size, little endian
//! checksum     u64      FNV-1a 64 of every byte before it
//! ```
//! `str` is a u32 byte length then UTF-8. All integers little endian.

use super::CheckpointError;

/// The first 8 bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"TFCHKPT\n";
/// Bumped whenever the layout or the state walk changes.
pub const FORMAT_VERSION: u32 = 1;

/// Element type of an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// 32-bit float.
    F32 = 1,
    /// 64-bit float.
    F64 = 2,
    /// 32-bit unsigned.
    U32 = 3,
    /// 64-bit unsigned.
    U64 = 4,
}

impl Kind {
    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            Kind::F32 | Kind::U32 => 4,
            Kind::F64 | Kind::U64 => 8,
        }
    }

    fn from_tag(t: u8) -> Option<Kind> {
        Some(match t {
            1 => Kind::F32,
            2 => Kind::F64,
            3 => Kind::U32,
            4 => Kind::U64,
            _ => return None,
        })
    }
}

/// One named array, its values as little-endian bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Walk name, e.g. `tree[0].surface.m`.
    pub name: String,
    /// Element type.
    pub kind: Kind,
    /// `count × kind.size()` bytes.
    pub data: Vec<u8>,
}

impl Array {
    /// Number of values.
    pub fn count(&self) -> usize {
        self.data.len() / self.kind.size()
    }
}

/// The header fields and arrays of a checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Container {
    /// Crate version that wrote it.
    pub treefire_version: String,
    /// Resolved scene, TOML.
    pub scene_toml: String,
    /// Frames stepped.
    pub frame: u64,
    /// Simulated time, s.
    pub time: f64,
    /// The arrays in walk order.
    pub arrays: Vec<Array>,
}

/// FNV-1a, 64 bit.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

/// Serialises a container.
pub fn encode(c: &Container) -> Vec<u8> {
    let payload: usize = c.arrays.iter().map(|a| a.data.len() + a.name.len() + 13).sum();
    let mut out = Vec::with_capacity(payload + c.scene_toml.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    put_str(&mut out, &c.treefire_version);
    put_str(&mut out, &c.scene_toml);
    out.extend_from_slice(&c.frame.to_le_bytes());
    out.extend_from_slice(&c.time.to_le_bytes());
    out.extend_from_slice(&(c.arrays.len() as u32).to_le_bytes());
    for a in &c.arrays {
        put_str(&mut out, &a.name);
        out.push(a.kind as u8);
        out.extend_from_slice(&(a.count() as u64).to_le_bytes());
        out.extend_from_slice(&a.data);
    }
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Reads bytes in order, failing with a message on truncation.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.b.len() - self.at < n {
            return Err(format!("truncated while reading {what} at byte {}", self.at));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap_or_default()))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap_or_default()))
    }
    fn str(&mut self, what: &str) -> Result<String, String> {
        let n = self.u32(what)? as usize;
        let s = self.take(n, what)?;
        String::from_utf8(s.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }
}

/// Parses a container, checking magic, version and checksum.
pub fn decode(bytes: &[u8]) -> Result<Container, CheckpointError> {
    let bad = |m: String| CheckpointError::Corrupt(m);
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint);
    }
    if bytes.len() < MAGIC.len() + 12 {
        return Err(bad("truncated header".into()));
    }
    let mut c = Cursor { b: &bytes[..bytes.len() - 8], at: MAGIC.len() };
    let version = c.u32("version").map_err(bad)?;
    if version != FORMAT_VERSION {
        return Err(CheckpointError::Version { found: version, expected: FORMAT_VERSION });
    }
    let stored = u64::from_le_bytes(bytes[bytes.len() - 8..].try_into().unwrap_or_default());
    if fnv1a(&bytes[..bytes.len() - 8]) != stored {
        return Err(bad("checksum mismatch (the file is damaged or incomplete)".into()));
    }
    let treefire_version = c.str("treefire version").map_err(bad)?;
    let scene_toml = c.str("scene").map_err(bad)?;
    let frame = c.u64("frame").map_err(bad)?;
    let time = f64::from_bits(c.u64("time").map_err(bad)?);
    let n = c.u32("array count").map_err(bad)? as usize;
    let mut arrays = Vec::with_capacity(n.min(1 << 16));
    for i in 0..n {
        let name = c.str(&format!("array {i} name")).map_err(bad)?;
        let tag = c.take(1, &format!("{name} type")).map_err(bad)?[0];
        let kind = Kind::from_tag(tag).ok_or_else(|| bad(format!("{name}: unknown value type {tag}")))?;
        let count = c.u64(&format!("{name} count")).map_err(bad)? as usize;
        let len = count.checked_mul(kind.size()).ok_or_else(|| bad(format!("{name}: count {count} too large")))?;
        let data = c.take(len, &name).map_err(bad)?.to_vec();
        arrays.push(Array { name, kind, data });
    }
    if c.at != c.b.len() {
        return Err(bad(format!("{} unexpected bytes after the last array", c.b.len() - c.at)));
    }
    Ok(Container { treefire_version, scene_toml, frame, time, arrays })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Container {
        Container {
            treefire_version: "0.1.0".into(),
            scene_toml: "[simulation]\n".into(),
            frame: 7,
            time: 0.21,
            arrays: vec![Array { name: "a".into(), kind: Kind::F32, data: 1.5f32.to_le_bytes().to_vec() }],
        }
    }

    #[test]
    fn round_trip() {
        let c = sample();
        assert_eq!(decode(&encode(&c)).unwrap(), c);
    }

    #[test]
    fn damage_is_detected() {
        let bytes = encode(&sample());
        for cut in [0, 5, 12, bytes.len() / 2, bytes.len() - 1] {
            assert!(decode(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut flipped = bytes.clone();
        let k = flipped.len() - 12;
        flipped[k] ^= 1;
        assert!(decode(&flipped).unwrap_err().to_string().contains("checksum"));
        let mut v2 = bytes;
        v2[8] = 2;
        assert!(decode(&v2).unwrap_err().to_string().contains("version 2"));
        assert!(matches!(decode(b"hello world, no checkpoint"), Err(CheckpointError::NotACheckpoint)));
    }
}
