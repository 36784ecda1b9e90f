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

use crate::dem::engine::{BoxDriver, Wall};
use crate::dem::ledger::Ledger;
use crate::dem::motion::{Motion, Sinusoid};
use crate::dem::output::{self, ContactStats};
use crate::dem::packing::{self, Bed, PackingSpec};
use crate::dem::params::{ContactOptions, PairParams};
use crate::error::{Error, InputError, Result};
use crate::report::{Report, Stopwatch};
use crate::rig::scene::RunOptions;
use crate::rig::sensors::SensorSpec;
use crate::signal::trace::Trace;
use nalgebra::Vector3;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

type V3 = Vector3<f64>;

/// A ledger CSV column: name and accessor.
type LedgerColumn = (&'static str, fn(&Ledger) -> f64);

/// Acceleration of one "g" used for scene amplitudes, m/s².
pub const G_SCENE: f64 = 9.81;

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
fn default_wall_thickness() -> f64 {
    0.030
}
fn default_density() -> f64 {
    1190.0
}
fn default_escape() -> f64 {
    0.040
}

/// Whether the box has a lid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Lid {
    /// Open-topped (chapter 4's box), the default.
    #[default]
    Open,
    /// A lid lowered onto the settled bed (touching its highest sphere) before shaking.
    Lowered,
}

/// The box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Interior size (x, y, z), m; z is up. Thesis: [0.180, 0.120, 0.040].
    pub inner_size_m: [f64; 3],
    /// Wall thickness, m (thesis: 0.030).
    #[serde(default = "default_wall_thickness")]
    pub wall_thickness_m: f64,
    /// Wall material density, kg/m³ (PMMA 1190).
    #[serde(default = "default_density")]
    pub density_kg_per_m3: f64,
    /// Box mass, kg; default from the walls' volume × density.
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Open or lid lowered onto the bed.
    #[serde(default)]
    pub lid: Lid,
    /// Open box: a sphere centre this far above the rim has left the box, m.
    #[serde(default = "default_escape")]
    pub escape_height_m: f64,
}

impl BoxSpec {
    /// Mass of the walls (and lid, if any), kg.
    pub fn mass(&self) -> f64 {
        if let Some(m) = self.mass_kg {
            return m;
        }
        let [x, y, z] = self.inner_size_m;
        let t = self.wall_thickness_m;
        let lid = if self.lid == Lid::Lowered { t } else { 0.0 };
        let outer = (x + 2.0 * t) * (y + 2.0 * t) * (z + t + lid);
        (outer - x * y * z) * self.density_kg_per_m3
    }
}

/// The spheres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Number of spheres.
    pub count: usize,
    /// Diameter, m.
    pub diameter_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
}

fn d_seed() -> u64 {
    1
}
fn d_frac() -> f64 {
    0.66
}
fn d_attempts() -> u64 {
    2_000_000
}
fn d_pack_dt() -> f64 {
    5e-5
}
fn d_growth() -> u64 {
    2000
}
fn d_local() -> f64 {
    0.7
}
fn d_ratio() -> f64 {
    1e-4
}
fn d_max_steps() -> u64 {
    200_000
}
fn d_bed_dir() -> PathBuf {
    PathBuf::from("beds")
}

/// Packing options (section 6.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingOptions {
    /// Placement seed.
    #[serde(default = "d_seed")]
    pub seed: u64,
    /// Reduced radius fraction (0.66).
    #[serde(default = "d_frac")]
    pub initial_radius_fraction: f64,
    /// Placement attempts (2e6).
    #[serde(default = "d_attempts")]
    pub max_attempts: u64,
    /// Packing time step, s (5e-5).
    #[serde(default = "d_pack_dt")]
    pub time_step_s: f64,
    /// Growth steps (2000).
    #[serde(default = "d_growth")]
    pub growth_steps: u64,
    /// Local damping while packing (0.7, PFC's default).
    #[serde(default = "d_local")]
    pub local_damping: f64,
    /// Settled when mean unbalanced / mean contact force < this (1e-4).
    #[serde(default = "d_ratio")]
    pub unbalanced_ratio: f64,
    /// Packing step limit (2e5).
    #[serde(default = "d_max_steps")]
    pub max_steps: u64,
    /// Checkpoint directory, relative to the scene file (default `beds`).
    #[serde(default = "d_bed_dir")]
    pub bed_dir: PathBuf,
}

impl Default for PackingOptions {
    fn default() -> Self {
        Self {
            seed: d_seed(),
            initial_radius_fraction: d_frac(),
            max_attempts: d_attempts(),
            time_step_s: d_pack_dt(),
            growth_steps: d_growth(),
            local_damping: d_local(),
            unbalanced_ratio: d_ratio(),
            max_steps: d_max_steps(),
            bed_dir: d_bed_dir(),
        }
    }
}

/// Drive mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// Prescribed box motion (the thesis's PFC runs).
    #[default]
    Prescribed,
    /// Shaker force on the suspended box.
    Shaker,
}

/// Shaking direction: `"vertical"` (+z), `"horizontal"` (+x, the 180 mm side) or a vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Direction {
    /// A named direction.
    Named(String),
    /// A vector (normalised).
    Vector([f64; 3]),
}

impl Direction {
    fn vector(&self) -> std::result::Result<V3, String> {
        match self {
            Direction::Named(s) => match s.as_str() {
                "vertical" => Ok(V3::z()),
                "horizontal" => Ok(V3::x()),
                o => Err(format!(
                    "unknown direction '{o}' (use \"vertical\", \"horizontal\" or [x, y, z])"
                )),
            },
            Direction::Vector(v) => {
                let v = V3::from(*v);
                let n = v.norm();
                if n > 0.0 && n.is_finite() {
                    Ok(v / n)
                } else {
                    Err("direction vector must be non-zero and finite".into())
                }
            }
        }
    }
}

/// One operating point: frequency and amplitude (acceleration in g or displacement).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShakePoint {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Acceleration amplitude, in g (9.81 m/s²).
    #[serde(default)]
    pub acceleration_amplitude_g: Option<f64>,
    /// Displacement amplitude, m.
    #[serde(default)]
    pub displacement_amplitude_m: Option<f64>,
    /// A reference power to print beside the result (e.g. the thesis's), W.
    #[serde(default)]
    pub reference_power_w: Option<f64>,
    /// A reference friction fraction to print beside the result.
    #[serde(default)]
    pub reference_friction_fraction: Option<f64>,
}

impl ShakePoint {
    /// Displacement amplitude X, m.
    pub fn amplitude_m(&self) -> f64 {
        let w = 2.0 * PI * self.frequency_hz;
        match (self.displacement_amplitude_m, self.acceleration_amplitude_g) {
            (Some(x), _) => x,
            (None, Some(g)) => g * G_SCENE / (w * w),
            (None, None) => f64::NAN,
        }
    }
}

