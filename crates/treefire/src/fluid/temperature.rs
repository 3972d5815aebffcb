//! Temperature and smoke updates after advection ([P17 Eq. 2–3]):
//! diffusion α∇²T (explicit, substepped when needed), radiative cooling
//! (integrated analytically) and the sources s_T, s_S, fused into one pass.
//!
//! Temperature is stored as the excess over ambient, ΔT = T − T_amb (K), so
//! the outer boundary T = T_amb is a zero ghost and the smoke boundary S = 0
//! is the same.

use rayon::prelude::*;

use super::grid::Dims;
use super::simd::with_avx2;
use super::stencil::{row_apply, rows};

/// Largest explicit diffusion number r = α·dt/dx² for the 7-point stencil;
/// r ≤ 1/6 keeps forward Euler stable and monotone in 3D.
pub const MAX_DIFFUSION_NUMBER: f32 = 1.0 / 6.0;

/// Temperature excesses smaller than this are set to exactly 0. K.
pub const FLUSH_KELVIN: f32 = 1e-6;

/// Smoke densities smaller than this are set to exactly 0 (unitless; a fire
/// emitter adds ~1 per second). Without it MacCormack's interpolation leaves a
/// tail of ever smaller (down to denormal) smoke along every streamline, which
/// keeps the tiles of the fused advection busy for nothing.
pub const FLUSH_SMOKE: f32 = 1e-9;

/// Substeps needed so that each explicit diffusion step has r ≤ 1/6.
pub fn diffusion_substeps(alpha: f32, dt: f32, dx: f32) -> u32 {
    let r = alpha * dt / (dx * dx);
    ((r / MAX_DIFFUSION_NUMBER).ceil() as u32).max(1)
}

/// Radiative cooling ([P17 Eq. 2], after \[NFJ02\]), integrated
/// analytically over dt on the normalised temperature θ = (T − T_amb)/T_ref:
/// dθ/dt = −γ·|θ|³·θ  ⇒  θ(t+dt) = θ / (1 + 3γ|θ|³dt)^(1/3).
///
/// `excess`: T − T_amb (K); `gamma_dt`: γ·dt (unitless, γ in s⁻¹);
/// `inv_t_ref`: 1/T_ref (K⁻¹). Returns the new excess.
///
/// Departure from \[P17\]: Table 2's γ = −0.008 s⁻¹ on (T − T_amb)⁴ in °C has
/// no consistent unit; on θ it is a rate, and the sign makes cooling pull
/// towards ambient from both sides (a cold blob warms).
#[inline(always)]
pub fn radiative_cooling(excess: f32, gamma_dt: f32, inv_t_ref: f32) -> f32 {
    let th = (excess * inv_t_ref).abs();
    let y = 1.0 + 3.0 * gamma_dt * th * th * th;
    // Where 3γ|θ|³dt is below half an ulp of 1 (at the default γ and 30 ms,
    // every excess under ≈ 40 K) y is exactly 1 and so is its cube root:
    // returning `excess` is the same value without the libm call.
    if y == 1.0 {
        excess
    } else {
        excess / y.cbrt()
    }
}

/// [`radiative_cooling`] (where `cool`) and the flush of |ΔT| below
/// [`FLUSH_KELVIN`] over a row, in place, with the same values as the
/// per-cell `if cool && v != 0 { radiative_cooling(v) }` and flush: groups
/// of eight cells whose 1 + 3γ|θ|³dt all round to 1 (every excess under
/// ≈ 40 K at the default γ; most of a fire's cells) keep their values, a
/// test that vectorises; only the other groups take the per-cell cube
/// roots.
#[inline(always)]
pub(super) fn cool_and_flush_row(row: &mut [f32], cool: bool, gamma_dt: f32, inv_t_ref: f32) {
    let flush = |v: f32| if v.abs() < FLUSH_KELVIN { 0.0 } else { v };
    if cool {
        let mut groups = row.chunks_exact_mut(8);
        for g in &mut groups {
            let mut hot = false;
            for &v in g.iter() {
                // The y of `radiative_cooling`, same operations.
                let th = (v * inv_t_ref).abs();
                hot |= 1.0 + 3.0 * gamma_dt * th * th * th != 1.0;
            }
            if hot {
                for v in g.iter_mut() {
                    if *v != 0.0 {
                        *v = radiative_cooling(*v, gamma_dt, inv_t_ref);
                    }
                }
            }
        }
        for v in groups.into_remainder() {
            if *v != 0.0 {
                *v = radiative_cooling(*v, gamma_dt, inv_t_ref);
            }
        }
    }
    row.iter_mut().for_each(|v| *v = flush(*v));
}

