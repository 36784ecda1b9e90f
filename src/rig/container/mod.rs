//! The shaken-container rig (thesis sections 4.4.1, 6.3, 7.2, 7.3): a Perspex box
//! (interior 180 × 120 × 40 mm, walls 30 mm) full of viscoelastic spheres simulated by the
//! DEM engine ([`crate::dem`]), hung on soft springs (rigid-body mode below 5 Hz) and driven
//! by a shaker through a force transducer, with an accelerometer on the box.
//!
//! Two modes:
//! - `prescribed` (the thesis's PFC model): the box follows u(t) = X(1 − cos ωt) (a
//!   sinusoidal velocity from rest); the transducer reads the force that motion needs,
//!   F = M·a + k·x + c·v − (force of the bed on the box, less its static weight);
//! - `shaker`: the shaker applies F₀ cos ωt to the box (mass M on the suspension k, c),
//!   whose motion is integrated with the bed's wall forces by the same leapfrog; F₀ is set
//!   so that a rigid load M + m_bed would reach the scene's acceleration amplitude.
//!
//! The virtual instruments sample the force and acceleration at a rig-like rate (each sample
//! the mean over its interval, like an integrating ADC), delay the force channel by the
//! electronics' phase lag, add noise and quantise ([`super::sensors`]); an empty-container
//! run with the same drive gives the phase-error calibration; the power-flow analyser
//! ([`crate::signal::power`], eq 3-25) turns the traces into the dissipated power, exactly as
//! for bench traces. The DEM's own energy ledger is reported beside it as an independent
//! route to the same number, and the energy-trace analyser ([`crate::signal::energy`]) gives
//! the thesis's figure: the slope of cumulative dissipated energy after the transient.
//!
//! Box mass: the thesis gives the walls (Perspex, 30 mm) but not the mass; it is computed
//! from the wall thickness and the density of PMMA (1190 kg/m³, not in the thesis): 2.57 kg
//! open-topped, 4.11 kg with a lid.
//!
//! Left out: container flexibility (modes above 500 Hz in the thesis), shaker
//! electromechanics (the shaker is an ideal force source), transverse box motion (the box
//! moves along the drive direction only).

//!
//! Files: [`spec`] (the scene's sections, their defaults and checks), `drive` (the box's
//! motion and the virtual instruments), [`run`](mod@run) (bed, operating points, analysers),
//! [`result`] (the typed result) and [`report`] (its table).

pub mod bed_stats;
pub mod contact_law;
pub mod contact_props;
mod drive;
pub mod report;
pub mod result;
pub mod run;
pub mod spec;
pub mod species;

pub use result::{BedCompaction, ContainerResult, HalvedPoint, PointResult};
pub use run::{prepare, run, run_at, sweep, PointOptions, Prepared};
pub use spec::{
    BoxSpec, ContainerScene, Direction, DriveMode, Lid, OutputSpec, PackingOptions, ParticleSpec,
    Reference, RigSpec, ShakePoint, ShakingSpec,
};
