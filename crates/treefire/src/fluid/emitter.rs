//! Emitters: user-placed sources of heat, smoke and wind, applied at the start
//! of every fire step while active (start ≤ t < end).
//!
//! - [`FireEmitter`]: a hot, smoky upward jet (a Bunsen burner or a torch): inside
//!   a sphere the temperature is raised to `temperature`, smoke is added at
//!   `smoke_rate`, and the vertical face velocity is raised to `speed`.
//! - [`WindEmitter`]: a velocity source, the faces inside a box are set to
//!   `speed · direction`.
//! - [`HeatEmitter`]: a box held at a temperature that is constant, follows a
//!   piecewise-linear schedule, or follows the ISO 834 standard fire curve.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::params::{check_range, ParamError};

/// "Forever", the default end time. s.
pub const FOREVER: f32 = 1.0e9;

fn forever() -> f32 {
    FOREVER
}

/// One emitter, tagged by `"type"` in JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Emitter {
    /// Hot smoky upward jet.
    Fire(FireEmitter),
    /// Velocity source.
    Wind(WindEmitter),
    /// Region held at a temperature.
    Heat(HeatEmitter),
}

/// A hot, smoky upward jet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FireEmitter {
    /// Centre of the flame sphere, world m.
    pub position: Vec3,
    /// Radius of the sphere. m, range (0, 100], default 0.1.
    #[serde(default = "d_radius")]
    pub radius: f32,
    /// Flame temperature. °C, range [−60, 3000], default 1100 (a Bunsen flame ≈ 1000–1500 °C).
    #[serde(default = "d_temperature")]
    pub temperature: f32,
    /// Upward jet speed. m s⁻¹, range [0, 100], default 2.
    #[serde(default = "d_speed")]
    pub speed: f32,
    /// Smoke added per second inside the sphere. Smoke density s⁻¹, range [0, 1000], default 1.
    #[serde(default = "d_smoke")]
    pub smoke_rate: f32,
    /// Start time. s, ≥ 0, default 0.
    #[serde(default)]
    pub start: f32,
    /// End time. s, > start, default 1e9 (forever).
    #[serde(default = "forever")]
    pub end: f32,
}

fn d_radius() -> f32 {
    0.1
}
fn d_temperature() -> f32 {
    1100.0
}
fn d_speed() -> f32 {
    2.0
}
fn d_smoke() -> f32 {
    1.0
}

/// A velocity source over a box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindEmitter {
    /// Centre of the box, world m.
    pub position: Vec3,
    /// Half-extent of the box. m, each component in (0, 1000].
    pub half_size: Vec3,
    /// Direction (normalised on use; must not be zero).
    pub direction: Vec3,
    /// Speed. m s⁻¹, range [0, 100].
    pub speed: f32,
    /// Start time. s, default 0.
    #[serde(default)]
    pub start: f32,
    /// End time. s, default forever.
    #[serde(default = "forever")]
    pub end: f32,
}

/// How a heat emitter's temperature evolves (time measured from its start).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum HeatCurve {
    /// A fixed temperature, °C.
    Constant {
        /// °C.
        temperature: f32,
    },
    /// Piecewise-linear through `(time s, temperature °C)` points with
    /// increasing times; held constant before the first and after the last.
    Schedule {
        /// `[t, T]` pairs.
        points: Vec<[f32; 2]>,
    },
    /// ISO 834 standard fire curve: T = T_amb + 345·log10(8·t/60 + 1), t in s.
    Iso834,
}

impl HeatCurve {
    /// Temperature (°C) `t` seconds after the emitter started.
    pub fn temperature(&self, t: f32, ambient: f32) -> f32 {
        match self {
            HeatCurve::Constant { temperature } => *temperature,
            HeatCurve::Schedule { points } => schedule(points, t),
            HeatCurve::Iso834 => iso834(t, ambient),
        }
    }
}

/// ISO 834 standard time–temperature curve, T = T_amb + 345·log10(8t/60 + 1),
/// `t` in seconds, temperatures in °C.
pub fn iso834(t: f32, ambient: f32) -> f32 {
    ambient + 345.0 * (8.0 * t.max(0.0) / 60.0 + 1.0).log10()
}

