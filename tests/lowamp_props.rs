//! Laws of the equivalent-solid model that hold for every input (proptest).

use grainrig::lowamp::{
    ConstantMaterial, CrossSection, FnMaterial, Grain, MediumInputs, ModalModel, ModalOptions,
    Mode, ModeSet, ModulusAt, Packing, PressureModel, WaltonPoisson,
};
use proptest::prelude::*;

fn modes(spec: &[(f64, f64)]) -> ModeSet {
    ModeSet::new(
        spec.iter()
            .enumerate()
            .map(|(i, &(f, m))| Mode {
                number: i + 1,
                frequency_hz: f,
                effective_mass_kg: m,
            })
            .collect(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Linear model: P(kX) = k² P(X) exactly (the amplitude independence of Table 4.1), and
    /// P ≥ 0, for any mode set, material law, frequency and modulus reading.
    #[test]
    fn power_is_quadratic_in_amplitude(
        spec in prop::collection::vec((20.0f64..800.0, 0.0f64..0.5), 1..40),
        slope in -0.3f64..0.6,
        eta0 in 0.0f64..1.5,
        f in 5.0f64..2000.0,
        x in 1e-9f64..1e-3,
        k in 1.0f64..1000.0,
        excitation in any::<bool>(),
    ) {
        let mat = FnMaterial(move |fr: f64| (1e5 * (fr / 100.0).powf(slope), eta0 * (1.0 + 0.1 * (fr / 100.0).ln().abs())));
        let o = ModalOptions {
            modulus_at: if excitation { ModulusAt::Excitation } else { ModulusAt::NaturalFrequency },
            ..Default::default()
        };
        let m = ModalModel::new(&mat, modes(&spec), o).unwrap();
        let p1 = m.power_w(f, x);
        let p2 = m.power_w(f, k * x);
        prop_assert!(p1 >= 0.0);
        if p1 > 0.0 {
            prop_assert!((p2 / (k * k * p1) - 1.0).abs() < 1e-11);
            prop_assert!((m.ceq_n_s_per_m(f, k * x) / m.ceq_n_s_per_m(f, x) - 1.0).abs() < 1e-11);
        }
    }

    /// An elastic solid (η = 0) dissipates nothing (eq 4-11, 4-12: c = 0).
    #[test]
    fn elastic_solid_dissipates_nothing(
        spec in prop::collection::vec((20.0f64..800.0, 0.0f64..0.5), 1..20),
        f in 5.0f64..2000.0,
    ) {
        let mat = ConstantMaterial { storage_modulus_pa: 1e5, loss_factor: 0.0 };
        let m = ModalModel::new(mat, modes(&spec), ModalOptions::default()).unwrap();
        prop_assert_eq!(m.power_w(f, 1e-6), 0.0);
    }

    /// The power of a mode set is the sum of the powers of its parts (decoupled SDOF units,
    /// eq 4-14), for a constant material.
    #[test]
    fn modes_add(
        a in prop::collection::vec((20.0f64..800.0, 0.0f64..0.5), 1..15),
        b in prop::collection::vec((20.0f64..800.0, 0.0f64..0.5), 1..15),
        f in 5.0f64..2000.0,
        eta in 0.01f64..1.0,
    ) {
        let mat = ConstantMaterial { storage_modulus_pa: 1e5, loss_factor: eta };
        let all: Vec<_> = a.iter().chain(b.iter()).copied().collect();
        let pa = ModalModel::new(mat, modes(&a), ModalOptions::default()).unwrap().power_w(f, 1e-6);
        let pb = ModalModel::new(mat, modes(&b), ModalOptions::default()).unwrap().power_w(f, 1e-6);
        let pab = ModalModel::new(mat, modes(&all), ModalOptions::default()).unwrap().power_w(f, 1e-6);
        prop_assert!((pab - pa - pb).abs() <= 1e-12 * pab.max(1e-300));
    }

    /// With a gravity pressure (hydrostatic or Janssen, both ∝ ρφ) E_eff ∝ φ (eq 4-1: K ∝
    /// (φ² p)^⅓) and ρ_eff ∝ φ (eq 4-4), so the wave speed (eq 4-5) does not depend on φ.
    #[test]
    fn wave_speed_independent_of_packing_fraction(
        phi1 in 0.3f64..0.74,
        phi2 in 0.3f64..0.74,
        e in 1e5f64..1e9,
        nu in 0.0f64..0.49,
        janssen in any::<bool>(),
        depth in 0.005f64..0.5,
    ) {
        let sec = CrossSection::Box { length_m: 0.19, width_m: 0.12 };
        let pm = if janssen { PressureModel::Janssen { redirection_factor: 0.7 } } else { PressureModel::Hydrostatic };
        let c = |phi: f64| {
            let rho = 1170.0 * phi;
            MediumInputs {
                grain: Grain { density_kg_m3: 1170.0, poisson_ratio: nu },
                packing: Packing { packing_fraction: phi, coordination_number: 6.0 },
                pressure_pa: pm.mean_pressure_pa(rho, 9.81, &sec, depth),
                walton_poisson: WaltonPoisson::Effective,
            }
            .medium(e)
            .wave_speed_m_s
        };
        prop_assert!((c(phi1) / c(phi2) - 1.0).abs() < 1e-12);
    }
}
