//! # grainrig — a particle-damper laboratory inside the computer
//!
//! grainrig models the test rigs of Darabi's thesis (*Dissipation of vibration energy using
//! viscoelastic granular materials*, Sheffield 2013) as virtual instruments around a Discrete
//! Element Method core and contact models, and analyses their signals with the same FFT
//! power-flow and hysteresis-loop analysers that process real bench traces.
//!
//! Data flows one way: **scene → model → rig → traces → analyser → typed result → report**.
//! Analysers never know whether a trace came from a bench or a simulation; rigs compute their
//! results only through the analysers; every kind returns a typed, serialisable result and
//! its report is built from it. `ARCHITECTURE.md` in the repository draws the flow and the
//! layers (checked by `scripts/check-layers.py`).
//!
//! ## Conventions (documented once)
//! - SI units and `f64` everywhere inside; units appear in names at the boundary
//!   (`force_n`, `frequency_hz`); °C only at the edges.
//! - Force is positive *into* the medium (the force the shaker/transducer applies to the
//!   specimen or container); velocity positive in the same direction. The cross-spectrum is
//!   `conj(F)·V`, so a dissipating medium absorbs positive power.
//! - Randomness is seeded (ChaCha); the same seed gives the same result on any thread count.
//!
//! ## What grainrig is *not* for
//! It is not a general-purpose DEM package (spheres and planar walls only), nor a signal
//! processing library: every analyser answers a vibration-testing question (power, damping,
//! stiffness, loss factor) with an uncertainty.
//!
//! Modules, one concern each, top layer first: [`scene`] (scene files: the TOML reader with
//! dotted keys, kind dispatch, materials, run options), [`rig`] (virtual instruments and
//! sensors), [`dem`] (the DEM engine), [`lowamp`] (equivalent-solid model of chapter 4),
//! [`contact`] (contact laws), [`material`] (viscoelastic models, time–temperature
//! superposition, Prony fitting), [`signal`] (traces and analysers), [`plot`] (figures),
//! [`report`] (tables and JSON), [`progress`] (progress bars on a terminal), [`table`] (the small CSV table reader), [`io`] (safe file
//! writing, fingerprints, output naming), [`units`] (standard gravity, Γ, C_eq), [`error`]
//! (typed errors). A module imports only from those below it.
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod contact;
pub mod dem;
pub mod error;
pub mod io;
pub mod lowamp;
pub mod material;
pub mod plot;
pub mod progress;
pub mod report;
pub mod rig;
pub mod scene;
pub mod signal;
pub mod study;
pub mod table;
pub mod units;

pub use error::{Error, InputError, Result};