fn schedule(points: &[[f32; 2]], t: f32) -> f32 {
    match points {
        [] => 0.0,
        [p] => p[1],
        _ => {
            if t <= points[0][0] {
                return points[0][1];
            }
            for w in points.windows(2) {
                let (a, b) = (w[0], w[1]);
                if t <= b[0] {
                    let f = (t - a[0]) / (b[0] - a[0]);
                    return a[1] + f * (b[1] - a[1]);
                }
            }
            points[points.len() - 1][1]
        }
    }
}

/// A box held at a temperature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeatEmitter {
    /// Centre of the box, world m.
    pub position: Vec3,
    /// Half-extent. m, each component in (0, 1000].
    pub half_size: Vec3,
    /// Temperature over time.
    pub curve: HeatCurve,
    /// Start time. s, default 0.
    #[serde(default)]
    pub start: f32,
    /// End time. s, default forever.
    #[serde(default = "forever")]
    pub end: f32,
}

impl Emitter {
    /// Start and end time, s.
    pub fn window(&self) -> (f32, f32) {
        match self {
            Emitter::Fire(e) => (e.start, e.end),
            Emitter::Wind(e) => (e.start, e.end),
            Emitter::Heat(e) => (e.start, e.end),
        }
    }

    /// True while `t` is in [start, end).
    pub fn active(&self, t: f32) -> bool {
        let (a, b) = self.window();
        t >= a && t < b
    }

    /// Checks every field; errors name it as `emitters[<index>].<field>`.
    pub fn validate(&self, index: usize) -> Result<(), ParamError> {
        let f = |name: &str| format!("emitters[{index}].{name}");
        let vec = |name: &str, v: Vec3, lo: f64, hi: f64| -> Result<(), ParamError> {
            for (a, c) in ["x", "y", "z"].iter().zip(v.to_array()) {
                check_range(&f(&format!("{name}.{a}")), c as f64, lo, hi, "m")?;
            }
            Ok(())
        };
        let (start, end) = self.window();
        check_range(&f("start"), start as f64, 0.0, FOREVER as f64, "s")?;
        check_range(&f("end"), end as f64, 0.0, FOREVER as f64, "s")?;
        if end <= start {
            return Err(ParamError {
                field: f("end"),
                value: format!("{end}"),
                reason: format!("must be greater than start = {start}"),
            });
        }
        match self {
            Emitter::Fire(e) => {
                vec("position", e.position, -1e6, 1e6)?;
                check_range(&f("radius"), e.radius as f64, 1e-6, 100.0, "m")?;
                check_range(&f("temperature"), e.temperature as f64, -60.0, 3000.0, "degC")?;
                check_range(&f("speed"), e.speed as f64, 0.0, 100.0, "m s^-1")?;
                check_range(&f("smoke_rate"), e.smoke_rate as f64, 0.0, 1000.0, "s^-1")?;
            }
            Emitter::Wind(e) => {
                vec("position", e.position, -1e6, 1e6)?;
                vec("half_size", e.half_size, 1e-6, 1000.0)?;
                check_range(&f("speed"), e.speed as f64, 0.0, 100.0, "m s^-1")?;
                if !e.direction.is_finite() || e.direction.length() < 1e-6 {
                    return Err(ParamError {
                        field: f("direction"),
                        value: format!("{}", e.direction),
                        reason: "must be a finite, non-zero vector".into(),
                    });
                }
            }
            Emitter::Heat(e) => {
                vec("position", e.position, -1e6, 1e6)?;
                vec("half_size", e.half_size, 1e-6, 1000.0)?;
                match &e.curve {
                    HeatCurve::Constant { temperature } => {
                        check_range(&f("curve.temperature"), *temperature as f64, -60.0, 3000.0, "degC")?
                    }
                    HeatCurve::Schedule { points } => {
                        if points.is_empty() {
                            return Err(ParamError {
                                field: f("curve.points"),
                                value: "[]".into(),
                                reason: "needs at least one [time, temperature] point".into(),
                            });
                        }
                        for (n, p) in points.iter().enumerate() {
                            check_range(&f(&format!("curve.points[{n}][0]")), p[0] as f64, 0.0, FOREVER as f64, "s")?;
                            check_range(&f(&format!("curve.points[{n}][1]")), p[1] as f64, -60.0, 3000.0, "degC")?;
                            if n > 0 && p[0] <= points[n - 1][0] {
                                return Err(ParamError {
                                    field: f(&format!("curve.points[{n}][0]")),
                                    value: format!("{}", p[0]),
                                    reason: "times must increase".into(),
                                });
                            }
                        }
                    }
                    HeatCurve::Iso834 => {}
                }
            }
        }
        Ok(())
    }
}