/// Coefficients of one [`scalar_pass`].
#[derive(Debug, Clone, Copy)]
pub struct ScalarPass {
    /// Diffusion number r = α·dt_sub/dx² of this pass.
    pub r: f32,
    /// γ·dt if this pass also cools (the last substep), else 0.
    pub gamma_dt: f32,
    /// 1/T_ref.
    pub inv_t_ref: f32,
}

/// ΔT_out = cool(ΔT_in + r·(Σ neighbours − 6ΔT_in)) + s_T (zero ghosts).
/// When `smoke` is given (the last pass), also S_out = max(S_in + s_S, 0),
/// and both source buffers are consumed (reset to 0).
///
/// `rows_on`: the cells `[lo, hi)` of each row (j, k) that may be non-zero
/// (`TileActivity::row_spans_near_active`); a row with none must have
/// ΔT_in = 0 and S_in = 0 on it and on its four neighbour rows (inactive
/// tiles), so its result is the source alone and the stencil is skipped
/// (bit-identical). Rows with some cells are computed whole here.
#[allow(clippy::too_many_arguments)]
pub fn scalar_pass(
    t_in: &[f32],
    t_out: &mut [f32],
    heat_src: Option<&mut [f32]>,
    smoke: Option<(&[f32], &mut [f32], &mut [f32])>,
    d: Dims,
    c: ScalarPass,
    zero: &[f32],
    rows_on: Option<&[[u32; 2]]>,
) {
    match heat_src {
        Some(src) => heat_pass_with_source(t_in, t_out, src, d, c, zero, rows_on),
        None => heat_pass(t_in, t_out, d, c, zero, rows_on),
    }
    if let Some((s_in, s_out, src)) = smoke {
        smoke_pass(s_in, s_out, src, d, rows_on);
    }
}

/// Whether row (j, k) may hold non-zero cells ([`scalar_pass`]'s `rows_on`).
#[inline(always)]
fn row_on(rows_on: Option<&[[u32; 2]]>, d: Dims, j: usize, k: usize) -> bool {
    rows_on.is_none_or(|r| r[j + d.ny * k][0] < r[j + d.ny * k][1])
}

/// The diffusion step of one cell: centre + r·(Σ neighbours − 6·centre).
#[inline(always)]
fn diffuse_cell(r: f32, s: f32, centre: f32) -> f32 {
    centre + r * (s - 6.0 * centre)
}

/// [`scalar_pass`]'s temperature step with a heat source: diffuse, cool and
/// flush, add the source and consume it.
fn heat_pass_with_source(
    t_in: &[f32],
    t_out: &mut [f32],
    src: &mut [f32],
    d: Dims,
    c: ScalarPass,
    zero: &[f32],
    rows_on: Option<&[[u32; 2]]>,
) {
    let on = |j: usize, k: usize| row_on(rows_on, d, j, k);
    let slab = d.slab();
    // Diffusion alone in the stencil loop (branch-free, vectorises); cooling,
    // the flush and the heat source in a second sweep over the row.
    // Cooling, then the flush of |ΔT| below 1 µK to exactly 0 (ambient):
    // keeps the quiet region of the fused advection exact-zero (diffusion
    // would otherwise leave a halo of denormals) — far below anything
    // observable.
    // (`cool_and_flush_row` is called directly, not through a closure: a
    // closure with several call sites may stay out of line, outside the
    // AVX2 regions.)
    let op = |s: f32, centre: f32, _b: f32| diffuse_cell(c.r, s, centre);
    t_out[..d.len()].par_chunks_mut(slab).zip(src.par_chunks_mut(slab)).enumerate().for_each(|(k, (out, src))| {
        with_avx2!(|| {
            for j in 0..d.ny {
                let (o, s) = (&mut out[j * d.nx..(j + 1) * d.nx], &mut src[j * d.nx..(j + 1) * d.nx]);
                if !on(j, k) {
                    // A source row that is all +0.0 (the usual case)
                    // needs no zeroing: write the zeros only.
                    if all_zero_bits(s) {
                        o.fill(0.0);
                    } else {
                        o.copy_from_slice(s);
                        s.fill(0.0);
                    }
                    continue;
                }
                row_apply(o, rows(t_in, d, j, k, zero), zero, op);
                cool_and_flush_row(o, c.gamma_dt > 0.0, c.gamma_dt, c.inv_t_ref);
                for (o, s) in o.iter_mut().zip(s.iter_mut()) {
                    *o += *s;
                    *s = 0.0;
                }
            }
        })
    });
}

