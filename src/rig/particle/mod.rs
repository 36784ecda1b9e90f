//! The particle stiffness rig of section 5.5.1 (Figure 5.18) as a virtual instrument.
//!
//! # What it models
//! An electrodynamic shaker imposes a displacement `x_sh(t)` on a stinger (an axial spring
//! `k_st` with a small viscous loss `c_st`); the stinger drives the **upper plate**, the moving
//! mass `m_p` (70 g: plate, stinger rod, accelerometer) through a piezoelectric force
//! transducer. Below the plate sit the specimens: by default **three spheres** of 15.1 mm,
//! each its own pair of contacts (sphere–upper plate and sphere–lower plate, two contacts in
//! series), or one cylindrical validation specimen (Table 5.3). A **helical bias spring**
//! (19.77 N/mm) pushes the plate down and sets the static pre-compression of the specimens
//! (0.64 or 1.39 mm in Table 5.4): the scene gives the pre-compression, the rig works out the
//! bias-spring preload that holds it (static equilibrium, with the plate's weight).
//!
//! Equation of motion of the plate (z = total approach of the plates, down positive,
//! x = z − z₀ the dynamic displacement the laser reads):
//!
//! ```text
//! m_p z̈ = F_b0 − k_bs x + m_p g + F_ft − Σ_i f_i(z, ż) − F_fr(ż),
//! F_ft   = k_st (x_sh − x) + c_st (ẋ_sh − ẋ)           (force transducer reading)
//! ```
//!
//! so the force of eq 5-18, `F = F_ft − k_bs x − m_p ẍ`, is exactly the dynamic specimen force
//! plus rig friction. The rig never computes stiffness or loss factor itself: it writes the
//! sensor trace (`time_s, force_n, disp_m, accel_m_s2`, the bench format) and hands it to the
//! hysteresis-loop analyser of [`crate::signal`].
//!
//! # Specimen laws
//! - **Kelvin–Voigt spheres** (the Table 5.4 scenes): each contact is `k_c δ + c_c δ̇`,
//!   clamped at zero (a contact cannot pull), with `c_c = η k_c / ω` so that the loss factor
//!   at the test frequency is η. *Mapping of "the stiffness the particles were given":* the
//!   scene's `stiffness_per_particle_n_per_m` is the stiffness of **one sphere between the
//!   plates**, its two contacts in series (eq 6-19: `k_p = k_c/2` for identical contacts).
//!   Table 5.4 lists the **three-sphere total** (29.0 N/mm at 44 Hz, "three particles in
//!   parallel"), so its scenes give each sphere a third of it (9.67 N/mm; the thesis rounds to
//!   9.7 N/mm), and the analyser divides the measured total by the number of particles.
//! - **Hertz spheres**: each contact follows eq 5-4 with a Kelvin–Voigt material,
//!   `F = K (δ^{3/2} + τ d/dt δ^{3/2})`, `K = 4/3 E* √R*` (eq 5-4..5-6, rigid plates), with
//!   `τ = η/ω` so the small-amplitude loss factor about the pre-compression is η. The
//!   stiffness "given" is then the per-sphere tangent stiffness at the pre-compression: the
//!   contact tangent stiffness `2E*a` at δ₀/2 ([`crate::contact::Hertz::tangent_stiffness`]),
//!   two contacts in series (eq 6-19); eq 5-9's 2/3 of it is the average stiffness.
//! - **Cylinder** (Table 5.3): a Kelvin–Voigt specimen of stiffness eq 5-19,
//!   `k = E A/L (1 + 2 S²)`, `S` = loaded area / free lateral area, computed by
//!   [`crate::contact::Cylinder`] (free-area convention selectable, default inner + outer).
//!
//! # Sensors
//! Force transducer, laser displacement probe and accelerometer are sampled at 5 kHz
//! (settable) through [`crate::rig::sensors::SensorSpec`] (Gaussian noise as a fraction of each
//! channel's RMS value, ADC quantisation), seeded ChaCha noise. The default is 0.5 % noise
//! and a 12-bit ADC on every channel; set `noise_fraction = 0` and omit `adc_bits` for an
//! ideal instrument. The laser reads the dynamic displacement (zeroed at the static
//! position); the accelerometer reads the plate acceleration from the equation of motion at
//! the sample instant; the force transducer reads only the dynamic force (piezoelectric).
//!
//! # Integration
//! Classical fourth-order Runge–Kutta on the plate (and, when the spheres have mass, on each
//! sphere centre), with an integer number of sub-steps per sample chosen so that
//! `ω_max Δt ≤ 0.2` for the stiffest mode (RK4 is stable to 2.8) (plate on stinger, sphere on its contacts, the
//! regularised friction). The shaker amplitude ramps up smoothly over `ramp_cycles`
//! (`sin²` envelope, zero slope at the start) and the trace is recorded after
//! `settle_cycles` more cycles, as an oscilloscope capture would be; it holds `cycles + 1`
//! cycles so that the analyser finds `cycles` whole loops from its first upward crossing.
//!
//! # Error estimate
//! Every run is repeated at half the time step (same noise realisation: isolates the
//! integration error) and at twice the sample rate (sampling and noise); both differences are
//! reported beside the analyser's cycle-to-cycle spread.
//!
//! # Left out
//! The recess of the lower plate (treated as flat), bias-spring and stinger mass and
//! resonances, transverse and rocking motion of the plate, the accelerometer cable, sensor
//! phase errors and frequency response, and any frequency dependence of the particle
//! (a Kelvin–Voigt particle matches its loss factor only at the test frequency). Rig friction
//! is an optional Coulomb force on the plate guide, regularised as `F_r tanh(v/v_r)` with
//! `v_r` 1 % of the peak plate velocity.
//!
//! Files: [`spec`] (the scene and its checks), [`model`] (the rig's mechanics, the
//! integration and the sensors: [`simulate`]), [`run`](mod@run) (measurement through the loop
//! analyser and the error-estimate reruns), [`result`], [`report`] and `figures`
//! (Figures 5.22 and 5.23).

mod figures;
pub mod model;
pub mod report;
pub mod result;
pub mod run;
pub mod spec;

pub use model::{simulate, Given, RigTrace};
pub use result::ParticleRigResult;
pub use run::{loop_options, measure, run, Measurement, RigRun};
pub use spec::{
    default_sensor, AnalysisSpec, Excitation, ParticleRigScene, Reference, RigSpec, SensorsSpec,
    SpecimenSpec,
};