/// The fields an emitter writes into.
pub struct EmitterTargets<'a> {
    /// Domain.
    pub domain: &'a super::grid::FluidDomain,
    /// Temperature excess over ambient on the scalar grid, K.
    pub temp: &'a mut [f32],
    /// Smoke on the scalar grid.
    pub smoke: &'a mut [f32],
    /// Velocity.
    pub vel: &'a mut super::velocity::MacVelocity,
    /// Ambient temperature, °C.
    pub ambient: f32,
}

/// Index range of samples with positions (index + offset)·h inside [lo, hi].
fn range(lo: f32, hi: f32, h: f32, offset: f32, n: usize) -> std::ops::Range<usize> {
    let a = ((lo / h - offset).ceil().max(0.0) as usize).min(n);
    let b = (((hi / h - offset).floor() + 1.0).max(0.0) as usize).min(n);
    a..b.max(a)
}

/// Calls `f(flat index, position relative to origin)` for the samples of a
/// layout (`dims`, spacing `h`, `offset` in cells) inside the box [lo, hi].
fn for_box(dims: super::grid::Dims, h: f32, offset: Vec3, lo: Vec3, hi: Vec3, mut f: impl FnMut(usize, Vec3)) {
    let rx = range(lo.x, hi.x, h, offset.x, dims.nx);
    let ry = range(lo.y, hi.y, h, offset.y, dims.ny);
    let rz = range(lo.z, hi.z, h, offset.z, dims.nz);
    for k in rz {
        for j in ry.clone() {
            for i in rx.clone() {
                f(dims.idx(i, j, k), (Vec3::new(i as f32, j as f32, k as f32) + offset) * h);
            }
        }
    }
}

/// A box of velocity cells `lo..hi` per axis (cell indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellBox {
    /// First cell per axis.
    pub lo: [usize; 3],
    /// One past the last cell per axis.
    pub hi: [usize; 3],
}

impl CellBox {
    /// The smallest box holding both (an empty box adds nothing).
    pub fn union(self, o: CellBox) -> CellBox {
        let empty = |b: &CellBox| (0..3).any(|a| b.lo[a] >= b.hi[a]);
        match (empty(&self), empty(&o)) {
            (true, _) => o,
            (_, true) => self,
            _ => CellBox {
                lo: [0, 1, 2].map(|a| self.lo[a].min(o.lo[a])),
                hi: [0, 1, 2].map(|a| self.hi[a].max(o.hi[a])),
            },
        }
    }
}

/// The faces of `axis` that [`for_box`] visits for the box [lo, hi], as the
/// box of velocity cells that have one of them as a face.
fn face_cells(dom: &super::grid::FluidDomain, axis: usize, offset: Vec3, lo: Vec3, hi: Vec3) -> CellBox {
    let (fd, h) = (dom.face_dims(axis), dom.dx);
    let r = [
        range(lo.x, hi.x, h, offset.x, fd.nx),
        range(lo.y, hi.y, h, offset.y, fd.ny),
        range(lo.z, hi.z, h, offset.z, fd.nz),
    ];
    let n = [dom.dims.nx, dom.dims.ny, dom.dims.nz];
    let mut b = CellBox { lo: [0; 3], hi: [0; 3] };
    for a in 0..3 {
        // Face i of `axis` lies between cells i − 1 and i.
        let start = if a == axis { r[a].start.saturating_sub(1) } else { r[a].start };
        b.lo[a] = start.min(n[a]);
        b.hi[a] = r[a].end.min(n[a]).max(b.lo[a]);
    }
    b
}