/// [`scalar_pass`]'s temperature step without a source: diffuse, cool and
/// flush.
fn heat_pass(t_in: &[f32], t_out: &mut [f32], d: Dims, c: ScalarPass, zero: &[f32], rows_on: Option<&[[u32; 2]]>) {
    let on = |j: usize, k: usize| row_on(rows_on, d, j, k);
    let slab = d.slab();
    let op = |s: f32, centre: f32, _b: f32| diffuse_cell(c.r, s, centre);
    t_out[..d.len()].par_chunks_mut(slab).enumerate().for_each(|(k, out)| {
        with_avx2!(|| {
            for j in 0..d.ny {
                let o = &mut out[j * d.nx..(j + 1) * d.nx];
                if !on(j, k) {
                    o.fill(0.0);
                    continue;
                }
                row_apply(o, rows(t_in, d, j, k, zero), zero, op);
                cool_and_flush_row(o, c.gamma_dt > 0.0, c.gamma_dt, c.inv_t_ref);
            }
        })
    });
}

/// [`scalar_pass`]'s smoke step: S_out = max(S_in + s_S, 0) with the flush
/// below [`FLUSH_SMOKE`], consuming the source.
fn smoke_pass(s_in: &[f32], s_out: &mut [f32], src: &mut [f32], d: Dims, rows_on: Option<&[[u32; 2]]>) {
    let on = |j: usize, k: usize| row_on(rows_on, d, j, k);
    let slab = d.slab();
    // NaN maps to 0 as `max(0.0)` did before the flush.
    let flush = |v: f32| if v >= FLUSH_SMOKE { v } else { 0.0 };
    s_out.par_chunks_mut(slab).zip(s_in.par_chunks(slab)).zip(src.par_chunks_mut(slab)).enumerate().for_each(
        |(k, ((o, i), s))| {
            with_avx2!(|| {
                for j in 0..d.ny {
                    let r = j * d.nx..(j + 1) * d.nx;
                    let (o, i, s) = (&mut o[r.clone()], &i[r.clone()], &mut s[r]);
                    if on(j, k) {
                        for ((o, &i), s) in o.iter_mut().zip(i).zip(s.iter_mut()) {
                            *o = flush(i + *s);
                            *s = 0.0;
                        }
                    } else if all_zero_bits(s) {
                        o.fill(0.0);
                    } else {
                        for (o, s) in o.iter_mut().zip(s.iter_mut()) {
                            *o = flush(*s);
                            *s = 0.0;
                        }
                    }
                }
            })
        },
    );
}

