//! The stability matrix: small scenes on stiff and extreme cases, each run through the scene
//! layer (so through [`super::checks`]) and judged against a physical bound, printed as a
//! table by `grainrig stability` and asserted case by case in `tests/stability.rs`.
//!
//! Every case expects one of three outcomes ([`Expect`]): a result within its bounds, a
//! result flagged by a warning (e.g. a drop that would crush the sphere), or a refusal that
//! names what it refuses. A result is judged by its [`Bound`]: a dissipative bed dissipates
//! a non-negative power over whole cycles; an elastic, frictionless bed dissipates nothing
//! and its ledger closes (section 6.3's energy balance); a drop's coefficient of restitution
//! lies in [0, 1].
//!
//! The scenes are small (8 spheres, 0.1–0.2 s of shaking; one sphere on a plate) so the whole
//! matrix takes seconds to a minute.

use super::{checks, Outcome, RunOptions, SceneDoc, SceneResult};
use crate::error::Result;
use std::path::Path;

/// What a case should give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// A result within its physical bounds (no warning).
    Within,
    /// A result, flagged by a warning on this quantity.
    Flagged(&'static str),
    /// A refusal whose message contains this text (what it refuses).
    Refused(&'static str),
}

/// The physical bound a result is judged by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// Dissipated power ≥ 0 over whole cycles (within 2σ), dissipated energy ≥ 0.
    Dissipative,
    /// Elastic, frictionless: nothing dissipated (|W_dissipated| ≤ 1e-9 of the energy moved).
    Elastic,
    /// Drop test: 0 ≤ e ≤ 1 and a dissipated energy ≥ 0.
    Restitution,
    /// Nothing to judge (the case is refused).
    None,
}

