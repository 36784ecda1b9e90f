//! The Discrete Element Method engine (thesis chapter 6, sections 6.2–6.3).
//!
//! **What it models.** Rigid spheres with translation and rotation (I = 2/5·mR² for a solid
//! sphere — the thesis prints 2/3 in eq 6-11, which is the thin-shell value) inside a box of
//! planar walls that moves rigidly with a prescribed or coupled motion ([`motion`]). Every
//! contact is computed by a contact law from [`crate::contact`] (normal × tangential,
//! [`crate::contact::law`]); the engine is generic over the law and monomorphised for it.
//! The thesis's law, and the default in scenes, is linear spring–dashpots in
//! the normal direction (eq 6-1, 6-2, 6-21, 6-22) and incremental shear springs (eq 6-7,
//! 6-8) with a parallel shear dashpot and Coulomb slip (eq 6-29, 6-30; the viscous shear
//! force is dropped while sliding, section 6.2.3.3), [`crate::contact::linear`]. Each pair
//! type (particle–particle, particle–wall) has its own law ([`params`]). The engine owns
//! the geometry: contact detection, the contact kinematics (eq 6-3, 6-4), and carrying the
//! stored shear force into the turning tangent plane.
//! Integration is the centred-difference (leapfrog) scheme of eq 6-12..6-16. The time step
//! is limited by eq 6-17 as PFC applies it (section 6.2.2): per body the stiffness of all
//! its contacts summed, in the translational and the coupled tangential (rolling) mode
//! √(m/(3.5 Σk_s)), each shortened by 2(√(1+ζ²) − ζ) where the mode's damping ratio ζ is
//! above 0.75 ([`engine::damping_step_factor`]); a step above 0.8 × that limit is refused, at build and whenever
//! contacts change during a run, and the default step is a quarter of it, which keeps the
//! dissipated power within 1 % of the fine-step value ([`engine::StepLimit`]). Neighbours come
//! from a cell grid with a Verlet skin; contacts and their shear history persist across steps.
//!
//! **Energy ledger** ([`ledger`]): every step, friction (the elastic energy each slip releases),
//! normal and shear viscous dissipation, translational and rotational kinetic energy,
//! gravitational energy, stored spring energy and the work done by the walls. All work terms
//! use the leapfrog mid-step velocity v̄ₙ = (vₙ₋½ + vₙ₊½)/2, for which ΔKE = Σ F·v̄ Δt holds
//! exactly; the closure residual then measures only the contact-level discretisation (spring
//! energies as state functions vs. the work done on them) and shrinks with Δt.
//!
//! **Packing** ([`packing`], section 6.3): random placement at a reduced radius (0.66), growth
//! back to full size while falling under gravity, settling until the mean unbalanced force is
//! small against the mean contact force; the settled bed is a checkpoint file reused by
//! later runs.
//!
//! **Other laws and mixed beds**: Hertz–Mindlin ([`crate::contact::hertz_mindlin`]) and the
//! Prony-series viscoelastic Hertz contact ([`crate::contact::viscoelastic::PronyNormal`])
//! run through the same engine (a container scene's `[contact_law]`); a bed of two species
//! runs one law per species pair ([`crate::contact::mixed`], [`World::set_species`]).
//!
//! **Left out**: rolling resistance, non-spherical particles,
//! finite wall edges (walls are infinite planes), wall flexibility.
//!
//! **Threads** ([`forces`]): beds of [`forces::PARALLEL_MIN_PARTICLES`] particles or more
//! are split into two force domains that run on two threads; every sum has a fixed order,
//! so the result is bit-identical on any thread count (a 200-sphere bed is one domain:
//! threads do not pay there).
//!
//! **Instruction set** ([`isa`]): the force pass and the update are compiled three times,
//! for baseline x86-64, x86-64-v3 (AVX2, FMA) and x86-64-v4 (AVX-512), and run the widest
//! copy the CPU has; the arithmetic, and so every bit of the result, is the same.

pub mod engine;
pub mod forces;
pub mod isa;
pub mod lattice;
pub mod ledger;
pub mod motion;
pub mod output;
pub mod packing;
pub mod params;

pub use engine::{BoxDriver, Setup, World};
pub use ledger::Ledger;
pub use motion::{Motion, Sinusoid};
pub use params::{ContactOptions, NormalTension, PairParams, ShearRotation};
