//! SDOF sliding model (thesis section 8.2, Figure 8.1): loops and the energy map, the loop
//! area always taken by the loop analyser from the sampled trace.
//! References are analytic: eq 3-29 (stuck slider: W = π c ω X² = π η k X²) and the Jenkins
//! element's parallelogram (η = 0: W = 4 μN (X − μN/k), zero if μN ≥ kX).

mod common;

use common::scene::{as_sdof, doc, doc_in, run};
use grainrig::rig::sdof::{energy, energy_map, MapSpec, SdofScene, SliderParams};
use grainrig::scene::{sdof_slider, RunOptions};
use std::path::Path;

/// Jenkins element (spring k in series with a Coulomb slider at μN), η = 0: the
/// parallelogram loop 4μN(X − μN/k), and no loop (0) when μN ≥ kX — written here, not
/// taken from the crate.
fn jenkins_energy_j(k: f64, slip_force_n: f64, x: f64) -> f64 {
    (4.0 * slip_force_n * (x - slip_force_n / k)).max(0.0)
}

fn params(mu: f64, eta: f64) -> SliderParams {
    SliderParams {
        stiffness_n_per_m: 1000.0,
        normal_force_n: 1.0,
        friction_coefficient: mu,
        loss_factor: eta,
        amplitude_m: 1e-3,
        frequency_hz: 10.0,
        ramp_cycles: 2.0,
        steady_cycles: 3,
        samples_per_cycle: 400,
    }
}

#[test]
fn large_friction_gives_the_viscous_ellipse_eq_3_29_within_half_a_percent() {
    for eta in [0.05, 0.3, 0.6, 1.2] {
        let p = params(50.0, eta);
        let (e, _) = energy(&p).unwrap();
        let c = p.damping_n_s_per_m();
        let w = 2.0 * std::f64::consts::PI * p.frequency_hz;
        let want = std::f64::consts::PI * c * w * p.amplitude_m.powi(2);
        assert!(
            (e.energy_per_cycle_j / want - 1.0).abs() < 0.005,
            "η = {eta}: {} vs {want}",
            e.energy_per_cycle_j
        );
        assert_eq!(e.friction_work_j, 0.0, "the slider must stay stuck");
        // and the loop is the Kelvin–Voigt ellipse: slope k, loss factor η
        assert!((e.stiffness_n_per_m / 1000.0 - 1.0).abs() < 0.005);
        assert!((e.loss_factor.unwrap() / eta - 1.0).abs() < 0.005);
    }
}

#[test]
fn zero_loss_factor_gives_the_coulomb_parallelogram() {
    for mu in [0.05, 0.2, 0.5, 0.9] {
        let p = params(mu, 0.0);
        let (e, _) = energy(&p).unwrap();
        let fs = mu * 1.0;
        let want = 4.0 * fs * (1e-3 - fs / 1000.0);
        assert!(
            (e.energy_per_cycle_j / want - 1.0).abs() < 0.005,
            "μ = {mu}: {} vs {want}",
            e.energy_per_cycle_j
        );
        assert!((e.friction_work_j / want - 1.0).abs() < 1e-9, "ledger");
    }
    // μN ≥ kX: never slips, purely elastic, no loop
    let (e, _) = energy(&params(1.2, 0.0)).unwrap();
    assert!(e.energy_per_cycle_j.abs() < 1e-12);
}

#[test]
fn frictionless_slider_transmits_no_force() {
    let (e, run) = energy(&params(0.0, 0.8)).unwrap();
    assert_eq!(e.energy_per_cycle_j, 0.0);
    assert!(run
        .trace
        .channel("force_n")
        .unwrap()
        .iter()
        .all(|f| *f == 0.0));
}

/// The internal ledger (friction μN|Δs| + dashpot ∫c u̇² dt, integrated in closed form) and
/// the analyser's loop area agree in the mixed regime too.
#[test]
fn ledger_matches_loop_area_when_both_mechanisms_act() {
    for (mu, eta) in [(0.6, 1.0), (0.2, 0.1), (0.9, 0.5)] {
        let (e, _) = energy(&params(mu, eta)).unwrap();
        let ledger = e.friction_work_j + e.viscous_work_j;
        assert!(e.friction_work_j > 0.0 && e.viscous_work_j > 0.0);
        assert!(
            (e.energy_per_cycle_j / ledger - 1.0).abs() < 1e-3,
            "μ {mu} η {eta}: {} vs {ledger}",
            e.energy_per_cycle_j
        );
    }
}

