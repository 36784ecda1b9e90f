//! The rig's mechanics: plate on stinger and bias spring, specimens between the plates
//! (Kelvin–Voigt or Hertz spheres, or a cylinder), optional rig friction; RK4 integration
//! with sub-steps; the sensors sampling the bench-format trace.

use super::spec::{ParticleRigScene, SensorsSpec, SpecimenSpec};
use crate::contact::damping::series;
use crate::contact::{Cylinder, Hertz};
use crate::error::{Error, Result};
use crate::signal::Trace;
use crate::units::STANDARD_GRAVITY_M_S2 as G;
use rand::SeedableRng;
use std::f64::consts::PI;

/// A contact (or specimen) law: force from approach and approach rate, never tensile.
#[derive(Debug, Clone, Copy)]
enum Law {
    /// `k δ + c δ̇`, clamped at zero.
    Linear { k: f64, c: f64 },
    /// `K (δ^{3/2} + τ · 3/2 δ^{1/2} δ̇)`, clamped at zero, zero for δ ≤ 0.
    Hertz { kh: f64, tau: f64 },
}

impl Law {
    fn force(&self, d: f64, dd: f64) -> f64 {
        match *self {
            Law::Linear { k, c } => (k * d + c * dd).max(0.0),
            Law::Hertz { kh, tau } => {
                if d <= 0.0 {
                    0.0
                } else {
                    let r = d.sqrt();
                    (kh * (d * r + tau * 1.5 * r * dd)).max(0.0)
                }
            }
        }
    }
    fn elastic(&self, d: f64) -> f64 {
        self.force(d, 0.0)
    }
    /// Tangent stiffness at approach d.
    fn tangent(&self, d: f64) -> f64 {
        match *self {
            Law::Linear { k, .. } => k,
            Law::Hertz { kh, .. } => 1.5 * kh * d.max(0.0).sqrt(),
        }
    }
    /// Small-amplitude damping coefficient at approach d.
    fn damping(&self, d: f64) -> f64 {
        match *self {
            Law::Linear { c, .. } => c,
            Law::Hertz { kh, tau } => 1.5 * kh * tau * d.max(0.0).sqrt(),
        }
    }
}

/// One element between the plates.
#[derive(Debug, Clone, Copy)]
enum Element {
    /// A sphere with identical upper and lower contacts; `mass` None = massless.
    Sphere { law: Law, mass: Option<f64> },
    /// A specimen acting directly between the plates.
    Direct { law: Law },
}

/// The assembled rig, ready to integrate.
#[derive(Debug, Clone)]
struct Model {
    m: f64,
    kbs: f64,
    kst: f64,
    cst: f64,
    z0: f64,
    /// Static sphere-centre displacements (massive spheres only; else 0).
    y0: Vec<f64>,
    fb0: f64,
    weight: f64,
    friction: f64,
    v_reg: f64,
    elements: Vec<Element>,
    omega: f64,
    shaker_amp: f64,
    t_ramp: f64,
    g: f64,
}

/// The stiffness and loss factor each specimen was given, as the rig built it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Given {
    /// Mean stiffness of one specimen between the plates (contacts in series), N/m.
    pub stiffness_per_particle_n_per_m: f64,
    /// Sum over all specimens, N/m.
    pub total_stiffness_n_per_m: f64,
    /// Loss factor at the test frequency.
    pub loss_factor: f64,
    /// Number of specimens.
    pub count: usize,
    /// True for spheres (eq 5-9 average applies), false for a cylinder.
    pub spheres: bool,
    /// Eq 5-19 shape factor (cylinder only).
    pub shape_factor: Option<f64>,
}

/// The simulated, sensed trace of one run and what went into it.
#[derive(Debug, Clone)]
pub struct RigTrace {
    /// The bench-format trace: `time_s, force_n, disp_m, accel_m_s2`.
    pub trace: Trace,
    /// The true (noise-free) corrected specimen force of eq 5-18 at the samples, N
    /// (cross-check only; the analyser never sees it).
    pub true_specimen_force_n: Vec<f64>,
    /// Shaker displacement amplitude used, m.
    pub shaker_amplitude_m: f64,
    /// Bias-spring preload holding the pre-compression, N.
    pub bias_preload_n: f64,
    /// Integration time step, s.
    pub dt_s: f64,
    /// What the specimens were given.
    pub given: Given,
}

