//! The container scene's sections (`kind = "container"`), their stated defaults and their
//! checks. Paths in a scene (`packing.bed_dir`, `output.dir`) are resolved against the scene
//! file by the scene layer before the rig sees them.

use crate::dem::packing::{Compaction, PackingSpec};
use crate::dem::params::{ContactOptions, PairParams};
use crate::error::{InputError, Result};
use crate::rig::sensors::SensorSpec;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::PathBuf;

type V3 = Vector3<f64>;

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
    /// A lid lowered after compaction to the box's height (`inner_size_m[2]`), onto the
    /// bed, before shaking (bed preparation step 5, [`crate::dem::packing`]).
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
    /// Open, or a lid lowered to the box height onto the prepared bed.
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
    /// A second species (a mixed bed, section 9.2; optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second: Option<SecondParticles>,
}

/// `[particles.second]`: the second species of a mixed bed — its share, size, mass and own
/// contacts. Unlike pairs (first × second) take the linear law's series rule: per-ball
/// stiffnesses in series (eq 6-19), k₀₁ = 2k₀₀k₁₁/(k₀₀ + k₁₁) for the normal and the shear
/// spring, the mean damping ratios and the mean friction coefficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondParticles {
    /// Share of `count`, (0, 1).
    pub fraction: f64,
    /// Diameter, m.
    pub diameter_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Its contacts with its own kind (default: the first species').
    #[serde(default)]
    pub particle_particle: Option<PairParams>,
    /// Its contacts with the walls (default: the first species').
    #[serde(default)]
    pub particle_wall: Option<PairParams>,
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
    /// Shipped beds, relative to the scene file (default `beds`): only read, never written.
    #[serde(default = "d_bed_dir")]
    pub bed_dir: PathBuf,
    /// Where a bed this run packs is saved, relative to the scene file; default the user
    /// bed cache ([`crate::dem::packing::default_cache_dir`]), never the repository.
    #[serde(default)]
    pub cache_dir: Option<PathBuf>,
    /// Compaction by tapping and the rest criterion ([`Compaction`], module
    /// [`crate::dem::packing`]).
    #[serde(default)]
    pub compaction: Compaction,
    /// Pack with these contact properties instead of the scene's (a study that varies the
    /// contacts then shakes every point from one settled bed; [`super::contact_props`]).
    #[serde(default)]
    pub contacts: Option<super::contact_props::PackingContacts>,
    /// Make the bed of `x × y` copies of a packed tile (a bed of count/(x·y) spheres in a
    /// box of (Lx/x, Ly/y, Lz)), joined and healed by `taps` taps ([`crate::dem::packing`],
    /// step 7): how beds of 20 000 and 200 000 spheres are prepared in minutes.
    #[serde(default)]
    pub tiles: Option<crate::dem::packing::Tiling>,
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
            cache_dir: None,
            compaction: Compaction::default(),
            contacts: None,
            tiles: None,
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
    /// The unit vector of the direction, or what is wrong with it.
    pub fn vector(&self) -> std::result::Result<V3, String> {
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
    /// Acceleration amplitude, in g (standard gravity, 9.80665 m/s²).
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
            (None, Some(g)) => g * crate::units::STANDARD_GRAVITY_M_S2 / (w * w),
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
    /// Snapshots also as a VTK XML time series for ParaView and meshio: per snapshot a
    /// particles `.vtu` and a box `.vtu`, indexed with their times by one `.pvd`
    /// ([`crate::rig::vtk`]). Needs `snapshots_every_s`.
    #[serde(default)]
    pub vtk_series: bool,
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
    /// DEM time step, s; default a quarter of the stable limit of eq 6-17 (stiffness summed
    /// per body, tangential mode included; see [`crate::dem::engine`]).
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
    /// Contact properties from a material model at each drive frequency instead of the
    /// fixed values above (optional; [`super::contact_props`]).
    #[serde(default)]
    pub contact_properties: Option<super::contact_props::ContactPropertiesSpec>,
    /// The contact law the bed is shaken with (optional; default the linear law of the
    /// pair sections; [`super::contact_law`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_law: Option<super::contact_law::ContactLawSpec>,
    /// A factor on every shaking contact's normal and shear stiffness (both pair types),
    /// damping ratios kept, so the contacts' loss factor is the same at every level: the
    /// particle-stiffness axis of Figure 7.10 as one key. The bed is still packed with the
    /// unscaled contacts (or `[packing.contacts]`). Default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_stiffness_scale: Option<f64>,
}

impl ContainerScene {
    /// The thesis's container (Table 7.1 spheres, 180 × 120 × 40 mm open Perspex box,
    /// prescribed motion, Δt = 1e-5 s, 0.6 s of shaking with 0.1 s transient, default
    /// instruments) with `count` spheres shaken along `direction` ("vertical",
    /// "horizontal"), at `frequency_hz` with displacement amplitude `amplitude_m`. The settled
    /// bed is read from and cached in `bed_dir` (absolute, or relative to the working directory). For
    /// library users such as frequency sweeps: change fields, then call [`crate::rig::container::run()`] or [`crate::rig::container::sweep`].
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
                second: None,
            },
            particle_particle: PairParams::table_7_1_particle_particle(),
            particle_wall: PairParams::table_7_1_particle_wall(),
            contact_model: ContactOptions::default(),
            packing: {
                let dir: PathBuf = bed_dir.into();
                PackingOptions {
                    bed_dir: dir.clone(),
                    cache_dir: Some(dir),
                    ..Default::default()
                }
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
            contact_properties: None,
            contact_law: None,
            contact_stiffness_scale: None,
        }
    }
}