fn small_scene() -> SdofScene {
    let d = doc(
        Path::new("t.toml"),
        r#"
kind = "sdof-slider"
stiffness_n_per_m = 1000.0
normal_force_n = 1.0
amplitude_m = 1.0e-3
frequency_hz = 10.0
steady_cycles = 2
samples_per_cycle = 200
[map]
friction_coefficient = [0.0, 1.4]
friction_steps = 8
loss_factor = [0.0, 1.2]
loss_factor_steps = 7
"#,
    );
    sdof_slider::load(&d).unwrap()
}

#[test]
fn energy_map_is_the_same_on_one_and_two_threads() {
    let s = small_scene();
    let m: &MapSpec = s.map.as_ref().unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| energy_map(&s, m, 1).unwrap());
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| energy_map(&s, m, 1).unwrap());
    // bit-identical (compared as bits: the μ = 0 row has an undefined loop loss factor, NaN)
    let bits = |m: &grainrig::rig::sdof::EnergyMap| -> Vec<u64> {
        m.cells
            .iter()
            .flatten()
            .flat_map(|c| {
                [
                    c.energy_per_cycle_j,
                    c.stiffness_n_per_m,
                    c.loss_factor.unwrap_or(f64::NAN),
                    c.friction_work_j,
                    c.viscous_work_j,
                ]
            })
            .map(f64::to_bits)
            .collect()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(one.mus.len(), 8);
    assert_eq!(one.etas.len(), 7);
    // μ = 0 row dissipates nothing (no force through a frictionless slider); the η = 0
    // column follows the Jenkins parallelogram (k = 1000 N/m, N = 1 N, X = 1 mm): within
    // 1e-6 J of the 4 mJ scale, i.e. 0.5 % of the largest cell (μ = 0.4: 1.44 mJ).
    assert!(one.cells[0].iter().all(|c| c.energy_per_cycle_j == 0.0));
    assert_eq!(one.etas[0], 0.0);
    for (i, mu) in one.mus.iter().enumerate() {
        let want = jenkins_energy_j(1000.0, mu * 1.0, 1e-3);
        let got = one.cells[i][0].energy_per_cycle_j;
        assert!((got - want).abs() < 1e-6, "μ = {mu}: {got} vs {want}");
    }
}

/// Outputs are named `<scene stem>-<what>.<ext>`; the typed result carries the loop and map
/// summaries, each with its error estimate.
#[test]
fn run_writes_the_map_csv_and_figures() {
    let dir = common::scratch();
    let d = doc_in(
        dir.path(),
        "map.toml",
        r#"
kind = "sdof-slider"
stiffness_n_per_m = 1000.0
normal_force_n = 1.0
amplitude_m = 1.0e-3
frequency_hz = 10.0
steady_cycles = 2
samples_per_cycle = 100
[[loops]]
friction_coefficient = 0.6
loss_factor = 1.0
[map]
friction_coefficient = [0.0, 1.4]
friction_steps = 4
loss_factor = [0.0, 1.2]
loss_factor_steps = 3
"#,
    );
    let opts = RunOptions {
        out_dir: Some(dir.path().join("out")),
        plot_dir: Some(dir.path().join("plots")),
        ..Default::default()
    };
    let r = as_sdof(run(&d, &opts));
    let csv = std::fs::read_to_string(dir.path().join("out/map-energy-map.csv")).unwrap();
    assert!(csv.starts_with("friction_coefficient,loss_factor,energy_per_cycle_j"));
    assert_eq!(csv.lines().count(), 1 + 4 * 3);
    for f in ["map-energy-map.png", "map-loops.png", "map-history.png"] {
        assert!(dir.path().join("plots").join(f).exists(), "{f}");
    }
    assert!(r.run_time_s > 0.0);
    assert_eq!(r.files_written.len(), 4, "{:?}", r.files_written);
    let m = r.map.as_ref().unwrap();
    assert_eq!(m.points, 12);
    // The map's own analytic edge: the η = 0 column against the Jenkins parallelogram
    // (written here), within the 2× sample-rate error estimate the run reports plus 0.5 %.
    assert_eq!(m.map.etas[0], 0.0);
    for (i, mu) in m.map.mus.iter().enumerate() {
        let want = jenkins_energy_j(1000.0, *mu, 1e-3);
        let got = m.map.cells[i][0].energy_per_cycle_j;
        assert!(
            (got - want).abs() <= m.energy_error_j + 5e-3 * want + 1e-12,
            "μ = {mu}"
        );
    }
    assert!(m.energy_error_j.is_finite() && m.energy_error_j >= 0.0);
    // The loop (μ = 0.6, η = 1.0: both mechanisms act): loop area = ledger within 1e-3.
    let l = &r.loops[0];
    let ledger = l.ledger_friction_work_j + l.ledger_viscous_work_j;
    assert!((l.energy_per_cycle_j / ledger - 1.0).abs() < 1e-3, "{l:?}");
    assert!(l.energy_per_cycle_j_uncertainty.is_finite());
}