/// One case of the matrix.
#[derive(Debug, Clone)]
pub struct Case {
    /// Short name (the table's first column, and the test's).
    pub name: &'static str,
    /// The scene file's text.
    pub scene: String,
    /// Extra files the scene reads (name, text), written beside it.
    pub files: Vec<(&'static str, String)>,
    /// The expected outcome.
    pub expect: Expect,
    /// The physical bound.
    pub bound: Bound,
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    /// The case.
    pub case: String,
    /// Time step of the run, s (absent when refused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_step_s: Option<f64>,
    /// Ledger closure: relative residual of the energy balance (absent when refused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closure: Option<f64>,
    /// The result in words (power, dissipated energy, rebound), or the refusal.
    pub result: String,
    /// The verdict: `ok`, `flagged (…)`, `refused (…)`, each followed by `FAIL: …` when it is
    /// not what the case expects or the bound does not hold.
    pub verdict: String,
    /// True when the outcome is the expected one and the bound holds.
    pub pass: bool,
    /// Wall-clock time, s.
    pub run_time_s: f64,
}

/// Small container scene: 8 spheres (Table 7.1 contact values) in a 60 × 60 × 40 mm box,
/// shaken vertically. The bed is the settled bed of section 6.3 without the tap compaction
/// of [`crate::dem::packing`]: an elastic or frictionless bed never comes to rest after a tap
/// (the rest has no local damping), and these cases test the integrator, not the packing. `over` is appended as extra TOML (sections win by being later keys in
/// their own tables, so it is spliced into the named places instead).
fn container(
    pp: &str,
    pw: &str,
    step: &str,
    shaking: &str,
    lid: &str,
    packing: &str,
    count: usize,
) -> String {
    format!(
        r#"kind = "container"
{step}
[box]
inner_size_m = [0.060, 0.060, 0.040]
lid = "{lid}"
[particles]
count = {count}
diameter_m = 0.0151
mass_kg = 0.00211
[particle_particle]
{pp}
[particle_wall]
{pw}
[packing]
seed = 4
growth_steps = 1000
{packing}
[packing.compaction]
min_taps = 0
max_taps = 0
[shaking]
direction = "vertical"
{shaking}
"#
    )
}

/// Contact values of Table 7.1 with stiffness × `k`, damping ratio ζ and friction μ.
fn contacts(k: f64, zeta: f64, mu: f64, wall_k: Option<f64>) -> (String, String) {
    let pp = format!(
        "normal_stiffness_n_per_m = {:e}\nshear_stiffness_n_per_m = {:e}\n\
         normal_damping_ratio = {zeta:?}\nshear_damping_ratio = {zeta:?}\nfriction_coefficient = {mu:?}",
        6500.0 * k,
        4613.0 * k
    );
    let kw = wall_k.unwrap_or(13000.0 * k);
    let pw = format!(
        "normal_stiffness_n_per_m = {kw:e}\nshear_stiffness_n_per_m = {:e}\n\
         normal_damping_ratio = {zeta:?}\nshear_damping_ratio = {zeta:?}\nfriction_coefficient = {mu:?}",
        kw * 4613.0 / 6500.0
    );
    (pp, pw)
}

fn shake(f: f64, gamma: Option<f64>, x: Option<f64>, duration: f64) -> String {
    let amp = match (gamma, x) {
        (Some(g), _) => format!("acceleration_amplitude_g = {g:?}"),
        (_, Some(x)) => format!("displacement_amplitude_m = {x:e}"),
        _ => String::new(),
    };
    format!(
        "frequency_hz = {f:?}\n{amp}\nduration_s = {duration:?}\ntransient_s = {:?}",
        duration / 5.0
    )
}

fn simple(name: &'static str, scene: String, expect: Expect, bound: Bound) -> Case {
    Case {
        name,
        scene,
        files: Vec::new(),
        expect,
        bound,
    }
}

/// A drop-test scene: the 15.1 mm blue-elastomer sphere of section 5.4 on a rigid plate,
/// Prony series `prony.csv` (written beside the scene), at `v` m/s and step `dt`.
fn drop_scene(v: f64, dt: f64) -> String {
    format!(
        r#"kind = "drop-test"
[sphere]
diameter_m = 0.0151
mass_kg = 2.11e-3
poisson_ratio = 0.4
[material]
model = "prony"
prony = "prony.csv"
e0_pa = 3.3025169664537544e9
reference_temperature_c = 20.0
temperature_c = 20.0
[impact]
velocity_m_s = {v:?}
observe_before_s = 0.005
observe_after_s = 0.005
[camera]
frame_rate_hz = 10000.0
pixel_size_m = 1e-5
[integration]
time_step_s = {dt:e}
"#
    )
}

/// The 20 °C Prony series of thesis Table 3.1 (g_i, τ_i); with `fast`, its fastest arm
/// (g = 0.179, τ = 3.5e-11 s) moved to τ = 1e-11 s.
fn prony_csv(fast: bool) -> String {
    const TABLE_3_1: [(f64, f64); 20] = [
        (0.10030e-3, 0.89615),
        (0.39967e-4, 0.25396),
        (0.73353e-4, 0.071969),
        (0.76854e-4, 0.020395),
        (0.21459e-3, 0.57797e-2),
        (0.30055e-3, 0.16379e-2),
        (0.65413e-3, 0.46416e-3),
        (0.12727e-2, 0.13154e-3),
        (0.25167e-2, 0.37276e-4),
        (0.55635e-2, 0.10564e-4),
        (0.010475, 0.29936e-5),
        (0.023394, 0.84834e-6),
        (0.036909, 0.24041e-6),
        (0.068200, 0.68129e-7),
        (0.091604, 0.19307e-7),
        (0.11987, 0.54714e-8),
        (0.15757, 0.15505e-8),
        (0.13724, 0.43940e-9),
        (0.16450, 0.12452e-9),
        (0.17875, 0.35287e-10),
    ];
    let mut s = String::from("n,g,tau_s\n");
    for (i, &(g, t)) in TABLE_3_1.iter().enumerate() {
        let t = if fast && i == TABLE_3_1.len() - 1 {
            1e-11
        } else {
            t
        };
        s.push_str(&format!("{},{g:e},{t:e}\n", i + 1));
    }
    s
}

/// The cases of the matrix, in table order.
pub fn cases() -> Vec<Case> {
    let base_shake = shake(50.0, Some(1.6), None, 0.2);
    let mut v = Vec::new();
    let (pp, pw) = contacts(1.0, 0.2, 1.0, Some(1e8));
    v.push(simple(
        "walls 1e8 N/m, automatic step (packing 5e-7 s)",
        container(
            &pp,
            &pw,
            "",
            &base_shake,
            "open",
            "time_step_s = 5e-7\nmax_steps = 2000000",
            8,
        ),
        Expect::Within,
        Bound::Dissipative,
    ));
    // A body's damping ratio grows as √(its contacts) and the rolling mode's by √3.5 over
    // the contact's: above ζ ≈ 0.75 the damped limit ([`crate::dem::engine::damping_step_factor`])
    // refuses the packing's fixed 5e-5 s step, so these scenes set their own.
    for (name, zeta, packing_dt) in [
        ("ζ = 0 (μ = 1)", 0.0, None),
        ("ζ = 1 (packing 1e-5 s)", 1.0, Some("1e-5")),
        ("ζ = 2 (packing 2e-6 s)", 2.0, Some("2e-6")),
        ("ζ = 3 (packing 2e-6 s)", 3.0, Some("2e-6")),
    ] {
        let (pp, pw) = contacts(1.0, zeta, 1.0, None);
        let packing = packing_dt.map_or(String::new(), |dt| format!("time_step_s = {dt}"));
        v.push(simple(
            name,
            container(&pp, &pw, "", &base_shake, "open", &packing, 8),
            Expect::Within,
            Bound::Dissipative,
        ));
    }
    let (pp, pw) = contacts(1.0, 3.0, 1.0, None);
    v.push(simple(
        "ζ = 3, packing step left at 5e-5 s",
        container(&pp, &pw, "", &base_shake, "open", "", 8),
        Expect::Refused("packing.time_step_s"),
        Bound::None,
    ));
    for (name, mu) in [("μ = 0", 0.0), ("μ = 10", 10.0), ("μ = 100", 100.0)] {
        let (pp, pw) = contacts(1.0, 0.2, mu, None);
        v.push(simple(
            name,
            container(&pp, &pw, "", &base_shake, "open", "", 8),
            Expect::Within,
            Bound::Dissipative,
        ));
    }
    let (pp, pw) = contacts(1.0, 0.0, 0.0, None);
    v.push(simple(
        "elastic, frictionless (ζ = 0, μ = 0)",
        container(&pp, &pw, "", &base_shake, "open", "", 8),
        Expect::Within,
        Bound::Elastic,
    ));
    for (name, gamma, lid) in [
        ("Γ = 1e-3", 1e-3, "open"),
        ("Γ = 0.3", 0.3, "open"),
        ("Γ = 3", 3.0, "open"),
        ("Γ = 50 (lid)", 50.0, "lowered"),
    ] {
        let (pp, pw) = contacts(1.0, 0.2, 1.0, None);
        v.push(simple(
            name,
            container(
                &pp,
                &pw,
                "",
                &shake(50.0, Some(gamma), None, 0.2),
                lid,
                "",
                8,
            ),
            Expect::Within,
            Bound::Dissipative,
        ));
    }
    let (pp, pw) = contacts(1.0, 0.2, 1.0, None);
    v.push(simple(
        "X = 1e-7 m at 500 Hz",
        container(
            &pp,
            &pw,
            "",
            &shake(500.0, None, Some(1e-7), 0.1),
            "open",
            "",
            8,
        ),
        Expect::Within,
        Bound::Dissipative,
    ));
    let (pp, pw) = contacts(1e4, 0.2, 1.0, None);
    v.push(simple(
        "stiffness ×1e4, packing step left at 5e-5 s",
        container(
            &pp,
            &pw,
            "",
            &shake(50.0, Some(1.6), None, 0.05),
            "open",
            "",
            8,
        ),
        Expect::Refused("packing.time_step_s"),
        Bound::None,
    ));
    v.push(simple(
        "stiffness ×1e4, automatic step (packing 1e-6 s)",
        container(
            &pp,
            &pw,
            "",
            &shake(50.0, Some(1.6), None, 0.05),
            "open",
            "time_step_s = 1e-6\nmax_steps = 1000000",
            8,
        ),
        Expect::Within,
        Bound::Dissipative,
    ));
    let (pp, pw) = contacts(1.0, 0.2, 1.0, None);
    v.push(simple(
        "step 3 × the stable limit",
        container(&pp, &pw, "time_step_s = 1e-3", &base_shake, "open", "", 8),
        Expect::Refused("time_step_s"),
        Bound::None,
    ));
    let (pp, pw) = contacts(1.0, 0.0, 0.0, None);
    v.push(simple(
        "10 s energy drift (elastic, frictionless)",
        container(
            &pp,
            &pw,
            "",
            &shake(50.0, Some(0.3), None, 10.0),
            "open",
            "",
            4,
        ),
        Expect::Within,
        Bound::Elastic,
    ));
    for (name, vel) in [
        ("drop 0.1 m/s", 0.1),
        ("drop 1 m/s", 1.0),
        ("drop 10 m/s", 10.0),
        ("drop 100 m/s", 100.0),
    ] {
        // Above ~3 m/s the peak overlap of this sphere exceeds 0.1 R (Hertz's small strain).
        let expect = if vel >= 10.0 {
            Expect::Flagged("peak_overlap_m")
        } else {
            Expect::Within
        };
        v.push(Case {
            name,
            scene: drop_scene(vel, 1e-6),
            files: vec![("prony.csv", prony_csv(false))],
            expect,
            bound: Bound::Restitution,
        });
    }
    v.push(Case {
        name: "Prony contact τ = 1e-11 s at Δt = 1e-5 s",
        scene: drop_scene(2.036, 1e-5),
        files: vec![("prony.csv", prony_csv(true))],
        expect: Expect::Within,
        bound: Bound::Restitution,
    });
    v
}

/// Write a case's scene (and the files it reads) into `dir` and run it.
pub fn run_case(case: &Case, dir: &Path) -> Result<Outcome> {
    for (name, text) in &case.files {
        crate::io::write_atomic(&dir.join(name), text.as_bytes())?;
    }
    let path = dir.join("case.toml");
    crate::io::write_atomic(&path, case.scene.as_bytes())?;
    let doc = SceneDoc::read(&path)?;
    super::run(&doc, &RunOptions::default())
}

/// Whether `outcome` keeps `bound`; `Err` says how it breaks it.
pub fn judge(bound: Bound, outcome: &Outcome) -> std::result::Result<(), String> {
    match (&outcome.result, bound) {
        (_, Bound::None) => Ok(()),
        (SceneResult::Container(r), Bound::Dissipative) => {
            for p in &r.points {
                if p.power_w < -2.0 * p.power_w_uncertainty {
                    return Err(format!(
                        "dissipated power {:.3e} ± {:.1e} W < 0",
                        p.power_w, p.power_w_uncertainty
                    ));
                }
                if p.dissipated_j < 0.0 {
                    return Err(format!("dissipated energy {:.3e} J < 0", p.dissipated_j));
                }
                if p.ledger_closure_rel_error > checks::MAX_LEDGER_CLOSURE_REL {
                    return Err(format!(
                        "ledger closure {:.2e} > {}",
                        p.ledger_closure_rel_error,
                        checks::MAX_LEDGER_CLOSURE_REL
                    ));
                }
            }
            Ok(())
        }
        (SceneResult::Container(r), Bound::Elastic) => {
            for p in &r.points {
                let l = &p.ledger;
                let moved = l.wall_work_j.abs().max(
                    l.kinetic_translational_j
                        + l.kinetic_rotational_j
                        + l.spring_normal_j
                        + l.spring_shear_j,
                );
                if p.dissipated_j.abs() > 1e-9 * moved {
                    return Err(format!(
                        "an elastic, frictionless bed dissipated {:.3e} J",
                        p.dissipated_j
                    ));
                }
                if p.ledger_closure_rel_error > checks::MAX_LEDGER_CLOSURE_REL {
                    return Err(format!(
                        "energy drift {:.2e} of the energy moved > {}",
                        p.ledger_closure_rel_error,
                        checks::MAX_LEDGER_CLOSURE_REL
                    ));
                }
            }
            Ok(())
        }
        (SceneResult::DropTest(r), Bound::Restitution) => {
            if !(0.0..=1.0).contains(&r.coefficient_of_restitution) {
                return Err(format!(
                    "coefficient of restitution {:.4} outside [0, 1]",
                    r.coefficient_of_restitution
                ));
            }
            if r.contact_dissipated_j < 0.0 {
                return Err(format!(
                    "contact dissipated {:.3e} J < 0",
                    r.contact_dissipated_j
                ));
            }
            if r.energy_ledger_closure > checks::MAX_DROP_CLOSURE_REL {
                return Err(format!(
                    "ledger closure {:.2e} > {}",
                    r.energy_ledger_closure,
                    checks::MAX_DROP_CLOSURE_REL
                ));
            }
            Ok(())
        }
        (_, b) => Err(format!("bound {b:?} does not apply to this kind")),
    }
}

fn short(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(n).collect::<String>())
    }
}