impl ContainerScene {
    /// Check every value the types cannot; errors name the dotted key
    /// ([`InputError::key`]).
    pub fn validate(&self) -> Result<()> {
        let s = self;
        let bad = |field: &str, msg: String| -> crate::Error { InputError::key(field, msg).into() };
        if s.kind != "container" {
            return Err(bad(
                "kind",
                format!("expected \"container\", got \"{}\"", s.kind),
            ));
        }
        let pos = |v: f64| v > 0.0 && v.is_finite();
        if let Some(o) = &s.output {
            if o.vtk_series && o.snapshots_every_s.is_none() {
                return Err(bad(
                    "output.vtk_series",
                    "needs output.snapshots_every_s (the interval between snapshots, s)".into(),
                ));
            }
        }
        if !s.box_.inner_size_m.iter().all(|v| pos(*v)) {
            return Err(bad("box.inner_size_m", "sizes must be positive".into()));
        }
        if !pos(s.particles.diameter_m) {
            return Err(bad("particles.diameter_m", "must be positive".into()));
        }
        if !pos(s.particles.mass_kg) {
            return Err(bad("particles.mass_kg", "must be positive".into()));
        }
        if let Some(m) = &s.particles.second {
            if !(m.fraction > 0.0 && m.fraction < 1.0) {
                return Err(bad(
                    "particles.second.fraction",
                    format!("must lie in (0, 1), got {}", m.fraction),
                ));
            }
            if !pos(m.diameter_m) {
                return Err(bad(
                    "particles.second.diameter_m",
                    "must be positive".into(),
                ));
            }
            if !pos(m.mass_kg) {
                return Err(bad("particles.second.mass_kg", "must be positive".into()));
            }
            for (name, p) in [
                ("particle_particle", &m.particle_particle),
                ("particle_wall", &m.particle_wall),
            ] {
                if let Some(f) = p.as_ref().and_then(|p| p.invalid_field()) {
                    return Err(bad(
                        &format!("particles.second.{name}.{f}"),
                        "must be finite and non-negative (stiffness positive)".into(),
                    ));
                }
            }
            if s.contact_properties.is_some() {
                return Err(bad(
                    "contact_properties",
                    "a mixed bed ([particles.second]) takes its contacts from the pair sections; \
                     variable contact properties are for one species"
                        .into(),
                ));
            }
            if let Some(l) = &s.contact_law {
                use super::contact_law::LawKind;
                if l.kind == LawKind::HertzMindlin && l.second_material.is_none() {
                    return Err(bad(
                        "contact_law.second_material",
                        "a mixed bed's hertz_mindlin law needs the second species' material \
                         ([contact_law.second_material], any [material] spec)"
                            .into(),
                    ));
                }
            }
        } else if let Some(l) = &s.contact_law {
            let named = if l.second_material.is_some() {
                Some("contact_law.second_material")
            } else if l.second_poisson_ratio.is_some() {
                Some("contact_law.second_poisson_ratio")
            } else {
                None
            };
            if let Some(key) = named {
                return Err(bad(
                    key,
                    "is the second species' (a mixed bed), but the bed has one species: add \
                     [particles.second] or leave it out"
                        .into(),
                ));
            }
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
        if let Some(k) = s.contact_stiffness_scale {
            if !pos(k) {
                return Err(bad(
                    "contact_stiffness_scale",
                    "must be positive and finite".into(),
                ));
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
        // Spheres that cannot fit the box are refused before any work (packing fraction
        // named).
        if let Err(e) = packing_spec(s).check_fits() {
            return Err(bad("particles.count", e.to_string()));
        }
        if let Err(e) = packing_spec(s).tile_spec() {
            return Err(bad("packing.tiles", e.to_string()));
        }
        let c = &s.packing.compaction;
        for (k, v) in [
            ("tap_acceleration_g", c.tap_acceleration_g),
            ("tap_frequency_hz", c.tap_frequency_hz),
            ("height_tolerance", c.height_tolerance),
            ("kinetic_tolerance", c.kinetic_tolerance),
            ("relax_max_s", c.relax_max_s),
        ] {
            if !pos(v) {
                return Err(bad(
                    &format!("packing.compaction.{k}"),
                    "must be positive and finite".into(),
                ));
            }
        }
        if c.min_taps > c.max_taps || c.window_taps == 0 {
            return Err(bad(
                "packing.compaction.max_taps",
                "needs min_taps ≤ max_taps and window_taps ≥ 1".into(),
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
                    "give a non-negative acceleration_amplitude_g or displacement_amplitude_m"
                        .into(),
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
        pp: p
            .contacts
            .map_or(s.particle_particle, |c| c.particle_particle),
        pw: p.contacts.map_or(s.particle_wall, |c| c.particle_wall),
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
        compaction: p.compaction.clone(),
        lid_height_m: (s.box_.lid == Lid::Lowered).then_some(s.box_.inner_size_m[2]),
        second: s
            .particles
            .second
            .as_ref()
            .map(|m| crate::dem::packing::SecondSpecies {
                fraction: m.fraction,
                radius_m: 0.5 * m.diameter_m,
                mass_kg: m.mass_kg,
            }),
        tiles: p.tiles,
    }
}
