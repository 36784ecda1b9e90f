//! Drop test (thesis section 5.4, Tables 5.1 and 5.2): a viscoelastic sphere falls on a
//! rigid plate; the contact is the Prony-series Hertz contact
//! ([`crate::contact::PronyHertz`]); a 1000 fps camera model ([`crate::rig::camera`])
//! tracks the sphere and estimates its velocities before and after impact, as the thesis's
//! high-speed camera did.
//!
//! Motion: one vertical degree of freedom (the thesis's FE constrained the sphere to move
//! normal to the plate), gravity, centred-difference (leapfrog) integration (eq 6-12..6-16).
//! The sphere's body is rigid apart from the contact (its first vibration mode is far above
//! the contact frequency). The plate is rigid (steel under an elastomer: E ratio ~ 10⁴).
//!
//! Error estimates: the run is repeated at half the time step (the difference is the
//! time-step error), the camera estimate is repeated over frame phases (its spread is the
//! camera error), and the contact's energy ledger is closed against the sphere's loss of
//! kinetic energy.
//!
//! Left out: sphere vibration, air drag, rotation, plate compliance, temperature rise.

//!
//! Files: this module (the model, [`Drop::simulate`], and the camera, [`Drop::film`]),
//! [`spec`] (the scene's sections), [`run`](mod@run) (the virtual experiment: simulation, time-step
//! halving, camera, time-step study, outputs), [`result`] and [`report`].

pub mod report;
pub mod result;
pub mod run;
pub mod spec;

pub use result::{DropResult, TimeStepRow};
pub use run::run;
pub use spec::{ImpactSpec, IntegrationSpec, SphereSpec, ThesisSpec};

use crate::contact::{Pairing, PronyHertz};
use crate::error::{Error, Result};
use crate::material::prony::PronySeries;
use crate::rig::camera::{CameraEstimate, CameraSpec};

/// The physical drop: sphere, material, impact speed, integration.
#[derive(Debug, Clone, PartialEq)]
pub struct Drop {
    /// Sphere radius (m).
    pub radius_m: f64,
    /// Sphere mass (kg).
    pub mass_kg: f64,
    /// Poisson ratio (constant in time).
    pub poisson_ratio: f64,
    /// The material's Prony series with its instantaneous modulus.
    pub series: PronySeries,
    /// Speed at first touch (m/s, positive).
    pub impact_velocity_m_s: f64,
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
    /// Free flight observed before the impact (s).
    pub observe_before_s: f64,
    /// Free flight observed after the sphere leaves the plate (s).
    pub observe_after_s: f64,
}

/// What one simulated drop gives.
#[derive(Debug, Clone, PartialEq)]
pub struct DropRun {
    /// Time step used (s).
    pub time_step_s: f64,
    /// Speed at first touch, from the simulation (m/s).
    pub impact_velocity_m_s: f64,
    /// Speed when the contact force returns to zero and the sphere leaves (m/s).
    pub rebound_velocity_m_s: f64,
    /// Contact duration (s).
    pub contact_duration_s: f64,
    /// Largest overlap (m).
    pub peak_overlap_m: f64,
    /// Largest contact force (N).
    pub peak_force_n: f64,
    /// Work dissipated by the contact over the impact (J).
    pub contact_dissipated_j: f64,
    /// Mechanical energy the sphere lost over the impact (kinetic + gravitational) (J).
    pub sphere_energy_loss_j: f64,
    /// Number of time steps.
    pub steps: usize,
    /// Recorded trajectory (time s, equator height m, velocity m/s, force N), decimated.
    pub trajectory: Vec<[f64; 4]>,
}

impl DropRun {
    /// Height of the sphere's equator at time `t` by linear interpolation of the record.
    pub fn height_at(&self, t: f64) -> f64 {
        let tr = &self.trajectory;
        if tr.is_empty() {
            return f64::NAN;
        }
        let i = tr.partition_point(|p| p[0] < t);
        if i == 0 {
            return tr[0][1];
        }
        if i >= tr.len() {
            return tr[tr.len() - 1][1];
        }
        let (a, b) = (tr[i - 1], tr[i]);
        let w = if b[0] > a[0] {
            (t - a[0]) / (b[0] - a[0])
        } else {
            0.0
        };
        a[1] + w * (b[1] - a[1])
    }

