//! Which instruction set the step's hot loops (the force pass and the update) run with.
//!
//! A release build targets baseline x86-64 (SSE2), so the binary runs on any x86-64 CPU. On
//! a CPU that also has the x86-64-v3 set (AVX2, FMA, BMI1/2, LZCNT, POPCNT, SSE4.2 — every
//! x86-64 CPU since about 2013) the same loops are compiled a second time for it, and a world
//! takes that copy at run time where [`available`] (its choice:
//! [`crate::dem::World::set_wide_code`]; a container point's: `PointOptions::portable_code`).
//! The arithmetic is the same: Rust never fuses a multiply and an add unless the code asks
//! for `mul_add`, and every operation the loops use (add, multiply, divide, square root) is
//! correctly rounded in either set, so both copies give the same bits (tests step beds with
//! each). The wider set only gives the compiler three-operand instructions and wider
//! registers: measured per bed size in the README's DEM speed table.
//!
//! **Left out**: AVX-512 (not on this machine's CPU, so not measurable here), other
//! architectures (they run the portable code).

/// Whether this CPU can run the x86-64-v3 copy (detected once; the standard library caches
/// the answer).
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
            && std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("lzcnt")
            && std::is_x86_feature_detected!("popcnt")
            && std::is_x86_feature_detected!("sse4.2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Run `f`, compiled for x86-64-v3 when `wide` (which the caller may set only where
/// [`available`] said so), for the portable baseline otherwise. Only what is inlined into
/// the copy is compiled for its set, so callers mark `f` `#[inline(always)]` (and what it
/// calls, where it matters): left to the compiler, the force pass of a two-domain bed stayed
/// a call of a baseline closure, 37 % of a 2 000-sphere run (README, DEM speed).
#[inline(always)]
pub(crate) fn run<R>(wide: bool, f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if wide {
        debug_assert!(available());
        // SAFETY: `wide` is set only where `available()` found every feature `v3` enables
        // on this CPU (World::build and World::set_wide_code check it).
        return unsafe { v3(f) };
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.2")]
fn v3<R>(f: impl FnOnce() -> R) -> R {
    f()
}