fn d_duration() -> f64 {
    0.6
}
fn d_transient() -> f64 {
    0.1
}

/// The shaking phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShakingSpec {
    /// Prescribed motion or shaker force.
    #[serde(default)]
    pub mode: DriveMode,
    /// Direction.
    pub direction: Direction,
    /// Single operating point: frequency, Hz.
    #[serde(default)]
    pub frequency_hz: Option<f64>,
    /// Single operating point: acceleration amplitude in g.
    #[serde(default)]
    pub acceleration_amplitude_g: Option<f64>,
    /// Single operating point: displacement amplitude, m.
    #[serde(default)]
    pub displacement_amplitude_m: Option<f64>,
    /// A sweep: several operating points, each run from the same settled bed.
    #[serde(default)]
    pub points: Vec<ShakePoint>,
    /// Shaking time, s (thesis: 0.6 s).
    #[serde(default = "d_duration")]
    pub duration_s: f64,
    /// Start-up transient excluded from the power window, s.
    #[serde(default = "d_transient")]
    pub transient_s: f64,
}

fn d_fsusp() -> f64 {
    2.0
}
fn d_zsusp() -> f64 {
    0.01
}
fn d_rate() -> f64 {
    5000.0
}
fn d_delay() -> f64 {
    5e-6
}
fn d_true() -> bool {
    true
}
fn d_noise_seed() -> u64 {
    7
}

/// The instruments around the box. Absent from a scene: no traces, ledger only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// Rigid-body (suspension) frequency with the empty box, Hz (< 5 Hz in the thesis).
    #[serde(default = "d_fsusp")]
    pub suspension_frequency_hz: f64,
    /// Suspension damping ratio.
    #[serde(default = "d_zsusp")]
    pub suspension_damping_ratio: f64,
    /// Sample rate of the acquisition, Hz (rounded to a whole number of DEM steps).
    #[serde(default = "d_rate")]
    pub sample_rate_hz: f64,
    /// Delay of the force channel (the electronics' phase error), s.
    #[serde(default = "d_delay")]
    pub force_delay_s: f64,
    /// Run the empty container and subtract its phase error (sections 4.4.1, 7.3).
    #[serde(default = "d_true")]
    pub calibration: bool,
    /// Seed of the sensor noise.
    #[serde(default = "d_noise_seed")]
    pub noise_seed: u64,
    /// Force transducer imperfections.
    #[serde(default)]
    pub force_sensor: SensorSpec,
    /// Accelerometer imperfections.
    #[serde(default)]
    pub accel_sensor: SensorSpec,
}

impl Default for RigSpec {
    fn default() -> Self {
        Self {
            suspension_frequency_hz: d_fsusp(),
            suspension_damping_ratio: d_zsusp(),
            sample_rate_hz: d_rate(),
            force_delay_s: d_delay(),
            calibration: true,
            noise_seed: d_noise_seed(),
            force_sensor: SensorSpec::default(),
            accel_sensor: SensorSpec::default(),
        }
    }
}

/// Optional outputs (written only when asked, under `--out-dir` or `dir`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output directory relative to the scene (overridden by `--out-dir`).
    #[serde(default)]
    pub dir: Option<PathBuf>,
    /// Write the virtual rig traces (force, acceleration) as CSV.
    #[serde(default)]
    pub traces: bool,
    /// Write the energy-ledger time series every this many steps.
    #[serde(default)]
    pub ledger_every_steps: Option<u64>,
    /// Write particle snapshots every this many seconds of shaking.
    #[serde(default)]
    pub snapshots_every_s: Option<f64>,
    /// Snapshots also as VTK.
    #[serde(default)]
    pub vtk: bool,
    /// Report contact statistics (coordination number, sliding fraction).
    #[serde(default)]
    pub contact_stats: bool,
}

/// A reference result to print beside ours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Reference power, W.
    #[serde(default)]
    pub power_w: Option<f64>,
    /// Reference friction fraction.
    #[serde(default)]
    pub friction_fraction: Option<f64>,
    /// Where it comes from.
    pub source: String,
}

/// A container scene (`kind = "container"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerScene {
    /// Must be "container".
    pub kind: String,
    /// A title for the report.
    #[serde(default)]
    pub title: Option<String>,
    /// DEM time step, s; default 0.8 × critical (eq 6-17).
    #[serde(default)]
    pub time_step_s: Option<f64>,
    /// Gravity, m/s².
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: [f64; 3],
    /// The box.
    #[serde(rename = "box")]
    pub box_: BoxSpec,
    /// The spheres.
    pub particles: ParticleSpec,
    /// Particle–particle contacts.
    pub particle_particle: PairParams,
    /// Particle–wall contacts.
    pub particle_wall: PairParams,
    /// Contact-model options.
    #[serde(default)]
    pub contact_model: ContactOptions,
    /// Packing.
    #[serde(default)]
    pub packing: PackingOptions,
    /// Shaking.
    pub shaking: ShakingSpec,
    /// Instruments (optional).
    #[serde(default)]
    pub rig: Option<RigSpec>,
    /// Outputs (optional).
    #[serde(default)]
    pub output: Option<OutputSpec>,
    /// Reference result (optional).
    #[serde(default)]
    pub reference: Option<Reference>,
    /// Directory the scene's relative paths are resolved against (set by the loader).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl ContainerScene {
    /// The thesis's container (Table 7.1 spheres, 180 × 120 × 40 mm open Perspex box,
    /// prescribed motion, Δt = 1e-5 s, 0.6 s of shaking with 0.1 s transient, default
    /// instruments) with `count` spheres shaken along `direction` ("vertical",
    /// "horizontal"), at `frequency_hz` with displacement amplitude `amplitude_m`. The settled
    /// bed is cached in `bed_dir` (absolute, or relative to the working directory). For
    /// library users such as frequency sweeps: change fields, then call [`run`] or [`sweep`].
    pub fn table_7_1(
        count: usize,
        direction: &str,
        frequency_hz: f64,
        amplitude_m: f64,
        bed_dir: impl Into<PathBuf>,
    ) -> Self {
        ContainerScene {
            kind: "container".into(),
            title: None,
            time_step_s: Some(1e-5),
            gravity_m_s2: default_gravity(),
            box_: BoxSpec {
                inner_size_m: [0.180, 0.120, 0.040],
                wall_thickness_m: default_wall_thickness(),
                density_kg_per_m3: default_density(),
                mass_kg: None,
                lid: Lid::Open,
                escape_height_m: default_escape(),
            },
            particles: ParticleSpec {
                count,
                diameter_m: 0.0151,
                mass_kg: 0.00211,
            },
            particle_particle: PairParams::table_7_1_particle_particle(),
            particle_wall: PairParams::table_7_1_particle_wall(),
            contact_model: ContactOptions::default(),
            packing: PackingOptions {
                bed_dir: bed_dir.into(),
                ..Default::default()
            },
            shaking: ShakingSpec {
                mode: DriveMode::Prescribed,
                direction: Direction::Named(direction.into()),
                frequency_hz: Some(frequency_hz),
                acceleration_amplitude_g: None,
                displacement_amplitude_m: Some(amplitude_m),
                points: Vec::new(),
                duration_s: d_duration(),
                transient_s: d_transient(),
            },
            rig: Some(RigSpec::default()),
            output: None,
            reference: None,
            base_dir: PathBuf::from("."),
        }
    }
}