    /// Relative closure of the energy ledger |W_contact − ΔE_sphere| / ΔE_sphere.
    pub fn ledger_closure(&self) -> f64 {
        (self.contact_dissipated_j - self.sphere_energy_loss_j).abs()
            / self.sphere_energy_loss_j.abs()
    }
}

impl Drop {
    /// Effective incremental contact stiffness at the peak of an elastic impact, used for
    /// the stability limit of the explicit integration at step `dt`.
    fn stable_time_step(&self, dt: f64) -> f64 {
        let e_inf = self.series.e_inf();
        let k_mod: f64 = e_inf
            + self
                .series
                .arms()
                .iter()
                .map(|&(e, tau)| {
                    let x = dt / tau;
                    e * (-(-x).exp_m1()) / x
                })
                .sum::<f64>();
        let nu = self.poisson_ratio;
        let e_star = k_mod / (1.0 - nu * nu);
        let v = self.impact_velocity_m_s;
        // Elastic Hertz peak approach for this modulus: (15 m v² / (16 E* √R))^{2/5}.
        let d_max =
            (15.0 * self.mass_kg * v * v / (16.0 * e_star * self.radius_m.sqrt())).powf(0.4);
        let k = 1.5 * 4.0 / 3.0 * e_star * self.radius_m.sqrt() * d_max.sqrt();
        2.0 * (self.mass_kg / k).sqrt()
    }

