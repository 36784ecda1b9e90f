//! Signal analysis for real or simulated traces (SPEC §1; thesis sections 3.5, 5.5.1):
//! trace I/O ([`trace`]) and the analysers that turn traces into power, damping, stiffness
//! and loss factor with an uncertainty.

pub mod trace;

pub use trace::Trace;