/// Result of one operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Displacement amplitude of the drive, m.
    pub amplitude_m: f64,
    /// Γ = Xω²/g.
    pub gamma: f64,
    /// DEM dissipated power, slope of the cumulative dissipated energy after the transient
    /// (energy-trace analyser; the thesis's method), W.
    pub power_w: f64,
    /// 95 % uncertainty of `power_w` from the block slopes, W.
    pub power_uncertainty_w: f64,
    /// Power delivered by the walls (slope of the ledger's wall work over the same steady
    /// window), W: equals `power_w` once the bed has stopped releasing stored energy
    /// (settling creep, compaction), and is what a rig can measure.
    pub input_power_w: f64,
    /// Friction part of `power_w`, W.
    pub friction_power_w: f64,
    /// Viscous part (normal + shear), W.
    pub viscous_power_w: f64,
    /// Normal viscous part, W.
    pub viscous_normal_power_w: f64,
    /// Shear viscous part, W.
    pub viscous_shear_power_w: f64,
    /// Friction fraction of the dissipation over the window.
    pub friction_fraction: f64,
    /// Ledger dissipation rate over exactly the analyser's window, W.
    pub ledger_window_power_w: f64,
    /// Wall work rate over the same window, W.
    pub wall_power_w: f64,
    /// Ledger closure residual over the shaking phase, J.
    pub ledger_residual_j: f64,
    /// |residual| / dissipated over the shaking phase.
    pub ledger_closure_rel_error: f64,
    /// Energy dissipated over the shaking phase, J.
    pub dissipated_j: f64,
    /// Power-flow analyser on the virtual traces (calibrated), W.
    pub rig_power_w: Option<f64>,
    /// Its 95 % uncertainty, W.
    pub rig_power_uncertainty_w: Option<f64>,
    /// (rig − ledger wall work rate) / ledger wall work rate over the analysed window: both
    /// are the power delivered to the bed, one from the virtual traces (FFT power flow), one
    /// from the DEM's per-step wall force × box velocity.
    pub rig_vs_ledger_rel_diff: Option<f64>,
    /// (rig − ledger dissipation rate) / ledger dissipation rate over the same window; differs
    /// from the above by the bed's release of stored energy (compaction), which no rig sees.
    pub rig_vs_ledger_dissipation_rel_diff: Option<f64>,
    /// Release of stored mechanical energy by the bed in the window (dissipation − input), W.
    pub stored_energy_release_w: f64,
    /// Phase error removed by the calibration, rad.
    pub calibration_phase_rad: Option<f64>,
    /// Equivalent viscous damping from the rig, N·s/m.
    pub rig_ceq_n_s_per_m: Option<f64>,
    /// Rig displacement amplitude, m.
    pub rig_displacement_m: Option<f64>,
    /// Mean coordination number (if asked).
    pub coordination_number: Option<f64>,
    /// Mean sliding fraction (if asked).
    pub sliding_fraction: Option<f64>,
    /// DEM steps.
    pub steps: u64,
    /// DEM time step, s.
    pub time_step_s: f64,
    /// Particle-steps per second of the shaking phase.
    pub particle_steps_per_s: f64,
    /// Wall-clock time of the point, s.
    pub run_time_s: f64,
    /// Reference power, W.
    pub reference_power_w: Option<f64>,
    /// Reference friction fraction.
    pub reference_friction_fraction: Option<f64>,
    /// The final ledger.
    pub ledger: Ledger,
}

/// Result of a container scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContainerResult {
    /// Time step used, s.
    pub time_step_s: f64,
    /// Box mass, kg.
    pub box_mass_kg: f64,
    /// "open" or "lid lowered onto the bed at z = … m".
    pub lid: String,
    /// The bed was (re)generated by this run (not read from its checkpoint).
    pub bed_regenerated: bool,
    /// The checkpoint file.
    pub bed_file: PathBuf,
    /// Settled bed: mean unbalanced / mean contact force.
    pub bed_unbalanced_ratio: f64,
    /// Settled bed: mean contact force, N.
    pub bed_mean_contact_force_n: f64,
    /// Settled bed: top of the highest sphere, m.
    pub bed_top_m: f64,
    /// The operating points.
    pub points: Vec<PointResult>,
}

/// Load a container scene from TOML text (`path` names it in errors; relative paths are
/// resolved against its directory).
pub fn load(path: &Path, text: &str) -> Result<ContainerScene> {
    let mut s: ContainerScene = crate::rig::scene::from_toml(path, text)?;
    s.base_dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    validate(&s, path, text)?;
    Ok(s)
}

fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| l.trim_start().starts_with(key))
        .map(|i| i + 1)
}

