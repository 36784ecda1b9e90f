//! The energy ledger (the energy balance behind the thesis's dissipated power, sections 6.3
//! and 7.2): cumulative dissipation and wall work plus the current mechanical energy, and
//! its closure residual.
//!
//! Every dissipation line is what the contact laws report ([`crate::contact::law`]): the
//! work they know at the force pass (friction) and the work of the dashpot forces they
//! return, booked here at the mid-step velocity.
//!
//! Definitions (all in J):
//! - friction: Σ over sliding contact-steps of Δs · ½(F_s,ₙ₋₁ + F_s,lim), the slip increment
//!   Δs = (F_s* − F_s,lim)/k_s times the mean stored shear force across the slip (eq 6-29,
//!   6-30): the elastic energy the slip releases, including the slide-back to zero of a
//!   contact that opens ([`crate::contact::linear`]);
//! - normal / shear viscous: the work absorbed by the dashpots, −Σ F_d · v̄ Δt, at the leapfrog
//!   mid-step velocity v̄ₙ = (vₙ₋½ + vₙ₊½)/2 (when the normal clamp acts, the dashpot force is
//!   whatever cancels the spring, so the clamped spring energy is booked here);
//! - wall work: Σ F_wall→particles · V̄_box Δt with V̄_box = (Xₙ₊₁ − Xₙ₋₁)/(2Δt);
//! - kinetic energies at the half step (vₙ₊½, ωₙ₊½), gravitational energy at the mid
//!   position (xₙ + xₙ₊₁)/2 — the pair for which ΔKE = Σ F·v̄ Δt is exact for leapfrog;
//! - stored spring energy summed over touching contacts, in the staggered form the leapfrog
//!   needs, ½k_nδₙ₋₁δₙ + F_s,ₙ·F_s,ₙ₋₁/(2k_s) (the state functions ½k_nδ² + |F_s|²/(2k_s)
//!   right after [`crate::dem::World::reset_ledger`]).
//!
//! Closure residual = Δ(KE + PE + spring) − W_walls + dissipated. With these definitions
//! the spring and slip terms telescope exactly; what is left comes from contacts closing
//! and opening between steps and from the turning tangent plane, and shrinks with the
//! time step (about as Δt² on the μ = 100 test bed, `tests/dem_engine.rs`).

use serde::Serialize;

/// Current energies (a state) and cumulative works since the last [`Ledger::reset`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Ledger {
    /// Simulation time of the entry, s.
    pub time_s: f64,
    /// Cumulative friction dissipation, J.
    pub friction_j: f64,
    /// Cumulative normal viscous dissipation, J.
    pub viscous_normal_j: f64,
    /// Cumulative shear viscous dissipation, J.
    pub viscous_shear_j: f64,
    /// Cumulative numerical (local) damping loss, J — non-zero only while packing.
    pub local_damping_j: f64,
    /// Cumulative work done by the walls on the particles, J.
    pub wall_work_j: f64,
    /// Translational kinetic energy, J.
    pub kinetic_translational_j: f64,
    /// Rotational kinetic energy, J.
    pub kinetic_rotational_j: f64,
    /// Gravitational potential energy, J (absolute, relative to z = 0 of the box frame origin).
    pub gravitational_j: f64,
    /// Stored normal spring energy, J.
    pub spring_normal_j: f64,
    /// Stored shear spring energy, J.
    pub spring_shear_j: f64,
    /// Mechanical energy at the last reset, J.
    pub reference_energy_j: f64,
}

impl Ledger {
    /// Mechanical energy now: kinetic + gravitational + stored spring.
    pub fn mechanical_j(&self) -> f64 {
        self.kinetic_translational_j
            + self.kinetic_rotational_j
            + self.gravitational_j
            + self.spring_normal_j
            + self.spring_shear_j
    }
    /// Total dissipated energy (friction + viscous + local damping), J.
    pub fn dissipated_j(&self) -> f64 {
        self.friction_j + self.viscous_normal_j + self.viscous_shear_j + self.local_damping_j
    }
    /// Viscous part (normal + shear), J.
    pub fn viscous_j(&self) -> f64 {
        self.viscous_normal_j + self.viscous_shear_j
    }
    /// Closure residual, J: Δ(mechanical) − wall work + dissipated (zero for an exact ledger).
    pub fn residual_j(&self) -> f64 {
        self.mechanical_j() - self.reference_energy_j - self.wall_work_j + self.dissipated_j()
    }
    /// |residual| / dissipated (the figure the acceptance criterion bounds). A bed that
    /// dissipates (almost) nothing — elastic and frictionless, or not sliding — makes that
    /// ratio meaningless (0/0, or a rounding residual over 1e-16 J): when the dissipated
    /// energy is below a millionth of the energy the bed moved (|wall work|, or its kinetic
    /// and spring energy if larger), the residual is taken relative to the energy moved —
    /// the energy drift. NaN only if nothing moved at all.
    pub fn relative_closure_error(&self) -> f64 {
        let d = self.dissipated_j();
        let moved = self.wall_work_j.abs().max(
            self.kinetic_translational_j
                + self.kinetic_rotational_j
                + self.spring_normal_j
                + self.spring_shear_j,
        );
        if d > 1e-6 * moved {
            self.residual_j().abs() / d
        } else {
            self.residual_j().abs() / moved
        }
    }
    /// Zero the cumulative works and take the current mechanical energy as the reference.
    pub fn reset(&mut self) {
        self.friction_j = 0.0;
        self.viscous_normal_j = 0.0;
        self.viscous_shear_j = 0.0;
        self.local_damping_j = 0.0;
        self.wall_work_j = 0.0;
        self.reference_energy_j = self.mechanical_j();
    }
}