fn build(scene: &ParticleRigScene) -> Result<(Model, Given)> {
    let r = &scene.rig;
    let omega = 2.0 * PI * scene.excitation.frequency_hz;
    let g = if r.gravity { G } else { 0.0 };
    let z0 = r.precompression_m;
    let (elements, given): (Vec<Element>, Given) = match &scene.specimen {
        SpecimenSpec::KelvinVoigt {
            count,
            stiffness_per_particle_n_per_m: kp,
            loss_factor: eta,
            stiffness_scale,
            sphere_mass_kg,
        } => {
            let scales = stiffness_scale.clone().unwrap_or_else(|| vec![1.0; *count]);
            let els: Vec<Element> = scales
                .iter()
                .map(|s| {
                    // two identical contacts in series: k_p = k_c / 2 (eq 6-19)
                    let kc = 2.0 * kp * s;
                    Element::Sphere {
                        law: Law::Linear {
                            k: kc,
                            c: eta * kc / omega,
                        },
                        mass: *sphere_mass_kg,
                    }
                })
                .collect();
            let total: f64 = scales.iter().map(|s| kp * s).sum();
            (
                els,
                Given {
                    stiffness_per_particle_n_per_m: total / *count as f64,
                    total_stiffness_n_per_m: total,
                    loss_factor: *eta,
                    count: *count,
                    spheres: true,
                    shape_factor: None,
                },
            )
        }
        SpecimenSpec::Hertz {
            count,
            diameter_m,
            youngs_modulus_pa,
            poisson_ratio,
            loss_factor: eta,
            sphere_mass_kg,
        } => {
            // eq 5-5 with rigid plates, eq 5-6 with a flat plate (R2 → ∞)
            let h = Hertz::sphere_plate(
                diameter_m / 2.0,
                *youngs_modulus_pa,
                *poisson_ratio,
                f64::INFINITY,
                0.0,
            )?;
            let kh = 4.0 / 3.0 * h.e_star_pa * h.r_star_m.sqrt(); // eq 5-4
            let law = Law::Hertz {
                kh,
                tau: eta / omega,
            };
            // each contact at half the approach (massless, symmetric): the contact tangent
            // stiffness 2E*a, two contacts in series (eq 6-19) → half of it.
            let kp = series(h.tangent_stiffness(z0 / 2.0), h.tangent_stiffness(z0 / 2.0));
            (
                vec![
                    Element::Sphere {
                        law,
                        mass: *sphere_mass_kg
                    };
                    *count
                ],
                Given {
                    stiffness_per_particle_n_per_m: kp,
                    total_stiffness_n_per_m: kp * *count as f64,
                    loss_factor: *eta,
                    count: *count,
                    spheres: true,
                    shape_factor: None,
                },
            )
        }
        SpecimenSpec::Cylinder {
            length_m,
            inner_diameter_m,
            outer_diameter_m,
            youngs_modulus_pa,
            loss_factor: eta,
            free_area,
        } => {
            // eq 5-19 through the contact module
            let cyl = Cylinder::new(*length_m, *inner_diameter_m, *outer_diameter_m)?;
            let k = cyl.stiffness(*youngs_modulus_pa, *free_area);
            let s = cyl.shape_factor(*free_area);
            (
                vec![Element::Direct {
                    law: Law::Linear {
                        k,
                        c: eta * k / omega,
                    },
                }],
                Given {
                    stiffness_per_particle_n_per_m: k,
                    total_stiffness_n_per_m: k,
                    loss_factor: *eta,
                    count: 1,
                    spheres: false,
                    shape_factor: Some(s),
                },
            )
        }
    };
    // Static equilibrium at the pre-compression: sphere centres (massive spheres carry
    // their weight on the lower contact), then the bias preload.
    let mut y0 = Vec::with_capacity(elements.len());
    let mut static_force = 0.0;
    for el in &elements {
        match *el {
            Element::Sphere { law, mass } => {
                let ms = mass.unwrap_or(0.0);
                // f(z0 − y) + ms g = f(y), y in [0, z0 + …]; bisection on the monotone residual
                let res = |y: f64| law.elastic(z0 - y) + ms * g - law.elastic(y);
                let (mut lo, mut hi) = (0.0, z0);
                while res(hi) > 0.0 && hi < 1.0 {
                    hi *= 2.0;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if res(mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let y = 0.5 * (lo + hi);
                y0.push(if mass.is_some() { y } else { z0 / 2.0 });
                static_force += law.elastic(z0 - y);
            }
            Element::Direct { law } => {
                y0.push(0.0);
                static_force += law.elastic(z0);
            }
        }
    }
    let weight = r.moving_mass_kg * g;
    let fb0 = static_force - weight;
    if fb0 < 0.0 {
        return Err(Error::Invalid(format!(
            "the plate's weight ({weight:.4} N) alone compresses the specimens beyond the \
             requested pre-compression ({z0} m, {static_force:.4} N): the bias spring cannot pull"
        )));
    }
    let m = r.moving_mass_kg;
    let kst = r.stinger_stiffness_n_per_m;
    let cst = 2.0 * r.stinger_damping_ratio * (kst * m).sqrt();
    // Linearised specimen stiffness and damping for the transfer function.
    let (mut kt, mut ct) = (0.0, 0.0);
    for el in &elements {
        match *el {
            Element::Sphere { law, .. } => {
                kt += law.tangent(z0 / 2.0) / 2.0;
                ct += law.damping(z0 / 2.0) / 2.0;
            }
            Element::Direct { law } => {
                kt += law.tangent(z0);
                ct += law.damping(z0);
            }
        }
    }
    let ex = &scene.excitation;
    // plate/shaker = (k_st + iωc_st) / (k_st + iωc_st + k_t + k_bs − mω² + iωc_t)
    let (nr, ni) = (kst, omega * cst);
    let (dr, di) = (
        kst + kt + r.bias_spring_n_per_m - m * omega * omega,
        omega * (cst + ct),
    );
    let ratio = ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt();
    let shaker_amp = match (ex.plate_amplitude_m, ex.shaker_amplitude_m) {
        (Some(x), _) => x / ratio,
        (None, Some(a)) => a,
        (None, None) => unreachable!("validated"),
    };
    let plate_amp = shaker_amp * ratio;
    Ok((
        Model {
            m,
            kbs: r.bias_spring_n_per_m,
            kst,
            cst,
            z0,
            y0,
            fb0,
            weight,
            friction: r.rig_friction_n,
            v_reg: 0.01 * omega * plate_amp,
            elements,
            omega,
            shaker_amp,
            t_ramp: ex.ramp_cycles / ex.frequency_hz,
            g,
        },
        given,
    ))
}

impl Model {
    /// Shaker displacement and velocity at time t.
    fn shaker(&self, t: f64) -> (f64, f64) {
        let w = self.omega;
        let (s, c) = (w * t).sin_cos();
        if t < self.t_ramp {
            let a = PI / (2.0 * self.t_ramp);
            let r = (a * t).sin().powi(2);
            let dr = a * (2.0 * a * t).sin();
            (
                self.shaker_amp * r * s,
                self.shaker_amp * (dr * s + r * w * c),
            )
        } else {
            (self.shaker_amp * s, self.shaker_amp * w * c)
        }
    }

    /// Highest angular frequency of the linearised system (for the time step).
    fn omega_max(&self) -> f64 {
        let mut k = self.kst + self.kbs;
        let mut w2: f64 = 0.0;
        for el in &self.elements {
            match *el {
                Element::Sphere { law, mass } => {
                    let kc = law.tangent(self.z0 / 2.0).max(law.tangent(self.z0));
                    k += kc / 2.0;
                    if let Some(ms) = mass {
                        w2 = w2.max(2.0 * kc / ms);
                        let cc = law.damping(self.z0);
                        w2 = w2.max((2.0 * cc / ms).powi(2));
                    }
                }
                Element::Direct { law } => k += law.tangent(self.z0),
            }
        }
        w2 = w2.max(k / self.m);
        if self.friction > 0.0 && self.v_reg > 0.0 {
            w2 = w2.max((self.friction / self.v_reg / self.m).powi(2));
        }
        w2.sqrt().max(self.omega)
    }

    /// State layout: [z, ż, y_1, ẏ_1, …] (sphere DOFs only for massive spheres, in order).
    fn initial_state(&self) -> Vec<f64> {
        let mut s = vec![self.z0, 0.0];
        for (el, y) in self.elements.iter().zip(&self.y0) {
            if let Element::Sphere { mass: Some(_), .. } = el {
                s.push(*y);
                s.push(0.0);
            }
        }
        s
    }

    /// Specimen force on the plate and the derivative of the state.
    /// Returns (Σ f on plate, transducer force).
    fn deriv(&self, t: f64, s: &[f64], ds: &mut [f64]) -> (f64, f64) {
        let (z, v) = (s[0], s[1]);
        let x = z - self.z0;
        let (xs, vs) = self.shaker(t);
        let fft = self.kst * (xs - x) + self.cst * (vs - v);
        let mut fsum = 0.0;
        let mut k = 2;
        for el in &self.elements {
            match *el {
                Element::Sphere { law, mass: None } => {
                    fsum += law.force(z / 2.0, v / 2.0);
                }
                Element::Sphere {
                    law,
                    mass: Some(ms),
                } => {
                    let (y, vy) = (s[k], s[k + 1]);
                    let fu = law.force(z - y, v - vy);
                    let fl = law.force(y, vy);
                    fsum += fu;
                    ds[k] = vy;
                    ds[k + 1] = (fu - fl) / ms + self.g;
                    k += 2;
                }
                Element::Direct { law } => fsum += law.force(z, v),
            }
        }
        let ffr = if self.friction > 0.0 {
            self.friction * (v / self.v_reg).tanh()
        } else {
            0.0
        };
        ds[0] = v;
        ds[1] = (self.fb0 - self.kbs * x + self.weight + fft - fsum - ffr) / self.m;
        (fsum, fft)
    }
}

/// Simulate the rig and sense it: the bench-format trace of the recorded cycles.
///
/// `substep_factor` multiplies the automatically chosen number of integration sub-steps
/// per sample (1 = normal, 2 = the time-step halving run).
pub fn simulate(
    scene: &ParticleRigScene,
    sensors: &SensorsSpec,
    substep_factor: usize,
) -> Result<RigTrace> {
    let (model, given) = build(scene)?;
    let ex = &scene.excitation;
    let fs = sensors.sample_rate_hz;
    let wmax = model.omega_max();
    let base = ((wmax / fs) / scene.integration.omega_dt).ceil().max(1.0) as usize;
    let sub = base * substep_factor.max(1);
    let dt = 1.0 / (fs * sub as f64);
    let t_start = (ex.ramp_cycles + ex.settle_cycles) / ex.frequency_hz;
    let n_skip = (t_start * fs).ceil() as usize;
    // one cycle more than asked: the analyser starts at the first upward crossing, so it
    // then finds `cycles` whole loops whatever the phase at the start of the record
    let n_rec = ((ex.cycles + 1.0) / ex.frequency_hz * fs).floor() as usize + 1;
    let total_steps = (n_skip + n_rec) as f64 * sub as f64;
    if total_steps > 5e8 {
        return Err(Error::Invalid(format!(
            "the run needs {total_steps:.3e} integration steps (limit 5e8): the stiffest \
             mode ({wmax:.4e} rad/s) is far above the sample rate"
        )));
    }
    let n = model.initial_state().len();
    let mut s = model.initial_state();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut time = Vec::with_capacity(n_rec);
    let mut force = Vec::with_capacity(n_rec);
    let mut disp = Vec::with_capacity(n_rec);
    let mut accel = Vec::with_capacity(n_rec);
    let mut truef = Vec::with_capacity(n_rec);
    let static_sum: f64 = model.fb0 + model.weight;
    for i in 0..(n_skip + n_rec) {
        let t0 = i as f64 / fs;
        if i >= n_skip {
            let (fsum, fft) = model.deriv(t0, &s, &mut k1);
            if !(s.iter().all(|v| v.is_finite()) && fsum.is_finite()) {
                return Err(Error::Simulation {
                    time_s: t0,
                    particle: None,
                    message: "non-finite plate state".into(),
                });
            }
            time.push((i - n_skip) as f64 / fs);
            force.push(fft);
            disp.push(s[0] - model.z0);
            accel.push(k1[1]);
            let ffr = if model.friction > 0.0 {
                model.friction * (s[1] / model.v_reg).tanh()
            } else {
                0.0
            };
            truef.push(fsum - static_sum + ffr);
        }
        if i + 1 == n_skip + n_rec {
            break;
        }
        for j in 0..sub {
            let t = t0 + j as f64 * dt;
            model.deriv(t, &s, &mut k1);
            for q in 0..n {
                tmp[q] = s[q] + 0.5 * dt * k1[q];
            }
            model.deriv(t + 0.5 * dt, &tmp, &mut k2);
            for q in 0..n {
                tmp[q] = s[q] + 0.5 * dt * k2[q];
            }
            model.deriv(t + 0.5 * dt, &tmp, &mut k3);
            for q in 0..n {
                tmp[q] = s[q] + dt * k3[q];
            }
            model.deriv(t + dt, &tmp, &mut k4);
            for q in 0..n {
                s[q] += dt / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
            }
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(sensors.seed);
    sensors.force.apply(&mut force, &mut rng);
    sensors.disp.apply(&mut disp, &mut rng);
    sensors.accel.apply(&mut accel, &mut rng);
    let mut trace = Trace::new(time);
    trace.set_channel("force_n", force)?;
    trace.set_channel("disp_m", disp)?;
    trace.set_channel("accel_m_s2", accel)?;
    Ok(RigTrace {
        trace,
        true_specimen_force_n: truef,
        shaker_amplitude_m: model.shaker_amp,
        bias_preload_n: model.fb0,
        dt_s: dt,
        given,
    })
}