fn validate(s: &ContainerScene, path: &Path, text: &str) -> Result<()> {
    let bad = |field: &str, msg: String| -> Error {
        let key = field.rsplit('.').next().unwrap_or(field);
        let mut e = InputError::new(path, msg).field(field);
        if let Some(l) = line_of(text, key) {
            e = e.at_line(l);
        }
        e.into()
    };
    if s.kind != "container" {
        return Err(bad(
            "kind",
            format!("expected \"container\", got \"{}\"", s.kind),
        ));
    }
    let pos = |v: f64| v > 0.0 && v.is_finite();
    if !s.box_.inner_size_m.iter().all(|v| pos(*v)) {
        return Err(bad("box.inner_size_m", "sizes must be positive".into()));
    }
    if !pos(s.particles.diameter_m) {
        return Err(bad("particles.diameter_m", "must be positive".into()));
    }
    if !pos(s.particles.mass_kg) {
        return Err(bad("particles.mass_kg", "must be positive".into()));
    }
    if let Some(f) = s.particle_particle.invalid_field() {
        return Err(bad(
            &format!("particle_particle.{f}"),
            "must be finite and non-negative (stiffness positive)".into(),
        ));
    }
    if let Some(f) = s.particle_wall.invalid_field() {
        return Err(bad(
            &format!("particle_wall.{f}"),
            "must be finite and non-negative (stiffness positive)".into(),
        ));
    }
    if let Some(dt) = s.time_step_s {
        if !pos(dt) {
            return Err(bad("time_step_s", "must be positive".into()));
        }
    }
    if !pos(s.shaking.duration_s) {
        return Err(bad("shaking.duration_s", "must be positive".into()));
    }
    if !(s.shaking.transient_s >= 0.0 && s.shaking.transient_s < s.shaking.duration_s) {
        return Err(bad(
            "shaking.transient_s",
            "must be ≥ 0 and shorter than duration_s".into(),
        ));
    }
    if let Err(m) = s.shaking.direction.vector() {
        return Err(bad("shaking.direction", m));
    }
    let pts = points(s);
    if pts.is_empty() {
        return Err(bad(
            "shaking.frequency_hz",
            "give frequency_hz with acceleration_amplitude_g or displacement_amplitude_m, or [[shaking.points]]".into(),
        ));
    }
    for p in &pts {
        if !pos(p.frequency_hz) {
            return Err(bad("shaking.frequency_hz", "must be positive".into()));
        }
        let x = p.amplitude_m();
        if !(x >= 0.0 && x.is_finite()) {
            return Err(bad(
                "shaking.acceleration_amplitude_g",
                "give a non-negative acceleration_amplitude_g or displacement_amplitude_m".into(),
            ));
        }
    }
    if let Some(r) = &s.rig {
        if !pos(r.sample_rate_hz) {
            return Err(bad("rig.sample_rate_hz", "must be positive".into()));
        }
        if !(r.suspension_frequency_hz >= 0.0 && r.suspension_frequency_hz.is_finite()) {
            return Err(bad("rig.suspension_frequency_hz", "must be ≥ 0".into()));
        }
        if !(r.force_delay_s.is_finite()) {
            return Err(bad("rig.force_delay_s", "must be finite".into()));
        }
    }
    Ok(())
}

/// The scene's operating points (the single point, or the `points` list).
pub fn points(s: &ContainerScene) -> Vec<ShakePoint> {
    if !s.shaking.points.is_empty() {
        return s.shaking.points.clone();
    }
    match s.shaking.frequency_hz {
        Some(f) => vec![ShakePoint {
            frequency_hz: f,
            acceleration_amplitude_g: s.shaking.acceleration_amplitude_g,
            displacement_amplitude_m: s.shaking.displacement_amplitude_m,
            reference_power_w: s.reference.as_ref().and_then(|r| r.power_w),
            reference_friction_fraction: s.reference.as_ref().and_then(|r| r.friction_fraction),
        }],
        None => Vec::new(),
    }
}

/// The packing spec a scene implies.
pub fn packing_spec(s: &ContainerScene) -> PackingSpec {
    let p = &s.packing;
    PackingSpec {
        count: s.particles.count,
        radius_m: 0.5 * s.particles.diameter_m,
        mass_kg: s.particles.mass_kg,
        inner_size_m: s.box_.inner_size_m,
        pp: s.particle_particle,
        pw: s.particle_wall,
        options: s.contact_model,
        gravity_m_s2: s.gravity_m_s2,
        seed: p.seed,
        initial_radius_fraction: p.initial_radius_fraction,
        max_attempts: p.max_attempts,
        time_step_s: p.time_step_s,
        growth_steps: p.growth_steps,
        local_damping: p.local_damping,
        unbalanced_ratio: p.unbalanced_ratio,
        max_steps: p.max_steps,
    }
}

/// The box's drive and its instruments, as a [`BoxDriver`].
struct Drive {
    mode: DriveMode,
    dir: V3,
    motion: Sinusoid,
    m_box: f64,
    k: f64,
    c: f64,
    /// Static weight of the bed along `dir` (the force of the bed on the box at rest).
    static_bed: f64,
    dt: f64,
    shaker_f0: f64,
    // shaker-mode state: X_n and V_{n-1/2} along dir
    x: f64,
    v_half: f64,
    x_prev: f64,
    // per-step records (transducer force, box acceleration) when instruments exist
    record: bool,
    force: Vec<f64>,
    accel: Vec<f64>,
}

impl Drive {
    fn shaker_force(&self, t: f64) -> f64 {
        self.shaker_f0 * (self.motion.omega() * t).cos()
    }
}

impl BoxDriver for Drive {
    fn next_displacement(&mut self, t_next: f64, force_on_box: &V3) -> V3 {
        let dt = self.dt;
        let t = t_next - dt;
        let f_bed = self.dir.dot(force_on_box) - self.static_bed;
        match self.mode {
            DriveMode::Prescribed => {
                let xn = self.dir.dot(&self.motion.displacement(t));
                let xp = self.dir.dot(&self.motion.displacement(t - dt));
                let xnext = self.dir.dot(&self.motion.displacement(t_next));
                if self.record {
                    let a = (xnext - 2.0 * xn + xp) / (dt * dt);
                    let v = (xnext - xp) / (2.0 * dt);
                    self.force
                        .push(self.m_box * a + self.k * xn + self.c * v - f_bed);
                    self.accel.push(a);
                }
                self.dir * xnext
            }
            DriveMode::Shaker => {
                let fs = self.shaker_force(t);
                let a = (fs - self.k * self.x - self.c * self.v_half + f_bed) / self.m_box;
                self.v_half += a * dt;
                self.x_prev = self.x;
                self.x += self.v_half * dt;
                if self.record {
                    self.force.push(fs);
                    self.accel.push(a);
                }
                self.dir * self.x
            }
        }
    }
}

/// Boxcar-average per-step samples into blocks of `m` steps.
fn boxcar(x: &[f64], m: usize) -> Vec<f64> {
    x.chunks_exact(m)
        .map(|c| c.iter().sum::<f64>() / m as f64)
        .collect()
}

struct Traces {
    fs_hz: f64,
    force: Vec<f64>,
    accel: Vec<f64>,
}

