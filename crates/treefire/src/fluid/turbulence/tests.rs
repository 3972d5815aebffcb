use super::*;

#[test]
fn strain_of_shear_and_rotation() {
    // Simple shear u = γ̇·y: |S̄| = γ̇; solid rotation has no strain.
    let shear = [[0.0, 3.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
    assert!((strain_rate(shear) - 3.0).abs() < 1e-6);
    let rot = [[0.0, -2.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
    assert_eq!(strain_rate(rot), 0.0);
}

#[test]
fn ideal_gas_buoyancy_is_g_dt_over_t() {
    // 1080 K above 293.15 K: g·ΔT/T = 9.81·1080/1373.15 = 7.72 m s⁻², with β = g/T_amb.
    let beta = 9.81 / 293.15;
    let a = beta * ideal_gas_excess(1080.0, 1.0 / 293.15);
    assert!((a - 7.716).abs() < 0.01, "{a}");
    // Small excess: Boussinesq.
    assert!((ideal_gas_excess(1.0, 1.0 / 293.15) - 1.0).abs() < 0.004);
}

/// One [`eddy_scalar_pass`] of ΔT and S (`fields`) with the sources
/// `src` on the scalar grid `dims[1]` (velocity grid `dims[0]`, 2×
/// upsampled); returns ΔT and S out.
fn last_pass(
    fields: [&[f32]; 2],
    src: [&mut [f32]; 2],
    alpha_t: &[f32],
    dims: [Dims; 2],
    c: EddyPass,
    rows: Option<&[[u32; 2]]>,
) -> (Vec<f32>, Vec<f32>) {
    let [cd, d] = dims;
    let (mut t_out, mut s_out) = (vec![f32::NAN; d.len()], vec![f32::NAN; d.len()]);
    let [heat_src, smoke_src] = src;
    let f = EddyFields { t_in: fields[0], t_out: &mut t_out, s_in: fields[1], s_out: &mut s_out, heat_src, smoke_src };
    eddy_scalar_pass(f, alpha_t, cd, 2, d, c, &vec![0.0; d.nx], rows);
    (t_out, s_out)
}

#[test]
fn eddy_diffusion_conserves_heat_and_smoke() {
    let d = Dims::new(8, 6, 5);
    let cd = Dims::new(4, 3, 3);
    let n = d.len();
    let t_in: Vec<f32> = (0..n).map(|q| if (q * 7919) % 13 < 4 { 100.0 + q as f32 } else { 0.0 }).collect();
    // Zero near the walls so no heat leaves through the zero ghost.
    let interior = |q: usize| {
        let (i, j, k) = (q % d.nx, (q / d.nx) % d.ny, q / d.slab());
        i > 0 && i + 1 < d.nx && j > 0 && j + 1 < d.ny && k > 0 && k + 1 < d.nz
    };
    let t_in: Vec<f32> = t_in.iter().enumerate().map(|(q, &v)| if interior(q) { v } else { 0.0 }).collect();
    let s_in: Vec<f32> = t_in.iter().map(|v| v * 0.01).collect();
    let alpha_t: Vec<f32> = (0..cd.len()).map(|q| 0.01 * (1 + q % 5) as f32).collect();
    let (mut hs, mut ss) = (vec![0.0; n], vec![0.0; n]);
    let c = EddyPass { k: 0.03 / (0.05 * 0.05), alpha: 1e-4, gamma_dt: 0.0, inv_t_ref: 1e-3, last: true };
    let (t_out, s_out) = last_pass([&t_in, &s_in], [&mut hs, &mut ss], &alpha_t, [cd, d], c, None);
    let sum = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>();
    assert!((sum(&t_out) - sum(&t_in)).abs() < 1e-3 * sum(&t_in), "{} vs {}", sum(&t_out), sum(&t_in));
    assert!((sum(&s_out) - sum(&s_in)).abs() < 1e-3 * sum(&s_in));
    // It did diffuse, and stayed within the input's bounds (r ≤ 1/6).
    assert!(t_out.iter().zip(&t_in).any(|(a, b)| (a - b).abs() > 1.0));
    let max_in = t_in.iter().fold(0.0f32, |m, &v| m.max(v));
    assert!(t_out.iter().all(|&v| (0.0..=max_in).contains(&v)));
}

#[test]
fn row_spans_give_the_whole_rows_result() {
    // Fields non-zero in two boxes only; per row the span of cells within
    // one sample of them (in x, y and z). The pass on the spans must give
    // the whole-row pass's values bit for bit, sources and cooling included.
    let d = Dims::new(20, 10, 9);
    let cd = Dims::new(10, 5, 5);
    let n = d.len();
    let boxed = |i: usize, j: usize, k: usize| {
        ((3..7).contains(&i) && (2..5).contains(&j) && (1..4).contains(&k))
            || ((14..20).contains(&i) && (6..10).contains(&j) && (5..9).contains(&k))
    };
    let mut t_in = vec![0.0f32; n];
    for k in 0..d.nz {
        for j in 0..d.ny {
            for i in 0..d.nx {
                if boxed(i, j, k) {
                    t_in[d.idx(i, j, k)] = 300.0 + ((i * 31 + j * 7 + k * 3) % 17) as f32 * 40.0;
                }
            }
        }
    }
    let s_in: Vec<f32> = t_in.iter().map(|v| v * 0.003).collect();
    let alpha_t: Vec<f32> = (0..cd.len()).map(|q| 0.004 * (1 + q % 5) as f32).collect();
    let mut spans = vec![[0u32, 0]; d.ny * d.nz];
    for k in 0..d.nz {
        for j in 0..d.ny {
            let near = |i: usize| {
                let r = |c: usize, m: usize| c.saturating_sub(1)..=(c + 1).min(m - 1);
                r(k, d.nz).any(|kk| r(j, d.ny).any(|jj| r(i, d.nx).any(|ii| boxed(ii, jj, kk))))
            };
            let cells: Vec<usize> = (0..d.nx).filter(|&i| near(i)).collect();
            if let (Some(&lo), Some(&hi)) = (cells.first(), cells.last()) {
                spans[j + d.ny * k] = [lo as u32, hi as u32 + 1];
            }
        }
    }
    assert!(spans.iter().any(|s| s[0] > 0) && spans.iter().any(|s| s[0] == s[1]));
    let run = |rows: Option<&[[u32; 2]]>| {
        let mut hs: Vec<f32> = (0..n).map(|q| if q % 23 == 0 { 50.0 } else { 0.0 }).collect();
        let mut ss: Vec<f32> = (0..n).map(|q| if q % 29 == 0 { 0.2 } else { 0.0 }).collect();
        let c = EddyPass { k: 0.03 / (0.05 * 0.05), alpha: 1e-4, gamma_dt: 0.05, inv_t_ref: 1e-3, last: true };
        let (t_out, s_out) = last_pass([&t_in, &s_in], [&mut hs, &mut ss], &alpha_t, [cd, d], c, rows);
        (t_out, s_out, hs, ss)
    };
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (whole, spanned) = (run(None), run(Some(&spans)));
    assert!(bits(&whole.0) == bits(&spanned.0), "ΔT differs");
    assert!(bits(&whole.1) == bits(&spanned.1), "S differs");
    assert!(bits(&whole.2) == bits(&spanned.2) && bits(&whole.3) == bits(&spanned.3), "sources differ");
    // It did diffuse out of the boxes, and cooled.
    assert!((0..n).any(|q| t_in[q] == 0.0 && whole.0[q] > 1.0 && q % 23 != 0));
}

#[test]
fn substeps_are_capped() {
    assert_eq!(eddy_substeps(0.0, 0.03, 0.07, 2), 1);
    assert_eq!(eddy_substeps(1.0, 0.03, 0.07, 2), 2);
    let n = eddy_substeps(0.05, 0.03, 0.073, 4);
    assert!(0.05 * 0.03 / n as f32 / (0.073 * 0.073) <= MAX_DIFFUSION_NUMBER + 1e-6);
}
