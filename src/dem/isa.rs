//! Which instruction set the step's hot loops (the force pass and the update) run with.
//!
//! A release build targets baseline x86-64 (SSE2), so the binary runs on any x86-64 CPU. The
//! same loops are compiled twice more: for the x86-64-v3 set (AVX2, FMA, BMI1/2, LZCNT,
//! POPCNT, SSE4.2 — every x86-64 CPU since about 2013) and for x86-64-v4 (v3 and AVX-512
//! F/BW/CD/DQ/VL), and a world takes the widest copy this CPU runs ([`widest`]; its choice:
//! [`crate::dem::World::set_wide_code`], [`crate::dem::World::set_code`]; a container
//! point's: `PointOptions::code`).
//! The arithmetic is the same: Rust never fuses a multiply and an add unless the code asks
//! for `mul_add`, and every operation the loops use (add, multiply, divide, square root) is
//! correctly rounded in either set, so both copies give the same bits (tests step beds with
//! each). The wider sets only give the compiler three-operand instructions, wider and (in
//! v4) twice as many vector registers, which spill less: measured per bed size in the
//! README's DEM speed section.
//!
//! **Left out**: other architectures (they run the portable code).

/// A copy of the hot loops, by the instruction set it is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Code {
    /// Baseline x86-64 (any x86-64 CPU; every other architecture's own baseline).
    Portable,
    /// x86-64-v3: AVX2, FMA, BMI1/2, LZCNT, POPCNT, SSE4.2.
    V3,
    /// x86-64-v4: v3 and AVX-512 F, BW, CD, DQ, VL.
    V4,
}

impl Code {
    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Code::Portable => "portable",
            Code::V3 => "x86-64-v3",
            Code::V4 => "x86-64-v4",
        }
    }
}

/// The widest copy this CPU can run (detected once; the standard library caches the
/// answer).
pub fn widest() -> Code {
    #[cfg(target_arch = "x86_64")]
    {
        if !available() {
            Code::Portable
        } else if std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512bw")
            && std::is_x86_feature_detected!("avx512cd")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
        {
            Code::V4
        } else {
            Code::V3
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Code::Portable
    }
}

/// Whether this CPU can run the x86-64-v3 copy (detected once; the standard library caches
/// the answer); [`widest`] says whether also the v4 one.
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

/// Run `f` compiled for `code` (which the caller may choose only up to [`widest`]). Only
/// what is inlined into the copy is compiled for its set, so callers mark `f`
/// `#[inline(always)]` (and what it calls, where it matters): left to the compiler, the force
/// pass of a two-domain bed stayed a call of a baseline closure, 37 % of a 2 000-sphere run
/// (README, DEM speed).
#[inline(always)]
pub(crate) fn run<R>(code: Code, f: impl FnOnce() -> R) -> R {
    debug_assert!(code <= widest());
    #[cfg(target_arch = "x86_64")]
    match code {
        // SAFETY: a world takes `V4` only where `widest()` found every feature `v4` enables
        // on this CPU (World::build, World::set_code and World::set_wide_code check it).
        Code::V4 => return unsafe { v4(f) },
        // SAFETY: as above, `V3` only where `available()` found every feature of `v3`.
        Code::V3 => return unsafe { v3(f) },
        Code::Portable => {}
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.2")]
fn v3<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(
    enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt,sse4.2,avx512f,avx512bw,avx512cd,avx512dq,avx512vl"
)]
fn v4<R>(f: impl FnOnce() -> R) -> R {
    f()
}