fn instrument(rig: &RigSpec, force: &[f64], accel: &[f64], dt: f64, seed: u64) -> Result<Traces> {
    let m = ((1.0 / (rig.sample_rate_hz * dt)).round() as usize).max(1);
    let fs_hz = 1.0 / (m as f64 * dt);
    let mut f = boxcar(force, m);
    let mut a = boxcar(accel, m);
    if rig.force_delay_s != 0.0 && f.len() > 1 {
        let t: Vec<f64> = (0..f.len()).map(|i| i as f64 / fs_hz).collect();
        let at: Vec<f64> = t.iter().map(|x| x - rig.force_delay_s).collect();
        f = crate::rig::sensors::sample_at(&t, &f, &at);
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rig.force_sensor.apply(&mut f, &mut rng);
    rig.accel_sensor.apply(&mut a, &mut rng);
    Ok(Traces {
        fs_hz,
        force: f,
        accel: a,
    })
}

/// What [`run_point`] needs besides the scene.
#[derive(Debug, Clone, Default)]
pub struct PointOptions {
    /// Override the time step (e.g. halved), s.
    pub time_step_s: Option<f64>,
    /// Write outputs here, if anything is asked.
    pub out_dir: Option<PathBuf>,
    /// Label for output file names.
    pub label: String,
}

struct Prepared {
    bed: Bed,
    regenerated: bool,
    bed_file: PathBuf,
    walls: Vec<Wall>,
    escape: Vec<Wall>,
    lid: String,
}

fn prepare(s: &ContainerScene) -> Result<Prepared> {
    let spec = packing_spec(s);
    let dir = s.base_dir.join(&s.packing.bed_dir);
    let (bed, regenerated) = packing::load_or_pack(&spec, &dir)?;
    let bed_file = packing::bed_path(&dir, &spec);
    let (lid_z, lid) = match s.box_.lid {
        Lid::Open => (None, "open-topped".to_string()),
        Lid::Lowered => (
            Some(bed.bed_top_m),
            format!(
                "lid lowered onto the bed at z = {:.4} m (box height {:.4} m)",
                bed.bed_top_m, s.box_.inner_size_m[2]
            ),
        ),
    };
    let walls = packing::box_walls(s.box_.inner_size_m, lid_z);
    let escape = packing::escape_planes(
        &walls,
        match lid_z {
            None => Some(s.box_.inner_size_m[2] + s.box_.escape_height_m),
            Some(_) => None,
        },
    );
    Ok(Prepared {
        bed,
        regenerated,
        bed_file,
        walls,
        escape,
        lid,
    })
}

/// Run one operating point from the settled bed.
fn run_point_prepared(
    s: &ContainerScene,
    prep: &Prepared,
    p: &ShakePoint,
    o: &PointOptions,
) -> Result<PointResult> {
    let sw = Stopwatch::start();
    let dir = s.shaking.direction.vector().map_err(Error::Invalid)?;
    let dt_req = o.time_step_s.or(s.time_step_s);
    let mut world = prep
        .bed
        .world(prep.walls.clone(), prep.escape.clone(), dt_req)?;
    let dt = world.dt;
    let amp = p.amplitude_m();
    let motion = Sinusoid {
        amplitude_m: amp,
        frequency_hz: p.frequency_hz,
        direction: dir,
    };
    let m_box = s.box_.mass();
    let m_bed = world.total_mass();
    let g = V3::from(s.gravity_m_s2);
    let rig = s.rig.clone();
    let (k, c) = match &rig {
        Some(r) => {
            let wn = 2.0 * PI * r.suspension_frequency_hz;
            (
                m_box * wn * wn,
                2.0 * r.suspension_damping_ratio * m_box * wn,
            )
        }
        None => (0.0, 0.0),
    };
    let w = motion.omega();
    let mut drive = Drive {
        mode: s.shaking.mode,
        dir,
        motion,
        m_box,
        k,
        c,
        static_bed: m_bed * dir.dot(&g),
        dt,
        shaker_f0: (m_box + m_bed) * amp * w * w,
        x: 0.0,
        v_half: 0.0,
        x_prev: 0.0,
        record: rig.is_some(),
        force: Vec::new(),
        accel: Vec::new(),
    };
    world.set_box(motion.displacement(0.0), motion.displacement(-dt));
    if s.shaking.mode == DriveMode::Shaker {
        // Start on the steady-state orbit of M·ẍ + k·x = F₀ cos ωt (x = −X_ss cos ωt, at rest
        // at t = 0) so the soft suspension's rigid-body mode is not set ringing.
        let x0 = -drive.shaker_f0 / ((m_box + m_bed) * w * w - k);
        drive.x = x0;
        drive.x_prev = x0;
        world.set_box(V3::zeros(), V3::zeros());
        world.translate(dir * x0);
    }
    world.reset_ledger();
    let nsteps = (s.shaking.duration_s / dt).round() as u64;
    let outputs = s.output.clone().unwrap_or_default();
    let out_dir = o.out_dir.clone();
    let want = |b: bool| b && out_dir.is_some();
    let ledger_every = outputs.ledger_every_steps.filter(|_| out_dir.is_some());
    let snap_every = outputs
        .snapshots_every_s
        .filter(|_| out_dir.is_some())
        .map(|t| ((t / dt).round() as u64).max(1));
    let mut stats = outputs.contact_stats.then(ContactStats::default);
    // Ledger samples for the energy-trace analyser: every `m` steps (rig blocks, or 100).
    let m_block = match &rig {
        Some(r) => ((1.0 / (r.sample_rate_hz * dt)).round() as usize).max(1),
        None => ((2e-4 / dt).round() as usize).max(1),
    };
    let mut e_tot = vec![0.0];
    let mut e_fric = vec![0.0];
    let mut e_vn = vec![0.0];
    let mut e_vs = vec![0.0];
    let mut e_wall = vec![0.0];
    let mut ledger_rows: Vec<Ledger> = Vec::new();
    let sw_shake = Stopwatch::start();
    for step in 1..=nsteps {
        world.step(&mut drive)?;
        if let Some(st) = stats.as_mut() {
            st.sample(&world);
        }
        if (step as usize).is_multiple_of(m_block) {
            let l = world.ledger;
            e_tot.push(l.dissipated_j());
            e_fric.push(l.friction_j);
            e_vn.push(l.viscous_normal_j);
            e_vs.push(l.viscous_shear_j);
            e_wall.push(l.wall_work_j);
        }
        if let Some(k) = ledger_every {
            if step % k == 0 {
                ledger_rows.push(world.ledger);
            }
        }
        if let (Some(k), Some(d)) = (snap_every, &out_dir) {
            if step % k == 0 {
                let stem = format!("{}snapshot-{:07}", o.label, step);
                output::write_snapshot_csv(&world, &d.join(format!("{stem}.csv")))?;
                if outputs.vtk {
                    output::write_snapshot_vtk(&world, &d.join(format!("{stem}.vtk")))?;
                }
            }
        }
    }
    let shake_s = sw_shake.seconds();
    let ledger = world.ledger;

    // Thesis method: slope of cumulative dissipation after the transient.
    let fs_e = 1.0 / (m_block as f64 * dt);
    let eopts = crate::signal::energy::EnergyOptions {
        frequency_hz: Some(p.frequency_hz),
        transient_end_s: Some(s.shaking.transient_s),
        ..Default::default()
    };
    let er = crate::signal::energy::analyse(
        fs_e,
        &[
            ("friction", &e_fric),
            ("viscous_normal", &e_vn),
            ("viscous_shear", &e_vs),
            ("wall_work", &e_wall),
        ],
        Some(&e_tot),
        &eopts,
    )?;
    let col = |name: &str| {
        er.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.power_w)
            .unwrap_or(f64::NAN)
    };
    let (pf, pvn, pvs) = (col("friction"), col("viscous_normal"), col("viscous_shear"));
    let p_in = col("wall_work");

    // Virtual instruments and the power-flow analyser.
    let mut rig_power = None;
    let mut rig_unc = None;
    let mut rig_rel = None;
    let mut rig_rel_d = None;
    let mut cal_phase = None;
    let mut rig_ceq = None;
    let mut rig_x = None;
    let skip_blocks = (s.shaking.transient_s * fs_e).ceil() as usize;
    let mut win_power = {
        let i1 = e_tot.len() - 1;
        let i0 = skip_blocks.min(i1);
        (e_tot[i1] - e_tot[i0]) / ((i1 - i0).max(1) as f64 / fs_e)
    };
    let mut wall_power = {
        let i1 = e_wall.len() - 1;
        let i0 = skip_blocks.min(i1);
        (e_wall[i1] - e_wall[i0]) / ((i1 - i0).max(1) as f64 / fs_e)
    };
    if let Some(r) = &rig {
        let tr = instrument(r, &drive.force, &drive.accel, dt, r.noise_seed)?;
        let mut popts = crate::signal::power::PowerOptions {
            frequencies_hz: vec![p.frequency_hz],
            window: crate::signal::spectrum::Window::Rect,
            ..Default::default()
        };
        if r.calibration {
            let (cf, ca) = empty_run(s, p, r, dt, dir, m_box, k, c)?;
            let ct = instrument(r, &cf, &ca, dt, r.noise_seed.wrapping_add(1))?;
            let cal = crate::signal::power::Calibration::from_signals(
                ct.fs_hz, &ct.force, &ct.accel, &popts,
            )?;
            popts.calibration = Some(cal);
        }
        let i0 = skip_blocks.min(tr.force.len());
        let pr = crate::signal::power::analyse(tr.fs_hz, &tr.force[i0..], &tr.accel[i0..], &popts)?;
        // Ledger over exactly the analysed samples.
        let i1 = (i0 + pr.samples_used).min(e_tot.len() - 1);
        let span = (i1 - i0).max(1) as f64 / fs_e;
        win_power = (e_tot[i1] - e_tot[i0]) / span;
        wall_power = (e_wall[i1] - e_wall[i0]) / span;
        rig_power = Some(pr.power_w);
        rig_unc = Some(pr.power_uncertainty_w);
        rig_rel = Some((pr.power_w - wall_power) / wall_power);
        rig_rel_d = Some((pr.power_w - win_power) / win_power);
        cal_phase = pr.tones.first().map(|t| t.calibration_phase_rad);
        rig_ceq = Some(pr.ceq_n_s_per_m);
        rig_x = Some(pr.displacement_amplitude_m);
        if want(outputs.traces) {
            if let Some(d) = &out_dir {
                let mut t = Trace::uniform(tr.force.len(), tr.fs_hz);
                t.set_channel("force_n", tr.force.clone())?;
                t.set_channel("accel_m_s2", tr.accel.clone())?;
                t.write_csv(&d.join(format!("{}traces.csv", o.label)))?;
            }
        }
    }
    if let (false, Some(d)) = (ledger_rows.is_empty(), &out_dir) {
        let mut t = Trace::new(ledger_rows.iter().map(|l| l.time_s).collect());
        let cols: [LedgerColumn; 12] = [
            ("dissipated_friction_j", |l| l.friction_j),
            ("dissipated_viscous_normal_j", |l| l.viscous_normal_j),
            ("dissipated_viscous_shear_j", |l| l.viscous_shear_j),
            ("dissipated_total_j", |l| l.dissipated_j()),
            ("wall_work_j", |l| l.wall_work_j),
            ("kinetic_translational_j", |l| l.kinetic_translational_j),
            ("kinetic_rotational_j", |l| l.kinetic_rotational_j),
            ("gravitational_j", |l| l.gravitational_j),
            ("spring_normal_j", |l| l.spring_normal_j),
            ("spring_shear_j", |l| l.spring_shear_j),
            ("residual_j", |l| l.residual_j()),
            ("local_damping_j", |l| l.local_damping_j),
        ];
        for (name, f) in cols {
            t.set_channel(name, ledger_rows.iter().map(f).collect())?;
        }
        t.write_csv(&d.join(format!("{}ledger.csv", o.label)))?;
    }
    let total = er.total.power_w;
    Ok(PointResult {
        frequency_hz: p.frequency_hz,
        amplitude_m: amp,
        gamma: amp * w * w / G_SCENE,
        power_w: total,
        power_uncertainty_w: er.total.power_uncertainty_w,
        input_power_w: p_in,
        friction_power_w: pf,
        viscous_power_w: pvn + pvs,
        viscous_normal_power_w: pvn,
        viscous_shear_power_w: pvs,
        friction_fraction: pf / total,
        ledger_window_power_w: win_power,
        wall_power_w: wall_power,
        ledger_residual_j: ledger.residual_j(),
        ledger_closure_rel_error: ledger.relative_closure_error(),
        dissipated_j: ledger.dissipated_j(),
        rig_power_w: rig_power,
        rig_power_uncertainty_w: rig_unc,
        rig_vs_ledger_rel_diff: rig_rel,
        rig_vs_ledger_dissipation_rel_diff: rig_rel_d,
        stored_energy_release_w: win_power - wall_power,
        calibration_phase_rad: cal_phase,
        rig_ceq_n_s_per_m: rig_ceq,
        rig_displacement_m: rig_x,
        coordination_number: stats.map(|s| s.coordination_number()),
        sliding_fraction: stats.map(|s| s.sliding_fraction()),
        steps: nsteps,
        time_step_s: dt,
        particle_steps_per_s: (nsteps as f64 * world.len() as f64) / shake_s.max(1e-12),
        run_time_s: sw.seconds(),
        reference_power_w: p.reference_power_w,
        reference_friction_fraction: p.reference_friction_fraction,
        ledger,
    })
}