/// Applies every active emitter at time `t` over the step `dt`. Returns the
/// box of velocity cells whose faces one of them may have written (fire jets
/// and wind; `None` when no velocity was written).
pub fn apply_emitters(emitters: &[Emitter], t: f32, dt: f32, g: EmitterTargets) -> Option<CellBox> {
    let dom = g.domain;
    let (sd, sh) = (dom.scalar_dims(), dom.scalar_dx());
    let half = Vec3::splat(0.5);
    let mut touched: Option<CellBox> = None;
    let mut touch = |b: CellBox| touched = Some(touched.map_or(b, |t| t.union(b)));
    for e in emitters.iter().filter(|e| e.active(t)) {
        match e {
            Emitter::Fire(f) => {
                let c = f.position - dom.origin;
                let r = Vec3::splat(f.radius);
                let excess = f.temperature - g.ambient;
                for_box(sd, sh, half, c - r, c + r, |q, p| {
                    if (p - c).length_squared() <= f.radius * f.radius {
                        g.temp[q] = g.temp[q].max(excess);
                        g.smoke[q] += f.smoke_rate * dt;
                    }
                });
                let vd = dom.face_dims(1);
                let off = Vec3::new(0.5, 0.0, 0.5);
                touch(face_cells(dom, 1, off, c - r, c + r));
                for_box(vd, dom.dx, off, c - r, c + r, |q, p| {
                    if (p - c).length_squared() <= f.radius * f.radius {
                        g.vel.v[q] = g.vel.v[q].max(f.speed);
                    }
                });
            }
            Emitter::Wind(w) => {
                let c = w.position - dom.origin;
                let target = w.direction.normalize() * w.speed;
                for axis in 0..3 {
                    let mut off = half;
                    off[axis] = 0.0;
                    touch(face_cells(dom, axis, off, c - w.half_size, c + w.half_size));
                    let comp = g.vel.component_mut(axis);
                    for_box(dom.face_dims(axis), dom.dx, off, c - w.half_size, c + w.half_size, |q, _| {
                        comp[q] = target[axis];
                    });
                }
            }
            Emitter::Heat(h) => {
                let c = h.position - dom.origin;
                let excess = h.curve.temperature(t - h.start, g.ambient) - g.ambient;
                for_box(sd, sh, half, c - h.half_size, c + h.half_size, |q, _| g.temp[q] = excess);
            }
        }
    }
    touched
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso834_known_values() {
        // ISO 834: 20 °C ambient, ≈ 576 °C at 5 min, ≈ 945 °C at 60 min.
        assert!((iso834(300.0, 20.0) - 576.4).abs() < 1.0);
        assert!((iso834(3600.0, 20.0) - 945.3).abs() < 1.0);
        assert_eq!(iso834(0.0, 20.0), 20.0);
    }

    #[test]
    fn schedule_interpolates_and_holds() {
        let c = HeatCurve::Schedule { points: vec![[0.0, 100.0], [10.0, 200.0]] };
        assert_eq!(c.temperature(5.0, 20.0), 150.0);
        assert_eq!(c.temperature(50.0, 20.0), 200.0);
    }

    #[test]
    fn json_round_trip_and_validation_names_field() {
        let j = r#"[{"type": "fire", "position": [0, 0.1, 0], "radius": 0.05},
                    {"type": "heat", "position": [0, 0, 0], "half_size": [0.1, 0.1, 0.1], "curve": {"kind": "iso834"}},
                    {"type": "wind", "position": [0, 0, 0], "half_size": [1, 1, 1], "direction": [1, 0, 0], "speed": 2}]"#;
        let es: Vec<Emitter> = serde_json::from_str(j).unwrap();
        for (n, e) in es.iter().enumerate() {
            e.validate(n).unwrap();
        }
        let mut bad = es[0].clone();
        if let Emitter::Fire(f) = &mut bad {
            f.radius = -1.0;
        }
        assert_eq!(bad.validate(3).unwrap_err().field, "emitters[3].radius");
        let e = serde_json::from_str::<Emitter>(r#"{"type": "fire", "position": [0,0,0], "radus": 1}"#).unwrap_err();
        assert!(e.to_string().contains("radus"), "{e}");
    }
}
