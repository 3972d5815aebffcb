//! Times `fluid::trace::rk2_displacements` alone on one thread: the RK2
//! displacement field of a 64³ cell-centred velocity (smooth swirl, up to
//! `cfl` cells of motion per step), the kernel of `FluidSolver::advect_velocity`
//! and of the T/S advection. A harness for wall time and for instruction counts
//! (`valgrind --tool=callgrind --toggle-collect='*rk2_displacements_rows*'`).
//!
//! `cargo run --release -p treefire --example rk2_profile -- [calls] [n] [cfl]`
//! (defaults 50, 64, 2). `TREEFIRE_NO_SIMD=1` times the scalar path. Prints
//! the best and median wall and thread-CPU ms per call and a checksum of the output bits.

use glam::Vec3A;
use treefire::fluid::Dims;
use treefire::fluid::{rk2_displacements, TraceVelocity};

/// CPU time of the calling thread, ns (CLOCK_THREAD_CPUTIME_ID).
fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec; on failure it stays 0.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec.max(0) as u64 * 1_000_000_000 + ts.tv_nsec.max(0) as u64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let calls: usize = argv.first().map(|a| a.parse()).transpose()?.unwrap_or(50);
    let n: usize = argv.get(1).map(|a| a.parse()).transpose()?.unwrap_or(64);
    let cfl: f32 = argv.get(2).map(|a| a.parse()).transpose()?.unwrap_or(2.0);
    let d = Dims::new(n, n, n);
    let dx = 1.0 / n as f32;
    let tau = std::f32::consts::TAU;
    let vel: Vec<Vec3A> = (0..d.len())
        .map(|q| {
            let (i, j, k) = (q % n, (q / n) % n, q / (n * n));
            let p = Vec3A::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) * dx;
            Vec3A::new((tau * p.y).sin(), (tau * p.z).sin() + 0.5, (tau * p.x).sin())
        })
        .collect();
    let tv = TraceVelocity::new(&vel, d, dx);
    // max |u| ≈ 1.5 m/s: dt so that the fastest cell moves `cfl` cells.
    let dt = cfl * dx / 1.5;
    let (mut back, mut fwd) = (vec![Vec3A::ZERO; d.len()], vec![Vec3A::ZERO; d.len()]);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let runs: Vec<(f64, f64)> = pool.install(|| {
        (0..calls)
            .map(|_| {
                let (t0, c0) = (std::time::Instant::now(), thread_cpu_ns());
                rk2_displacements(tv, dt, &mut back, &mut fwd);
                (t0.elapsed().as_secs_f64() * 1e3, (thread_cpu_ns() - c0) as f64 * 1e-6)
            })
            .collect()
    });
    let mut cpu: Vec<f64> = runs.iter().map(|m| m.1).collect();
    let mut ms: Vec<f64> = runs.iter().map(|m| m.0).collect();
    cpu.sort_by(f64::total_cmp);
    ms.sort_by(f64::total_cmp);
    // FNV-1a over the x, y, z bits of every value.
    let sum = back
        .iter()
        .chain(&fwd)
        .flat_map(|v| v.to_array())
        .fold(0xcbf2_9ce4_8422_2325u64, |h, x| (h ^ u64::from(x.to_bits())).wrapping_mul(0x0100_0000_01b3));
    println!(
        "rk2_displacements {n}³, cfl {cfl}, {calls} calls on 1 thread: wall best {:.3} / median {:.3} ms, \
         thread CPU best {:.3} / median {:.3} ms, checksum {sum:016x}",
        ms[0],
        ms[ms.len() / 2],
        cpu[0],
        cpu[cpu.len() / 2]
    );
    Ok(())
}