/// The empty-container calibration run: the same drive with no particles; returns the
/// per-step transducer force and box acceleration.
#[allow(clippy::too_many_arguments)]
fn empty_run(
    s: &ContainerScene,
    p: &ShakePoint,
    _r: &RigSpec,
    dt: f64,
    dir: V3,
    m_box: f64,
    k: f64,
    c: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let amp = p.amplitude_m();
    let motion = Sinusoid {
        amplitude_m: amp,
        frequency_hz: p.frequency_hz,
        direction: dir,
    };
    let w = motion.omega();
    // The same shaker amplitude as the full run (the bench keeps the drive level).
    let m_bed = s.particles.count as f64 * s.particles.mass_kg;
    let mut drive = Drive {
        mode: s.shaking.mode,
        dir,
        motion,
        m_box,
        k,
        c,
        static_bed: 0.0,
        dt,
        shaker_f0: (m_box + m_bed) * amp * w * w,
        x: 0.0,
        v_half: 0.0,
        x_prev: 0.0,
        record: true,
        force: Vec::new(),
        accel: Vec::new(),
    };
    if s.shaking.mode == DriveMode::Shaker {
        let x0 = -drive.shaker_f0 / (m_box * w * w - k);
        drive.x = x0;
        drive.x_prev = x0;
    }
    let nsteps = (s.shaking.duration_s / dt).round() as u64;
    let zero = V3::zeros();
    for n in 0..nsteps {
        drive.next_displacement((n + 1) as f64 * dt, &zero);
    }
    Ok((drive.force, drive.accel))
}

