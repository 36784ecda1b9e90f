//! The stability matrix (issue 14.2): every case of `grainrig::scene::stability::cases()`
//! — walls of 1e8 N/m with the automatic step; ζ = 0, 1, 2, 3; μ = 0, 10, 100; Γ = 1e-3,
//! 0.3, 3, 50; 1e-7 m at 500 Hz; stiffness × 1e4 (packing step refused by name, then run);
//! a step above the stable limit; a 10 s run for energy drift; the drop test at 0.1–100 m/s;
//! a Prony contact with τ = 1e-11 s at Δt = 1e-5 s — run through the scene layer and
//! checked here against physical bounds (not against the code's own numbers):
//!
//! - every reported number is finite (walked in the JSON the run prints);
//! - the DEM ledger closes within 5 % (section 6.3's energy balance), the drop's within 1e-3;
//! - a dissipative bed dissipates a non-negative power over whole cycles (within 2σ) and a
//!   non-negative energy; an elastic, frictionless bed dissipates nothing (exactly: no
//!   dashpot, no slip work) and its 10 s energy drift stays within the closure limit;
//! - a drop's coefficient of restitution lies in [0, 1]; one at 100 m/s on a 15.1 mm
//!   sphere is flagged (its overlap exceeds 10 % of the radius: Hertz's small-strain
//!   assumption, eq 5-4, no longer holds);
//! - a refused case names the step it refuses (`packing.time_step_s`, `time_step_s`).
//!
//! The whole matrix runs in about a minute on one core (`grainrig stability` prints it).

mod common;

use grainrig::scene::stability::{cases, run_case, Case, Expect};
use grainrig::scene::{Outcome, SceneResult};

fn case(name: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no stability case named {name:?}"))
}

/// Every number in the printed JSON is a finite number, never null.
fn assert_json_finite(o: &Outcome, name: &str) {
    fn walk(path: &str, v: &serde_json::Value, name: &str) {
        match v {
            serde_json::Value::Null => panic!("{name}: null at {path}"),
            serde_json::Value::Number(n) => {
                assert!(
                    n.as_f64().is_some_and(f64::is_finite),
                    "{name}: {path} = {n}"
                )
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(&format!("{path}.{i}"), x, name)
                }
            }
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    walk(&format!("{path}.{k}"), x, name)
                }
            }
            _ => {}
        }
    }
    walk("", &o.report.to_json(), name);
}

/// Run a case that must give a result and check the bounds of its kind.
fn bounded(name: &str, elastic: bool) -> Outcome {
    let c = case(name);
    let dir = common::scratch();
    let o = run_case(&c, dir.path()).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_json_finite(&o, name);
    match &o.result {
        SceneResult::Container(r) => {
            for p in &r.points {
                assert!(
                    p.ledger_closure_rel_error <= 0.05,
                    "{name}: ledger closure {}",
                    p.ledger_closure_rel_error
                );
                assert!(p.time_step_s > 0.0 && p.time_step_s.is_finite());
                if elastic {
                    assert_eq!(p.dissipated_j, 0.0, "{name}: an elastic bed dissipated");
                    assert_eq!(p.power_w, 0.0, "{name}: an elastic bed dissipated power");
                    assert!(
                        p.ledger.wall_work_j.abs() > 0.0 || p.ledger.kinetic_translational_j > 0.0
                    );
                } else {
                    assert!(
                        p.dissipated_j >= 0.0,
                        "{name}: dissipated {}",
                        p.dissipated_j
                    );
                    assert!(
                        p.power_w >= -2.0 * p.power_w_uncertainty,
                        "{name}: P = {} ± {} W",
                        p.power_w,
                        p.power_w_uncertainty
                    );
                }
            }
        }
        SceneResult::DropTest(r) => {
            assert!(
                (0.0..=1.0).contains(&r.coefficient_of_restitution),
                "{name}: e = {}",
                r.coefficient_of_restitution
            );
            assert!(r.contact_dissipated_j >= 0.0);
            assert!(
                r.energy_ledger_closure <= 1e-3,
                "{name}: closure {}",
                r.energy_ledger_closure
            );
        }
        other => panic!("{name}: unexpected kind {other:?}"),
    }
    match c.expect {
        Expect::Within => assert!(o.warnings.is_empty(), "{name}: warnings {:?}", o.warnings),
        Expect::Flagged(q) => assert!(
            o.warnings.iter().any(|w| w.quantity == q),
            "{name}: expected a warning on {q}, got {:?}",
            o.warnings
        ),
        Expect::Refused(_) => panic!("{name}: expected a refusal"),
    }
    o
}

