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

use crate::contact::{Pairing, PronyHertz};
use crate::error::{Error, InputError, Result};
use crate::material::prony::PronySeries;
use crate::report::{Report, Stopwatch};
use crate::rig::camera::{CameraEstimate, CameraSpec};
use crate::rig::scene::RunOptions;
use serde::Deserialize;
use serde_json::json;
use std::path::{Path, PathBuf};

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
pub struct DropResult {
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

impl DropResult {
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
    pub fn simulate(&self, dt_s: f64) -> Result<DropResult> {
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
        Ok(DropResult {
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
        run: &DropResult,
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

// ---------------------------------------------------------------------------------------
// Scene file

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Scene {
    #[allow(dead_code)]
    kind: String,
    #[serde(default)]
    title: Option<String>,
    sphere: SphereSpec,
    material: MaterialSpec,
    impact: ImpactSpec,
    #[serde(default)]
    integration: IntegrationSpec,
    #[serde(default)]
    camera: CameraSpec,
    #[serde(default)]
    thesis: Option<ThesisSpec>,
    #[serde(default)]
    output_dir: Option<PathBuf>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereSpec {
    diameter_m: f64,
    mass_kg: f64,
    #[serde(default = "default_nu")]
    poisson_ratio: f64,
}

fn default_nu() -> f64 {
    0.4
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialSpec {
    /// Only a label: the series must already be the one for this temperature.
    temperature_c: f64,
    prony_csv: PathBuf,
    instantaneous_modulus_pa: f64,
    #[serde(default)]
    instantaneous_modulus_source: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImpactSpec {
    velocity_m_s: f64,
    #[serde(default = "default_g")]
    gravity_m_s2: f64,
    #[serde(default = "default_observe")]
    observe_before_s: f64,
    #[serde(default = "default_observe")]
    observe_after_s: f64,
}

fn default_g() -> f64 {
    9.81
}
fn default_observe() -> f64 {
    0.010
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegrationSpec {
    #[serde(default = "default_dt")]
    time_step_s: f64,
    /// Optional time-step study (Table 5.1): each step is run and tabulated.
    #[serde(default)]
    time_step_study_s: Vec<f64>,
}

fn default_dt() -> f64 {
    1e-6
}

impl Default for IntegrationSpec {
    fn default() -> Self {
        Self {
            time_step_s: default_dt(),
            time_step_study_s: Vec::new(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThesisSpec {
    #[serde(default)]
    experiment_rebound_m_s: Option<f64>,
    #[serde(default)]
    fe_rebound_15c_m_s: Option<f64>,
    #[serde(default)]
    fe_rebound_20c_m_s: Option<f64>,
    /// Table 5.1 rows: (step-size label as printed, rebound m/s).
    #[serde(default)]
    time_step_study: Vec<(f64, f64)>,
}

/// 1-based line of the first `key =` in the scene text (for value errors).
fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .map(|r| r.trim_start().starts_with('='))
                .unwrap_or(false)
        })
        .map(|i| i + 1)
}

fn bad(path: &Path, text: &str, field: &str, msg: impl Into<String>) -> Error {
    let mut e = InputError::new(path, msg).field(field);
    if let Some(l) = line_of(text, field) {
        e = e.at_line(l);
    }
    e.into()
}

fn positive(path: &Path, text: &str, field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(
            path,
            text,
            field,
            format!("must be a positive finite number, got {v}"),
        ))
    }
}

/// Build the drop from a scene file's text.
fn build(path: &Path, text: &str) -> Result<(Scene, Drop)> {
    let sc: Scene = crate::rig::scene::from_toml(path, text)?;
    positive(path, text, "diameter_m", sc.sphere.diameter_m)?;
    positive(path, text, "mass_kg", sc.sphere.mass_kg)?;
    let nu = sc.sphere.poisson_ratio;
    if !(nu > -1.0 && nu < 0.5) {
        return Err(bad(
            path,
            text,
            "poisson_ratio",
            format!("must lie in (−1, 0.5), got {nu}"),
        ));
    }
    positive(
        path,
        text,
        "instantaneous_modulus_pa",
        sc.material.instantaneous_modulus_pa,
    )?;
    positive(path, text, "velocity_m_s", sc.impact.velocity_m_s)?;
    positive(path, text, "gravity_m_s2", sc.impact.gravity_m_s2)?;
    positive(path, text, "observe_before_s", sc.impact.observe_before_s)?;
    positive(path, text, "observe_after_s", sc.impact.observe_after_s)?;
    positive(path, text, "time_step_s", sc.integration.time_step_s)?;
    for &dt in &sc.integration.time_step_study_s {
        positive(path, text, "time_step_study_s", dt)?;
    }
    if !sc.material.temperature_c.is_finite() || sc.material.temperature_c < -273.15 {
        return Err(bad(
            path,
            text,
            "temperature_c",
            "must be a temperature above absolute zero",
        ));
    }
    if let Err((field, msg)) = sc.camera.validate() {
        return Err(bad(path, text, field, msg));
    }
    let csv = if sc.material.prony_csv.is_absolute() {
        sc.material.prony_csv.clone()
    } else {
        path.parent()
            .unwrap_or(Path::new("."))
            .join(&sc.material.prony_csv)
    };
    let terms = crate::material::prony::read_relative_terms(&csv)?;
    let series = PronySeries::new(sc.material.instantaneous_modulus_pa, terms)
        .map_err(|e| bad(path, text, "prony_csv", e.to_string()))?;
    let drop = Drop {
        radius_m: sc.sphere.diameter_m / 2.0,
        mass_kg: sc.sphere.mass_kg,
        poisson_ratio: nu,
        series,
        impact_velocity_m_s: sc.impact.velocity_m_s,
        gravity_m_s2: sc.impact.gravity_m_s2,
        observe_before_s: sc.impact.observe_before_s,
        observe_after_s: sc.impact.observe_after_s,
    };
    Ok((sc, drop))
}

/// Run a `kind = "drop-test"` scene.
pub fn run_scene(path: &Path, text: &str, opts: &RunOptions) -> Result<Report> {
    let clock = Stopwatch::start();
    let (sc, drop) = build(path, text)?;
    let dt = sc.integration.time_step_s;
    let run = drop.simulate(dt)?;
    // Time-step halving is cheap here, so it is always done (--halve-dt changes nothing).
    let half = drop.simulate(dt / 2.0)?;
    let (cam, cam_spread) = drop.film(&run, &sc.camera)?;
    let dt_err = (run.rebound_velocity_m_s - half.rebound_velocity_m_s).abs();
    let _ = opts.halve_dt;

    let title = sc.title.clone().unwrap_or_else(|| {
        format!(
            "drop test: {:.0} mm/s at {} °C",
            drop.impact_velocity_m_s * 1e3,
            sc.material.temperature_c
        )
    });
    let mut rep = Report::new(title);
    rep.num_pm(
        "impact_velocity_m_s",
        "impact velocity (camera)",
        cam.impact_velocity_m_s,
        cam_spread.impact_velocity_m_s,
        "m/s",
    )
    .note_last(format!("scene: {} m/s", drop.impact_velocity_m_s));
    rep.num_pm(
        "rebound_velocity_m_s",
        "rebound velocity (camera)",
        cam.rebound_velocity_m_s,
        cam_spread.rebound_velocity_m_s,
        "m/s",
    );
    if let Some(th) = &sc.thesis {
        let mut parts = Vec::new();
        if let Some(v) = th.experiment_rebound_m_s {
            parts.push(format!("experiment {v}"));
            rep.json("thesis_experiment_rebound_m_s", json!(v));
        }
        if let Some(v) = th.fe_rebound_15c_m_s {
            parts.push(format!("FE 15 °C {v}"));
            rep.json("thesis_fe_rebound_15c_m_s", json!(v));
        }
        if let Some(v) = th.fe_rebound_20c_m_s {
            parts.push(format!("FE 20 °C {v}"));
            rep.json("thesis_fe_rebound_20c_m_s", json!(v));
        }
        if !parts.is_empty() {
            rep.note_last(format!("thesis Table 5.2: {} m/s", parts.join(", ")));
        }
    }
    rep.num(
        "rebound_velocity_true_m_s",
        "rebound velocity (simulation)",
        run.rebound_velocity_m_s,
        "m/s",
    );
    rep.num(
        "rebound_time_step_error_m_s",
        "time-step error (|Δt − Δt/2|)",
        dt_err,
        "m/s",
    )
    .note_last(format!("Δt = {:.3e} s", dt));
    rep.num(
        "coefficient_of_restitution",
        "coefficient of restitution",
        run.rebound_velocity_m_s / run.impact_velocity_m_s,
        "",
    );
    rep.num(
        "peak_overlap_m",
        "peak deformation",
        run.peak_overlap_m,
        "m",
    )
    .note_last("thesis FE: 0.4 mm at 1818 mm/s, 20 °C (Figure 5.14)");
    rep.num("peak_force_n", "peak contact force", run.peak_force_n, "N");
    rep.num(
        "contact_duration_s",
        "contact duration",
        run.contact_duration_s,
        "s",
    );
    rep.num(
        "contact_dissipated_j",
        "energy dissipated by the contact",
        run.contact_dissipated_j,
        "J",
    );
    rep.num(
        "energy_ledger_closure",
        "energy ledger closure (relative)",
        run.ledger_closure(),
        "",
    );
    rep.num(
        "instantaneous_modulus_pa",
        "E_0 of the Prony series",
        drop.series.e0(),
        "Pa",
    )
    .note_last(
        sc.material
            .instantaneous_modulus_source
            .clone()
            .unwrap_or_else(|| "from the scene".into()),
    );
    rep.json("time_step_s", json!(dt));
    rep.json("steps", json!(run.steps));

    // Optional time-step study (Table 5.1).
    if !sc.integration.time_step_study_s.is_empty() {
        let mut rows = Vec::new();
        rep.line("time-step study (Table 5.1 style):");
        rep.line(format!(
            "  {:>12}  {:>14}  {:>14}  {:>10}",
            "Δt (s)", "rebound (m/s)", "|Δ vs Δt/2|", "run time (s)"
        ));
        for &h in &sc.integration.time_step_study_s {
            let c = Stopwatch::start();
            let a = drop.simulate(h)?;
            let b = drop.simulate(h / 2.0)?;
            let secs = c.seconds();
            let d = (a.rebound_velocity_m_s - b.rebound_velocity_m_s).abs();
            rep.line(format!(
                "  {:>12.3e}  {:>14.6}  {:>14.3e}  {:>10.3}",
                h, a.rebound_velocity_m_s, d, secs
            ));
            rows.push(
                json!({"time_step_s": h, "rebound_velocity_m_s": a.rebound_velocity_m_s,
                "halving_difference_m_s": d, "run_time_s": secs}),
            );
        }
        rep.json("time_step_study", json!(rows));
        if let Some(th) = &sc.thesis {
            if !th.time_step_study.is_empty() {
                let s: Vec<String> = th
                    .time_step_study
                    .iter()
                    .map(|(k, v)| format!("{k} → {v} m/s"))
                    .collect();
                rep.line(format!(
                    "thesis Table 5.1 (FE, step-size setting → rebound): {}",
                    s.join(", ")
                ));
            }
        }
    }

    // Outputs.
    let out_dir = opts.out_dir.clone().or_else(|| {
        sc.output_dir
            .as_ref()
            .map(|d| path.parent().unwrap_or(Path::new(".")).join(d))
    });
    if let Some(dir) = out_dir {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "drop".into());
        let p = dir.join(format!("{stem}-trajectory.csv"));
        let mut tr =
            crate::signal::trace::Trace::new(run.trajectory.iter().map(|r| r[0]).collect());
        tr.set_channel("height_m", run.trajectory.iter().map(|r| r[1]).collect())?;
        tr.set_channel("vel_m_s", run.trajectory.iter().map(|r| r[2]).collect())?;
        tr.set_channel("force_n", run.trajectory.iter().map(|r| r[3]).collect())?;
        tr.write_csv(&p)?;
        rep.text(
            "trajectory_csv",
            "trajectory written",
            p.display().to_string(),
        );
    }
    if let Some(p) = opts.plot_path(&format!(
        "{}-trajectory",
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "drop".into())
    )) {
        let pts: Vec<(f64, f64)> = run
            .trajectory
            .iter()
            .map(|r| (r[0] * 1e3, (r[1] - drop.radius_m) * 1e3))
            .collect();
        let t_end = run.trajectory.last().map(|r| r[0]).unwrap_or(0.0);
        let frames: Vec<(f64, f64)> = sc
            .camera
            .frame_times(0.0, t_end)
            .iter()
            .map(|&t| (t * 1e3, (run.height_at(t) - drop.radius_m) * 1e3))
            .collect();
        crate::plot::xy(
            &p,
            &crate::plot::Chart {
                title: "drop test: equator height above contact".into(),
                x_label: "time (ms)".into(),
                y_label: "height − R (mm)".into(),
                ..Default::default()
            },
            &[
                crate::plot::Series::line("simulation", pts),
                crate::plot::Series::points("camera frames", frames),
            ],
        )?;
        rep.text("plot", "figure written", p.display().to_string());
    }
    rep.num("run_time_s", "run time", clock.seconds(), "s");
    Ok(rep)
}