/// Whether every value is +0.0 (bit pattern 0), so that copying the row
/// equals filling it with zeros.
#[inline(always)]
pub(super) fn all_zero_bits(r: &[f32]) -> bool {
    r.iter().fold(0u32, |a, v| a | v.to_bits()) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cooling_matches_closed_form_and_small_steps() {
        // Many small steps of dθ/dt = −γθ⁴ agree with one analytic step.
        let (g, tref) = (0.5, 1000.0);
        let one = radiative_cooling(800.0, g * 2.0, 1.0 / tref);
        let mut th = 0.8f64;
        for _ in 0..200_000 {
            th -= g as f64 * th.powi(4) * 1e-5;
        }
        assert!((one as f64 / tref as f64 - th).abs() < 1e-4, "{one} vs {}", th * tref as f64);
        assert_eq!(radiative_cooling(0.0, 1.0, 1e-3), 0.0);
        let cold = radiative_cooling(-500.0, 1.0, 1e-3);
        assert!(cold > -500.0 && cold < 0.0);
    }

    #[test]
    fn cooling_skip_is_bit_identical_to_the_plain_formula() {
        // The y == 1 shortcut must give the same bits as the cube-root formula
        // everywhere, including around the threshold where y first exceeds 1.
        let plain = |e: f32, g: f32, inv: f32| {
            let th = (e * inv).abs();
            e / (1.0 + 3.0 * g * th * th * th).cbrt()
        };
        let (mut skipped, mut computed) = (0, 0);
        for g in [0.008 * 0.03, 0.008 * 0.01, 0.5, 1e-6] {
            for i in 0..200_000 {
                let e = (i as f32 - 100_000.0) * 0.02 + (i % 7) as f32 * 1e-3;
                let (a, b) = (radiative_cooling(e, g, 1e-3), plain(e, g, 1e-3));
                assert_eq!(a.to_bits(), b.to_bits(), "excess {e}, gamma_dt {g}");
                let th = (e * 1e-3f32).abs();
                if 1.0 + 3.0 * g * th * th * th == 1.0 {
                    skipped += 1;
                } else {
                    computed += 1;
                }
            }
        }
        assert!(skipped > 10_000 && computed > 10_000, "both paths run: {skipped} / {computed}");
        for e in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0, 0.0, f32::MAX, f32::MIN_POSITIVE] {
            let (a, b) = (radiative_cooling(e, 2.4e-4, 1e-3), plain(e, 2.4e-4, 1e-3));
            assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{e}: {a} vs {b}");
        }
    }

    #[test]
    fn grouped_cooling_matches_the_per_cell_cooling_bit_for_bit() {
        // Rows of mostly cool cells with a few hot ones, zeros, −0.0, tiny
        // values, NaN and infinities, lengths that leave a remainder.
        // The loop the grouped version replaced (`cool` = γ·dt > 0).
        let per_cell = |v: f32, g: f32, inv: f32| {
            let x = if g > 0.0 && v != 0.0 { radiative_cooling(v, g, inv) } else { v };
            if x.abs() < FLUSH_KELVIN {
                0.0
            } else {
                x
            }
        };
        let specials = [0.0, -0.0, 1e-7, -3e-7, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 900.0, -700.0];
        let mut seed = 12345u32;
        let mut cooled_cells = 0;
        for len in [0, 1, 7, 8, 9, 64, 133] {
            for trial in 0..40 {
                let row: Vec<f32> = (0..len)
                    .map(|i| {
                        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                        let u = (seed >> 8) as f32 / (1u32 << 24) as f32;
                        match (i + trial) % 23 {
                            0 => specials[(seed as usize >> 3) % specials.len()],
                            1 => 40.0 + 2000.0 * u,
                            _ => 60.0 * u - 10.0,
                        }
                    })
                    .collect();
                for (g, inv) in [(0.008 * 0.03, 1e-3), (0.5, 1e-3), (0.0, 1e-3)] {
                    let mut grouped = row.clone();
                    cool_and_flush_row(&mut grouped, g > 0.0, g, inv);
                    for (i, (&a, &v)) in grouped.iter().zip(&row).enumerate() {
                        let b = per_cell(v, g, inv);
                        assert!(
                            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                            "len {len} cell {i}: {v} → {a} vs {b}"
                        );
                    }
                    cooled_cells += grouped.iter().zip(&row).filter(|(a, b)| a != b && b.is_finite()).count();
                }
            }
        }
        assert!(cooled_cells > 100, "cells were cooled: {cooled_cells}");
    }

    #[test]
    fn substeps_keep_diffusion_number_below_limit() {
        assert_eq!(diffusion_substeps(0.8e-4, 0.03, 0.025), 1);
        let n = diffusion_substeps(1e-2, 0.1, 0.01);
        assert!(1e-2 * 0.1 / n as f32 / 1e-4 <= MAX_DIFFUSION_NUMBER + 1e-6);
    }
}