fn refused(name: &str, names: &str) {
    let c = case(name);
    let dir = common::scratch();
    match run_case(&c, dir.path()) {
        Ok(_) => panic!("{name}: ran, expected a refusal naming {names}"),
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains(names), "{name}: {m}");
            assert!(m.contains("stable limit"), "{name}: {m}");
        }
    }
}

#[test]
fn walls_1e8_automatic_step() {
    bounded("walls 1e8 N/m, automatic step (packing 5e-7 s)", false);
}
#[test]
fn damping_ratio_0() {
    bounded("ζ = 0 (μ = 1)", false);
}
#[test]
fn damping_ratio_1() {
    bounded("ζ = 1 (packing 1e-5 s)", false);
}
#[test]
fn damping_ratio_2() {
    bounded("ζ = 2 (packing 2e-6 s)", false);
}
#[test]
fn damping_ratio_3() {
    bounded("ζ = 3 (packing 2e-6 s)", false);
}
/// The damped step limit refuses the packing's fixed 5e-5 s at ζ = 3, naming the key and
/// the damping ratio that shortened the limit.
#[test]
fn damping_ratio_3_packing_step_refused_by_name() {
    let name = "ζ = 3, packing step left at 5e-5 s";
    refused(name, "packing.time_step_s");
    let dir = common::scratch();
    let m = run_case(&case(name), dir.path()).unwrap_err().to_string();
    assert!(m.contains("by its damping ratio ζ = "), "{m}");
}
#[test]
fn friction_0() {
    bounded("μ = 0", false);
}
#[test]
fn friction_10() {
    bounded("μ = 10", false);
}
#[test]
fn friction_100() {
    bounded("μ = 100", false);
}
#[test]
fn elastic_frictionless_bed_dissipates_nothing() {
    bounded("elastic, frictionless (ζ = 0, μ = 0)", true);
}
#[test]
fn gamma_1e_3() {
    bounded("Γ = 1e-3", false);
}
#[test]
fn gamma_0_3() {
    bounded("Γ = 0.3", false);
}
#[test]
fn gamma_3() {
    bounded("Γ = 3", false);
}
#[test]
fn gamma_50_lid() {
    bounded("Γ = 50 (lid)", false);
}
#[test]
fn amplitude_1e_7_at_500_hz() {
    bounded("X = 1e-7 m at 500 Hz", false);
}
#[test]
fn stiffness_1e4_packing_step_refused_by_name() {
    refused(
        "stiffness ×1e4, packing step left at 5e-5 s",
        "packing.time_step_s",
    );
}
#[test]
fn stiffness_1e4_runs() {
    bounded("stiffness ×1e4, automatic step (packing 1e-6 s)", false);
}
#[test]
fn step_above_the_limit_refused_by_name() {
    refused("step 3 × the stable limit", "time_step_s");
}
#[test]
fn ten_seconds_energy_drift() {
    bounded("10 s energy drift (elastic, frictionless)", true);
}
#[test]
fn drop_0_1() {
    bounded("drop 0.1 m/s", false);
}
#[test]
fn drop_1() {
    bounded("drop 1 m/s", false);
}
#[test]
fn drop_10() {
    bounded("drop 10 m/s", false);
}
#[test]
fn drop_100_flagged() {
    let o = bounded("drop 100 m/s", false);
    let SceneResult::DropTest(r) = &o.result else {
        unreachable!()
    };
    // 15.1 mm sphere: radius 7.55 mm; the flag is on δ > 0.1 R.
    assert!(r.peak_overlap_m > 0.1 * 7.55e-3, "{}", r.peak_overlap_m);
}
#[test]
fn prony_tau_1e_11_at_1e_5() {
    bounded("Prony contact τ = 1e-11 s at Δt = 1e-5 s", false);
}

/// Every case of the library's matrix has a test here (a new case needs one).
#[test]
fn every_case_is_tested() {
    assert_eq!(cases().len(), 24, "add a test for the new stability case");
}