#[test]
fn bad_scenes_are_refused_with_the_field() {
    let base = "kind = \"sdof-slider\"\nstiffness_n_per_m = 1000.0\nnormal_force_n = 1.0\namplitude_m = 1e-3\nfrequency_hz = 10.0\n[[loops]]\nfriction_coefficient = 0.5\nloss_factor = 0.5\n";
    for (from, to, field) in [
        (
            "stiffness_n_per_m = 1000.0",
            "stiffness_n_per_m = 0.0",
            "stiffness_n_per_m",
        ),
        (
            "friction_coefficient = 0.5",
            "friction_coefficient = -0.5",
            "friction_coefficient",
        ),
        (
            "frequency_hz = 10.0",
            "frequency_hz = 10.0\nsamples_per_cycle = 3",
            "samples_per_cycle",
        ),
        (
            "frequency_hz = 10.0",
            "frequency_hz = 10.0\ncolour = 1",
            "colour",
        ),
    ] {
        let text = base.replace(from, to);
        let e = sdof_slider::load(&doc(Path::new("b.toml"), &text))
            .err()
            .unwrap_or_else(|| panic!("accepted {to}"));
        let e = common::input_err(e);
        assert_eq!(e.file, Path::new("b.toml"), "{e}");
        assert!(e.field.as_deref().unwrap_or("").ends_with(field), "{e}");
        // the line of the offending key (the first line containing it)
        let line = text
            .lines()
            .position(|l| l.starts_with(field))
            .map(|i| i + 1);
        assert_eq!(e.line, line, "{e}");
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Eq 3-29 for any stuck slider (μN above the peak Kelvin–Voigt force kX√(1+η²)).
        #[test]
        fn stuck_slider_dissipates_pi_eta_k_x2(
            k in 10.0f64..1e6, x in 1e-6f64..1e-2, f in 0.5f64..500.0, eta in 0.0f64..1.5,
            margin in 1.01f64..10.0,
        ) {
            let n = margin * k * x * (1.0 + eta * eta).sqrt();
            let p = SliderParams {
                stiffness_n_per_m: k, normal_force_n: n, friction_coefficient: 1.0,
                loss_factor: eta, amplitude_m: x, frequency_hz: f, ramp_cycles: 1.5,
                steady_cycles: 2, samples_per_cycle: 200,
            };
            let (e, _) = energy(&p).unwrap();
            let want = std::f64::consts::PI * eta * k * x * x;
            prop_assert!((e.energy_per_cycle_j - want).abs() <= 0.005 * want + 1e-12 * k * x * x);
        }

        /// The Jenkins parallelogram 4μN(X − μN/k) for any η = 0 slider that slips.
        #[test]
        fn coulomb_slider_dissipates_the_parallelogram(
            k in 10.0f64..1e6, x in 1e-6f64..1e-2, f in 0.5f64..500.0, frac in 0.02f64..0.98,
        ) {
            let n = frac * k * x;
            let p = SliderParams {
                stiffness_n_per_m: k, normal_force_n: n, friction_coefficient: 1.0,
                loss_factor: 0.0, amplitude_m: x, frequency_hz: f, ramp_cycles: 2.0,
                steady_cycles: 2, samples_per_cycle: 400,
            };
            let (e, _) = energy(&p).unwrap();
            let want = 4.0 * n * (x - n / k);
            prop_assert!((e.energy_per_cycle_j / want - 1.0).abs() < 0.005,
                "{} vs {want}", e.energy_per_cycle_j);
        }
    }
}
