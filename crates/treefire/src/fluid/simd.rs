//! The SIMD dispatch of the fluid: the one run-time CPU check that every
//! AVX2 path of `fluid` (and `coupling::air`) goes through, and
//! [`with_avx2!`], which compiles a region of plain scalar code a second time
//! for AVX2.
//!
//! Convention (every SIMD kernel of the fluid follows it): `x.rs` holds the
//! scalar reference and the dispatch, `x/avx2.rs` the intrinsics
//! (`#[target_feature(enable = "avx2")]`, `unsafe`, with SAFETY comments),
//! and a test compares both bit for bit on the same inputs, ragged tails
//! included. The kernels enable AVX2 only — the one feature [`simd_enabled`]
//! detects — and use no fused multiply-add, so both paths perform the same
//! IEEE operations in the same order (`mul` then `add`: LLVM never contracts
//! them on its own) and give bit-identical results. `TREEFIRE_NO_SIMD=1` in
//! the environment selects the scalar path (read once, for benchmarks).
//!
//! Kernels that read `Vec3A` arrays as packed floats (`trace::blend_row_soa`,
//! `kernels::face_points8`, the RK2 kernel of `trace`) rely on glam's SSE2
//! representation: 16 bytes, x y z in lanes 0-2 and an initialised fourth
//! lane (not glam's `scalar-math` layout, whose padding is uninitialised).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

use glam::Vec3A;

// The packed-float reads of `Vec3A` (module doc) need its 16-byte layout.
const _: () = assert!(std::mem::size_of::<Vec3A>() == 16 && std::mem::align_of::<Vec3A>() == 16);

/// Points per SIMD group.
pub(crate) const LANES: usize = 8;

/// Set by [`force_scalar`].
static FORCE_SCALAR: AtomicBool = AtomicBool::new(false);

/// Forces the scalar path process-wide (`true`) or returns to automatic
/// selection (`false`); for tests and benchmarks that compare both paths.
pub fn force_scalar(on: bool) {
    FORCE_SCALAR.store(on, Ordering::Relaxed);
}

/// Whether the AVX2 kernels run (CPU support, not disabled by
/// `TREEFIRE_NO_SIMD` or [`force_scalar`]). The CPU check runs once and is
/// cached; every AVX2 dispatch of the fluid calls this function.
pub fn simd_enabled() -> bool {
    static ON: OnceLock<bool> = OnceLock::new();
    !FORCE_SCALAR.load(Ordering::Relaxed)
        && *ON.get_or_init(|| {
            let off = std::env::var_os("TREEFIRE_NO_SIMD").is_some_and(|v| !v.is_empty() && v != "0");
            !off && cpu_has_avx2()
        })
}

#[cfg(target_arch = "x86_64")]
fn cpu_has_avx2() -> bool {
    is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn cpu_has_avx2() -> bool {
    false
}

/// Runs the closure body `$body` (a row or slab loop of plain scalar code)
/// compiled for AVX2 when [`simd_enabled`], else as is:
/// `with_avx2!(|| { … })`.
///
/// A macro, not a function: the body is expanded twice, once into an
/// `#[inline(always)]` closure handed to [`run_avx2`] and once for the
/// baseline path, so the AVX2 copy is always inlined into the
/// `#[target_feature(enable = "avx2")]` function, where its loops are
/// vectorised 8 wide. (A function taking the closure and calling it from
/// both paths lets LLVM keep the closure body out of line, compiled for the
/// baseline SSE2 target, with the AVX2 wrapper only a jump to it; without
/// the attribute LLVM also keeps large bodies — the 21 KB fused T/S chunk
/// loop — out of line. Both checked by disassembling the release binary.
/// The closure and `run_avx2` must share a codegen unit: the workspace
/// builds `treefire` with one.)
///
/// The closure is built outside the `unsafe` block, so the body gets no
/// unsafe context from the macro. The source is the same for both copies,
/// and the compiler never contracts mul + add into FMA nor reorders float
/// operations, so both give bit-identical results; AVX2 only widens the
/// loops it vectorises from 4 to 8 lanes. Helpers the closure calls must be
/// `#[inline(always)]` to be compiled for AVX2 with it.
macro_rules! with_avx2 {
    (|| $body:expr) => {{
        // The baseline copy stays a closure: `return` in the body returns from it.
        #[cfg(target_arch = "x86_64")]
        #[allow(clippy::redundant_closure_call)]
        let r = if $crate::fluid::simd::simd_enabled() {
            let f = $crate::fluid::simd::inline_closure(
                #[inline(always)]
                || $body,
            );
            // SAFETY: the CPU has AVX2 (checked by `simd_enabled`).
            unsafe { $crate::fluid::simd::run_avx2(f) }
        } else {
            (|| $body)()
        };
        #[cfg(not(target_arch = "x86_64"))]
        #[allow(clippy::redundant_closure_call)]
        let r = (|| $body)();
        r
    }};
}
pub(crate) use with_avx2;

/// Returns its argument: gives [`with_avx2!`] an expression position for an
/// attributed closure (`let f = #[inline(always)] || …` is not accepted).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn inline_closure<R, F: FnOnce() -> R>(f: F) -> F {
    f
}

/// [`with_avx2!`]'s AVX2 body.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn run_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}
