//! [`StateVisitor`]: one walk over every value of the simulation state that
//! survives from one frame to the next, used both to write a checkpoint and to
//! read it back (the same walk, so the two can never disagree on the order).

use glam::{Quat, Vec3, Vec3A};

/// Something that reads or writes named state arrays in walk order.
///
/// Fixed-size arrays (`f32s`, …) must keep their length; `vec_u32` may change
/// it (lists that grow during a run, such as broken joints).
pub trait StateVisitor {
    /// A fixed-length `f32` array.
    fn f32s(&mut self, name: &str, v: &mut [f32]);
    /// A fixed-length `f64` array.
    fn f64s(&mut self, name: &str, v: &mut [f64]);
    /// A fixed-length `u32` array.
    fn u32s(&mut self, name: &str, v: &mut [u32]);
    /// A fixed-length `u64` array.
    fn u64s(&mut self, name: &str, v: &mut [u64]);
    /// A `u32` list whose length may change.
    fn vec_u32(&mut self, name: &str, v: &mut Vec<u32>);
}

/// Booleans as `u32` 0/1.
pub fn visit_bools(v: &mut dyn StateVisitor, name: &str, b: &mut [bool]) {
    let mut tmp: Vec<u32> = b.iter().map(|&x| x as u32).collect();
    v.u32s(name, &mut tmp);
    for (x, t) in b.iter_mut().zip(&tmp) {
        *x = *t != 0;
    }
}

/// A 3-vector array as `x y z` triples of `f32`.
pub fn visit_vec3s(v: &mut dyn StateVisitor, name: &str, a: &mut [Vec3]) {
    let mut tmp: Vec<f32> = a.iter().flat_map(|p| p.to_array()).collect();
    v.f32s(name, &mut tmp);
    for (p, t) in a.iter_mut().zip(tmp.chunks_exact(3)) {
        *p = Vec3::new(t[0], t[1], t[2]);
    }
}

/// A SIMD 3-vector array as `x y z` triples of `f32`.
pub fn visit_vec3as(v: &mut dyn StateVisitor, name: &str, a: &mut [Vec3A]) {
    let mut tmp: Vec<f32> = a.iter().flat_map(|p| p.to_array()).collect();
    v.f32s(name, &mut tmp);
    for (p, t) in a.iter_mut().zip(tmp.chunks_exact(3)) {
        *p = Vec3A::new(t[0], t[1], t[2]);
    }
}

/// A quaternion array as `x y z w` quadruples of `f32`.
pub fn visit_quats(v: &mut dyn StateVisitor, name: &str, a: &mut [Quat]) {
    let mut tmp: Vec<f32> = a.iter().flat_map(|q| q.to_array()).collect();
    v.f32s(name, &mut tmp);
    for (q, t) in a.iter_mut().zip(tmp.chunks_exact(4)) {
        *q = Quat::from_xyzw(t[0], t[1], t[2], t[3]);
    }
}

/// Pairs of `f32` (compliances) as a flat array.
pub fn visit_f32_pairs(v: &mut dyn StateVisitor, name: &str, a: &mut [[f32; 2]]) {
    let mut tmp: Vec<f32> = a.iter().flat_map(|p| *p).collect();
    v.f32s(name, &mut tmp);
    for (p, t) in a.iter_mut().zip(tmp.chunks_exact(2)) {
        *p = [t[0], t[1]];
    }
}

/// One `f32` scalar.
pub fn visit_f32(v: &mut dyn StateVisitor, name: &str, x: &mut f32) {
    v.f32s(name, std::slice::from_mut(x));
}

/// One `f64` scalar.
pub fn visit_f64(v: &mut dyn StateVisitor, name: &str, x: &mut f64) {
    v.f64s(name, std::slice::from_mut(x));
}

/// One `u64` scalar.
pub fn visit_u64(v: &mut dyn StateVisitor, name: &str, x: &mut u64) {
    v.u64s(name, std::slice::from_mut(x));
}