/// Run a container scene: settle (or load) the bed, run every operating point (in
/// parallel when there are several; results do not depend on the thread count).
pub fn run(s: &ContainerScene, o: &PointOptions) -> Result<ContainerResult> {
    use rayon::prelude::*;
    let prep = prepare(s)?;
    let pts = points(s);
    let results: Vec<Result<PointResult>> = pts
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let mut po = o.clone();
            if pts.len() > 1 {
                po.label = format!("{}point{:02}-", o.label, i + 1);
            }
            run_point_prepared(s, &prep, p, &po)
        })
        .collect();
    let points = results.into_iter().collect::<Result<Vec<_>>>()?;
    let dt = o
        .time_step_s
        .or(s.time_step_s)
        .unwrap_or_else(|| points.first().map(|_| f64::NAN).unwrap_or(f64::NAN));
    Ok(ContainerResult {
        time_step_s: dt,
        box_mass_kg: s.box_.mass(),
        lid: prep.lid.clone(),
        bed_regenerated: prep.regenerated,
        bed_file: prep.bed_file.clone(),
        bed_unbalanced_ratio: prep.bed.unbalanced_ratio,
        bed_mean_contact_force_n: prep.bed.mean_contact_force_n,
        bed_top_m: prep.bed.bed_top_m,
        points,
    })
}

/// Run one operating point of a scene at a given frequency and amplitude (for sweeps from
/// other modules, e.g. low-amplitude studies). The scene's own operating points are ignored.
pub fn run_at(s: &ContainerScene, point: &ShakePoint, o: &PointOptions) -> Result<PointResult> {
    let prep = prepare(s)?;
    run_point_prepared(s, &prep, point, o)
}

/// Run a list of operating points from one settled bed, in parallel, results in order.
pub fn sweep(
    s: &ContainerScene,
    list: &[ShakePoint],
    o: &PointOptions,
) -> Result<Vec<PointResult>> {
    use rayon::prelude::*;
    let prep = prepare(s)?;
    list.par_iter()
        .map(|p| run_point_prepared(s, &prep, p, o))
        .collect()
}

/// `grainrig run` entry: load, run (with `--halve-dt` a second run at Δt/2), report.
pub fn run_scene(path: &Path, text: &str, opts: &RunOptions) -> Result<Report> {
    let sw = Stopwatch::start();
    let s = load(path, text)?;
    let out_dir = opts.out_dir.clone().or_else(|| {
        s.output
            .as_ref()
            .and_then(|o| o.dir.as_ref().map(|d| s.base_dir.join(d)))
    });
    let po = PointOptions {
        time_step_s: None,
        out_dir: out_dir.clone(),
        label: String::new(),
    };
    let res = run(&s, &po)?;
    let halved = if opts.halve_dt {
        let dt = res.points.first().map(|p| p.time_step_s);
        let dt = s.time_step_s.or(dt).unwrap_or(1e-5);
        Some(run(
            &s,
            &PointOptions {
                time_step_s: Some(0.5 * dt),
                out_dir: None,
                label: "halved-".into(),
            },
        )?)
    } else {
        None
    };
    Ok(report(&s, &res, halved.as_ref(), sw.seconds()))
}