/// Run a case in `dir` and make its table row.
pub fn row(case: &Case, dir: &Path) -> Row {
    let clock = crate::report::Stopwatch::start();
    let res = run_case(case, dir);
    let fmt = crate::report::fmt_num;
    let (time_step_s, closure, result, got, judged) = match &res {
        Ok(o) => {
            let (dt, cl, text) = match &o.result {
                SceneResult::Container(r) => {
                    let p = &r.points[0];
                    (
                        p.time_step_s,
                        p.ledger_closure_rel_error,
                        format!(
                            "P = {} ± {} W, dissipated {} J",
                            fmt(p.power_w),
                            fmt(p.power_w_uncertainty),
                            fmt(p.dissipated_j)
                        ),
                    )
                }
                SceneResult::DropTest(r) => (
                    r.time_step_s,
                    r.energy_ledger_closure,
                    format!(
                        "e = {}, overlap {} mm",
                        fmt(r.coefficient_of_restitution),
                        fmt(r.peak_overlap_m * 1e3)
                    ),
                ),
                _ => (f64::NAN, f64::NAN, String::new()),
            };
            let got = match o.warnings.first() {
                None => Expect::Within,
                Some(_) => Expect::Flagged(""),
            };
            (Some(dt), Some(cl), text, got, judge(case.bound, o))
        }
        Err(e) => (None, None, e.to_string(), Expect::Refused(""), Ok(())),
    };
    let mut verdict = match (&res, got) {
        (Ok(o), Expect::Flagged(_)) => format!(
            "flagged ({})",
            o.warnings
                .iter()
                .map(|w| w.quantity.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        (Err(_), _) => "refused".to_string(),
        _ => "ok".to_string(),
    };
    let expected = match (case.expect, &res) {
        (Expect::Within, Ok(o)) => o.warnings.is_empty(),
        (Expect::Flagged(q), Ok(o)) => o.warnings.iter().any(|w| w.quantity.ends_with(q)),
        (Expect::Refused(what), Err(e)) => e.to_string().contains(what),
        _ => false,
    };
    let mut pass = expected;
    if !expected {
        verdict.push_str(&format!("; FAIL: expected {:?}", case.expect));
    }
    if let Err(why) = judged {
        pass = false;
        verdict.push_str(&format!("; FAIL: {why}"));
    }
    Row {
        case: case.name.to_string(),
        time_step_s,
        closure,
        result: short(&result, 400),
        verdict,
        pass,
        run_time_s: clock.seconds(),
    }
}

/// The table of `rows` as text (case, step, closure, result, verdict).
pub fn table(rows: &[Row]) -> String {
    let fmt = |v: Option<f64>| v.map(crate::report::fmt_num).unwrap_or_else(|| "—".into());
    let mut s = String::from(
        "| case | step (s) | closure | result | verdict | time (s) |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.1} |\n",
            r.case,
            fmt(r.time_step_s),
            fmt(r.closure),
            r.result.replace('|', "/"),
            r.verdict,
            r.run_time_s
        ));
    }
    s
}
