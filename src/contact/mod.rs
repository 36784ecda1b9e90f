//! Contact mechanics (thesis chapter 5, sections 5.2–5.5, and section 6.2.3).
//!
//! A contact law here is a composition **normal × tangential** ([`law`]), each part with
//! its own per-contact state, and each reporting the work it dissipated in the step,
//! split into viscous and friction ([`law::Dissipation`]). The DEM engine runs every
//! contact through these laws.
//!
//! - [`law`]: the traits a law implements (normal part, tangential part, their static
//!   composition), the bodies a law may depend on, the dissipation report, and a
//!   standalone driver for one contact.
//! - [`hertz`]: Hertz normal force, contact radius, stiffness, eq 5-4..5-9; effective
//!   modulus and radius for sphere–sphere and sphere–plate (eq 5-5, 5-6).
//! - [`mindlin`]: Mindlin–Deresiewicz tangential force and stiffness (eq 5-14..5-17), with
//!   Masing unloading so micro-slip dissipates.
//! - [`linear`]: linear spring–dashpot normal law and incremental Coulomb shear spring
//!   (eq 6-2, 6-7, 6-8, 6-21, 6-29, 6-30) and their composition, the thesis's PFC contact
//!   and the DEM's law.
//! - [`damping`]: springs in series (eq 6-19, 6-20), effective mass (6-23), damping ratio ↔
//!   coefficient ↔ loss factor (eq 6-18, 6-22, 6-24..6-28).
//! - [`specimen`]: axial stiffness of a cylindrical specimen with shape factor (eq 5-19).
//! - [`viscoelastic`]: the Prony-series Hertz contact of the drop test (section 5.4), a
//!   hereditary integral (eq 3-1) with an exact exponential update per term; the same
//!   update as a DEM normal law ([`viscoelastic::PronyNormal`]).
//! - [`mixed`]: one law per species pair for beds of two species (sizes, materials).
//! - [`hertz_mindlin`]: Hertz normal × Mindlin tangential contacts for the DEM (eq 5-4,
//!   5-16 with a dashpot and Coulomb slip), with the grain's E and ν.
//!
//! Not here: neighbour search, contact detection and the rotation of shear springs into a
//! new tangent plane (the [`crate::dem`] engine's job); adhesion; plasticity.

pub mod damping;
pub mod hertz;
pub mod hertz_mindlin;
pub mod lanes;
pub mod law;
pub mod linear;
pub mod mindlin;
pub mod mixed;
pub mod specimen;
pub mod viscoelastic;

pub use hertz::{effective_modulus, effective_radius, Hertz};
pub use hertz_mindlin::{Grain, HertzMindlinLaw, HertzNormal, MindlinCoulomb};
pub use law::{Bodies, Composite, Contact, ContactLaw, Dissipation, NormalLaw, TangentialLaw};
pub use linear::{
    CoulombSpring, Damping, LinearContact, LinearLaw, LinearNormal, ShearSpring, TensionMode,
};
pub use mindlin::{Mindlin, MindlinSpring};
pub use specimen::{Cylinder, FreeArea};
pub use viscoelastic::{Pairing, PronyHertz, PronyHertzLaw, PronyNormal};