fn report(
    s: &ContainerScene,
    res: &ContainerResult,
    halved: Option<&ContainerResult>,
    run_time_s: f64,
) -> Report {
    let title = s
        .title
        .clone()
        .unwrap_or_else(|| "shaken container (DEM)".into());
    let mut r = Report::new(title);
    let dt = res
        .points
        .first()
        .map(|p| p.time_step_s)
        .unwrap_or(f64::NAN);
    r.num("time_step_s", "time step", dt, "s");
    r.text("lid", "box", res.lid.clone());
    r.num("box_mass_kg", "box mass", res.box_mass_kg, "kg");
    r.text(
        "bed_file",
        "settled bed",
        format!(
            "{} ({})",
            res.bed_file.display(),
            if res.bed_regenerated {
                "packed by this run"
            } else {
                "checkpoint reused"
            }
        ),
    );
    r.num(
        "bed_unbalanced_ratio",
        "  mean unbalanced / mean contact force",
        res.bed_unbalanced_ratio,
        "",
    );
    r.num(
        "bed_mean_contact_force_n",
        "  mean contact force",
        res.bed_mean_contact_force_n,
        "N",
    )
    .note_last("thesis: 2.78e-2 N");
    r.num(
        "bed_top_m",
        "  top of the highest sphere",
        res.bed_top_m,
        "m",
    );
    r.text(
        "drive_mode",
        "drive",
        match s.shaking.mode {
            DriveMode::Prescribed => "prescribed box motion (as PFC)",
            DriveMode::Shaker => "shaker force on the suspended box",
        },
    );
    if res.points.len() == 1 {
        let p = &res.points[0];
        r.num("frequency_hz", "frequency", p.frequency_hz, "Hz");
        r.num(
            "displacement_amplitude_m",
            "displacement amplitude",
            p.amplitude_m,
            "m",
        );
        r.num("gamma", "Γ = Xω²/g", p.gamma, "");
        r.num_pm(
            "power_w",
            "dissipated power (DEM energy slope)",
            p.power_w,
            p.power_uncertainty_w,
            "W",
        );
        if let Some(rp) = p.reference_power_w {
            let src = s
                .reference
                .as_ref()
                .map(|r| r.source.clone())
                .unwrap_or_else(|| "reference".into());
            r.num("reference_power_w", "reference power", rp, "W");
            r.note_last(src);
        }
        r.num(
            "input_power_w",
            "power delivered by the walls (DEM ledger slope)",
            p.input_power_w,
            "W",
        );
        r.num(
            "friction_power_w",
            "  friction part of dissipation",
            p.friction_power_w,
            "W",
        );
        r.num("viscous_power_w", "  viscous part", p.viscous_power_w, "W");
        r.num(
            "viscous_normal_power_w",
            "    normal",
            p.viscous_normal_power_w,
            "W",
        );
        r.num(
            "viscous_shear_power_w",
            "    shear",
            p.viscous_shear_power_w,
            "W",
        );
        r.num(
            "friction_fraction",
            "friction fraction",
            p.friction_fraction,
            "",
        );
        if let Some(h) = halved.and_then(|h| h.points.first()) {
            r.num("power_halved_dt_w", "power at Δt/2", h.power_w, "W");
            r.num(
                "power_dt_error_w",
                "time-step error estimate |P(Δt) − P(Δt/2)|",
                (p.power_w - h.power_w).abs(),
                "W",
            );
            r.num(
                "ledger_closure_rel_error_halved_dt",
                "ledger closure at Δt/2",
                h.ledger_closure_rel_error,
                "",
            );
        }
        r.num(
            "dissipated_j",
            "dissipated over shaking",
            p.dissipated_j,
            "J",
        );
        r.num(
            "ledger_residual_j",
            "ledger closure residual",
            p.ledger_residual_j,
            "J",
        );
        r.num(
            "ledger_closure_rel_error",
            "ledger closure |residual|/dissipated",
            p.ledger_closure_rel_error,
            "",
        );
        r.num(
            "ledger_window_power_w",
            "ledger dissipation rate in the analyser window",
            p.ledger_window_power_w,
            "W",
        );
        r.num(
            "wall_power_w",
            "ledger power delivered by the walls in that window",
            p.wall_power_w,
            "W",
        );
        if let Some(rp) = p.rig_power_w {
            r.num_pm(
                "rig_power_w",
                "rig power-flow analyser (calibrated)",
                rp,
                p.rig_power_uncertainty_w.unwrap_or(f64::NAN),
                "W",
            );
            if let Some(d) = p.rig_vs_ledger_rel_diff {
                r.num(
                    "rig_vs_ledger_rel_diff",
                    "rig vs ledger power delivered (relative)",
                    d,
                    "",
                );
            }
            if let Some(d) = p.rig_vs_ledger_dissipation_rel_diff {
                r.num(
                    "rig_vs_ledger_dissipation_rel_diff",
                    "rig vs ledger dissipation (relative)",
                    d,
                    "",
                );
                r.num(
                    "stored_energy_release_w",
                    "  bed's release of stored energy (compaction)",
                    p.stored_energy_release_w,
                    "W",
                );
            }
            if let Some(c) = p.calibration_phase_rad {
                r.num(
                    "calibration_phase_rad",
                    "calibration phase removed",
                    c,
                    "rad",
                );
            }
            if let Some(c) = p.rig_ceq_n_s_per_m {
                r.num("ceq_n_s_per_m", "equivalent damping C_eq", c, "N·s/m");
            }
        }
        if let Some(c) = p.coordination_number {
            r.num("coordination_number", "mean coordination number", c, "");
        }
        if let Some(c) = p.sliding_fraction {
            r.num("sliding_fraction", "mean sliding fraction", c, "");
        }
        r.num("steps", "DEM steps (shaking)", p.steps as f64, "");
        r.num(
            "particle_steps_per_s",
            "particle-steps per second",
            p.particle_steps_per_s,
            "1/s",
        );
    } else {
        r.line(format!(
            "{:>7} {:>9} {:>6} {:>10} {:>10} {:>10} {:>6} {:>8} {:>10} {:>7} {:>8} {:>8}",
            "f_Hz",
            "X_m",
            "Γ",
            "P_diss_W",
            "P_in_W",
            "ref_P_W",
            "fric",
            "ref_fric",
            "rig_P_W",
            "rig/in",
            "closure",
            "dt_err"
        ));
        let mut rows = Vec::new();
        for (i, p) in res.points.iter().enumerate() {
            let h = halved.and_then(|h| h.points.get(i));
            let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or("-".into());
            r.line(format!(
                "{:>7.1} {:>9.2e} {:>6.3} {:>10.3e} {:>10.3e} {:>10} {:>6.3} {:>8} {:>10} {:>7} {:>8.1e} {:>8}",
                p.frequency_hz,
                p.amplitude_m,
                p.gamma,
                p.power_w,
                p.input_power_w,
                opt(p.reference_power_w, &|v| format!("{v:.3e}")),
                p.friction_fraction,
                opt(p.reference_friction_fraction, &|v| format!("{v:.2}")),
                opt(p.rig_power_w, &|v| format!("{v:.3e}")),
                opt(p.rig_vs_ledger_rel_diff, &|v| format!("{:.3}", 1.0 + v)),
                p.ledger_closure_rel_error,
                opt(h.map(|h| (h.power_w - p.power_w).abs()), &|v| format!("{v:.1e}")),
            ));
            let mut v = serde_json::to_value(p).unwrap_or(serde_json::Value::Null);
            if let (Some(h), Some(obj)) = (h, v.as_object_mut()) {
                obj.insert(
                    "power_halved_dt_w".into(),
                    crate::report::num_value(h.power_w),
                );
            }
            rows.push(v);
        }
        r.json("points", serde_json::Value::Array(rows));
        let worst = res
            .points
            .iter()
            .map(|p| p.ledger_closure_rel_error)
            .fold(0.0, f64::max);
        r.num(
            "ledger_closure_rel_error",
            "worst ledger closure |residual|/dissipated",
            worst,
            "",
        );
        let ps: f64 = res
            .points
            .iter()
            .map(|p| p.particle_steps_per_s)
            .sum::<f64>()
            / res.points.len() as f64;
        r.num(
            "particle_steps_per_s",
            "particle-steps per second (mean)",
            ps,
            "1/s",
        );
    }
    r.num("run_time_s", "run time", run_time_s, "s");
    r.line(
        "DEM power = slope of cumulative dissipated energy after the transient (thesis 6.3, 7.2); \
         P_in = slope of the walls' work on the bed (what a rig can measure; below P_diss \
         while the bed still releases stored energy); rig = power-flow analyser on the \
         virtual traces; error estimates: ledger closure always, time-step halving with \
         --halve-dt.",
    );
    r
}