    /// Simulate the drop at time step `dt_s`.
    pub fn simulate(&self, dt_s: f64) -> Result<DropRun> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(Error::Invalid(format!(
                "drop test: time step must be positive, got {dt_s} s"
            )));
        }
        let limit = 0.8 * self.stable_time_step(dt_s);
        if dt_s > limit {
            return Err(Error::Invalid(format!(
                "drop test: time step {dt_s:.3e} s is above the stable limit {limit:.3e} s \
                 (0.8 × 2/ω of the contact at this step); use a smaller time step"
            )));
        }
        let g = self.gravity_m_s2;
        let r = self.radius_m;
        let m = self.mass_kg;
        let v_imp = self.impact_velocity_m_s;
        let tb = self.observe_before_s;
        if v_imp - g * tb <= 0.0 {
            return Err(Error::Invalid(format!(
                "drop test: with impact speed {v_imp} m/s the sphere cannot have been falling for \
                 {tb} s; shorten observe_before_s"
            )));
        }
        let mut contact = PronyHertz::from_series(
            &self.series,
            self.poisson_ratio,
            r,
            Pairing::SphereRigidPlate,
        )?;
        // Start tb before impact on the ballistic path (height y = equator above plate).
        let mut y = r + v_imp * tb - 0.5 * g * tb * tb;
        let v0 = -(v_imp - g * tb);
        // Leapfrog: v at half steps; v_{-1/2} = v_0 − a_0 dt/2 with a_0 = −g.
        let mut v_half = v0 + 0.5 * g * dt_s;
        let record_every = ((1e-6 / dt_s).round() as usize).max(1);
        let mut traj = Vec::new();
        let mut t = 0.0;
        let mut n = 0usize;
        let mut touched_at: Option<(f64, f64)> = None; // (time, speed at touch)
        let mut left: Option<(f64, f64, f64)> = None; // (time, velocity, height)
        let mut peak_overlap: f64 = 0.0;
        let mut peak_force: f64 = 0.0;
        let mut diss = 0.0;
        let mut y_prev = y;
        let mut v_prev_half = v_half;
        let max_steps = ((tb + self.observe_after_s + 0.1) / dt_s) as usize + 10;
        loop {
            let overlap = r - y;
            let s = contact.step(overlap, dt_s);
            let f = s.force_n;
            if !f.is_finite() {
                return Err(Error::Simulation {
                    time_s: t,
                    particle: Some(0),
                    message: "non-finite contact force".into(),
                });
            }
            if touched_at.is_none() && overlap > 0.0 {
                // Interpolate the crossing of y = r within the last step.
                let w = (y_prev - r) / (y_prev - y);
                let tc = t - dt_s + w * dt_s;
                let vc = v_prev_half - g * (w - 0.5) * dt_s;
                touched_at = Some((tc, -vc));
            }
            if touched_at.is_some() && left.is_none() {
                diss += s.dissipated_j;
                peak_overlap = peak_overlap.max(overlap);
                peak_force = peak_force.max(f);
                if !s.touching && n > 0 && peak_force > 0.0 {
                    // Contact over: velocity at this instant (mean of the half steps).
                    let v_now = v_half - 0.5 * (f / m - g) * dt_s;
                    left = Some((t, v_now, y));
                }
            }
            let vel = if n == 0 {
                v0
            } else {
                v_half + 0.5 * (f / m - g) * dt_s
            };
            if n.is_multiple_of(record_every) {
                traj.push([t, y, vel, f]);
            }
            if let Some((tl, _, _)) = left {
                if t >= tl + self.observe_after_s {
                    break;
                }
            }
            n += 1;
            if n > max_steps {
                return Err(Error::Simulation {
                    time_s: t,
                    particle: Some(0),
                    message:
                        "the sphere did not leave the plate within the simulated time (no rebound)"
                            .into(),
                });
            }
            // Kick and drift (eq 6-14, 6-16).
            v_prev_half = v_half;
            v_half += (f / m - g) * dt_s;
            y_prev = y;
            y += v_half * dt_s;
            t += dt_s;
        }
        let (tc, vin) = touched_at.ok_or_else(|| {
            Error::Invalid("drop test: the sphere never reached the plate".into())
        })?;
        let (tl, vout, yl) = left.ok_or_else(|| Error::Invalid("drop test: no rebound".into()))?;
        let e_loss = 0.5 * m * (vin * vin - vout * vout) + m * g * (r - yl);
        Ok(DropRun {
            time_step_s: dt_s,
            impact_velocity_m_s: vin,
            rebound_velocity_m_s: vout,
            contact_duration_s: tl - tc,
            peak_overlap_m: peak_overlap,
            peak_force_n: peak_force,
            contact_dissipated_j: diss,
            sphere_energy_loss_j: e_loss,
            steps: n,
            trajectory: traj,
        })
    }

    /// The camera's estimates over `camera.phase_trials` frame phases: (mean, spread
    /// (max − min)/2) for impact and rebound speeds.
    pub fn film(
        &self,
        run: &DropRun,
        camera: &CameraSpec,
    ) -> Result<(CameraEstimate, CameraEstimate)> {
        let t_end = run.trajectory.last().map(|p| p[0]).unwrap_or(0.0);
        let period = 1.0 / camera.frame_rate_hz;
        let mut ests = Vec::new();
        for k in 0..camera.phase_trials {
            let t0 = period * k as f64 / camera.phase_trials as f64;
            let times = camera.frame_times(t0, t_end);
            let y_true: Vec<f64> = times.iter().map(|&t| run.height_at(t)).collect();
            let meas = camera.measure(&y_true, k as u64);
            let frames: Vec<(f64, f64)> = times.into_iter().zip(meas).collect();
            ests.push(camera.estimate(&frames, self.radius_m, self.gravity_m_s2)?);
        }
        let stat = |f: &dyn Fn(&CameraEstimate) -> f64| {
            let v: Vec<f64> = ests.iter().map(f).collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            (mean, 0.5 * (hi - lo))
        };
        let (im, is) = stat(&|e| e.impact_velocity_m_s);
        let (rm, rs) = stat(&|e| e.rebound_velocity_m_s);
        Ok((
            CameraEstimate {
                impact_velocity_m_s: im,
                rebound_velocity_m_s: rm,
            },
            CameraEstimate {
                impact_velocity_m_s: is,
                rebound_velocity_m_s: rs,
            },
        ))
    }
}
