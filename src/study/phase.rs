//! Phase identification of a shaken bed: solid, transition, convection or gas, from
//! statistics measured over the steady part of a run.
//!
//! # The phases (thesis section 6.3.1, Figure 6.14 zones a–d; chapter 9 conclusions)
//! - **a, solid**: "particles are in contact permanently", friction dissipation "almost
//!   zero" — no sliding, nobody in flight, no expansion.
//! - **b, transition**: still a contact network, but friction rises "because of spinning of
//!   particles" — some contacts slide, hardly any flight.
//! - **c, convection**: "the particles slide and roll more freely over each other" and
//!   collide — much sliding or regular short flights, the bed expands.
//! - **d, gas**: "the particles separate from each other", they "spend more time out of
//!   contact" — most particle-time in flight, a sparse contact network.
//!
//! The thesis names the zones from the damping curve and its observations but gives no
//! numerical boundary. The thresholds of [`PhaseThresholds::default`] are therefore ours,
//! chosen to turn those words into tests on the four statistics (below), and are meant to be
//! calibrated against the container rig's measured statistics and the C_eq curve of
//! Figure 6.14 once both exist; a study file may set them (`[phase]`).
//!
//! # The statistics ([`BedStatistics`], result fields of the same names)
//! - `sliding_contact_fraction`: time average of (contacts at the Coulomb limit) / (active
//!   contacts), 0–1;
//! - `coordination_number`: time average of the mean number of contacts per particle;
//! - `time_out_of_contact_fraction`: time average of the fraction of particles touching
//!   nothing (no particle, no wall), 0–1;
//! - `bed_expansion_fraction`: rise of the bed's mean height (centre of mass above the
//!   floor) over its settled value, divided by the settled value.
//!
//! # Rule (first match wins)
//! 1. gas, if `time_out_of_contact_fraction ≥ gas_min_out_of_contact` (0.5) or
//!    `coordination_number < gas_max_coordination` (1.0);
//! 2. solid, if `sliding_contact_fraction ≤ solid_max_sliding` (0.02) and
//!    `time_out_of_contact_fraction ≤ solid_max_out_of_contact` (0.01) and
//!    `bed_expansion_fraction ≤ solid_max_expansion` (0.01);
//! 3. transition, if `sliding_contact_fraction ≤ transition_max_sliding` (0.2) and
//!    `time_out_of_contact_fraction ≤ transition_max_out_of_contact` (0.05) and
//!    `bed_expansion_fraction ≤ transition_max_expansion` (0.05);
//! 4. convection otherwise.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// The four phases of a vibrated granular bed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Zone a: permanent contacts, no sliding.
    Solid,
    /// Zone b: contact network with some sliding (spinning).
    Transition,
    /// Zone c: sliding, rolling and collisions.
    Convection,
    /// Zone d: particles mostly out of contact.
    Gas,
}

impl Phase {
    /// All phases in order of increasing agitation.
    pub const ALL: [Phase; 4] = [
        Phase::Solid,
        Phase::Transition,
        Phase::Convection,
        Phase::Gas,
    ];
    /// Lower-case name (`solid`, …).
    pub fn name(self) -> &'static str {
        match self {
            Phase::Solid => "solid",
            Phase::Transition => "transition",
            Phase::Convection => "convection",
            Phase::Gas => "gas",
        }
    }
    /// The thesis's zone letter (Figure 6.14).
    pub fn zone(self) -> char {
        match self {
            Phase::Solid => 'a',
            Phase::Transition => 'b',
            Phase::Convection => 'c',
            Phase::Gas => 'd',
        }
    }
}

/// Statistics measured over the steady part of a run (see the module doc for definitions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BedStatistics {
    /// Fraction of active contacts sliding (at the Coulomb limit), 0–1.
    pub sliding_contact_fraction: f64,
    /// Mean contacts per particle.
    pub coordination_number: f64,
    /// Fraction of particle-time with no contact, 0–1.
    pub time_out_of_contact_fraction: f64,
    /// Relative rise of the bed's mean height over its settled value.
    pub bed_expansion_fraction: f64,
}

/// Result field names of the four statistics, in [`BedStatistics`] order.
pub const STATISTIC_FIELDS: [&str; 4] = [
    "sliding_contact_fraction",
    "coordination_number",
    "time_out_of_contact_fraction",
    "bed_expansion_fraction",
];

impl BedStatistics {
    /// Pick the statistics out of a point's named results, if all four are there under one
    /// prefix: top level (`sliding_contact_fraction`, …) or one dotted section
    /// (`phase_statistics.sliding_contact_fraction`, … as the container rig reports them);
    /// the first prefix, in field order, that has all four.
    pub fn from_fields(fields: &[(String, f64)]) -> Option<BedStatistics> {
        let prefixes = fields.iter().filter_map(|(k, _)| {
            k.strip_suffix(STATISTIC_FIELDS[0])
                .filter(|p| p.is_empty() || p.ends_with('.'))
        });
        for prefix in prefixes {
            let get = |n: &str| {
                fields
                    .iter()
                    .find(|(k, _)| k.strip_prefix(prefix) == Some(n))
                    .map(|(_, v)| *v)
            };
            if let (Some(a), Some(b), Some(c), Some(d)) = (
                get(STATISTIC_FIELDS[0]),
                get(STATISTIC_FIELDS[1]),
                get(STATISTIC_FIELDS[2]),
                get(STATISTIC_FIELDS[3]),
            ) {
                return Some(BedStatistics {
                    sliding_contact_fraction: a,
                    coordination_number: b,
                    time_out_of_contact_fraction: c,
                    bed_expansion_fraction: d,
                });
            }
        }
        None
    }
}

/// Boundaries between the phases (see the module doc for the rule).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhaseThresholds {
    /// Gas when at least this fraction of particle-time is out of contact.
    pub gas_min_out_of_contact: f64,
    /// Gas when the coordination number is below this.
    pub gas_max_coordination: f64,
    /// Solid needs at most this sliding-contact fraction …
    pub solid_max_sliding: f64,
    /// … at most this time out of contact …
    pub solid_max_out_of_contact: f64,
    /// … and at most this bed expansion.
    pub solid_max_expansion: f64,
    /// Transition needs at most this sliding-contact fraction …
    pub transition_max_sliding: f64,
    /// … at most this time out of contact …
    pub transition_max_out_of_contact: f64,
    /// … and at most this bed expansion (else convection).
    pub transition_max_expansion: f64,
}

impl Default for PhaseThresholds {
    fn default() -> Self {
        Self {
            gas_min_out_of_contact: 0.5,
            gas_max_coordination: 1.0,
            solid_max_sliding: 0.02,
            solid_max_out_of_contact: 0.01,
            solid_max_expansion: 0.01,
            transition_max_sliding: 0.2,
            transition_max_out_of_contact: 0.05,
            transition_max_expansion: 0.05,
        }
    }
}

impl PhaseThresholds {
    /// Check the thresholds are ordered (solid inside transition) and in range.
    pub fn validate(&self) -> Result<()> {
        let frac = [
            ("gas_min_out_of_contact", self.gas_min_out_of_contact),
            ("solid_max_sliding", self.solid_max_sliding),
            ("solid_max_out_of_contact", self.solid_max_out_of_contact),
            ("transition_max_sliding", self.transition_max_sliding),
            (
                "transition_max_out_of_contact",
                self.transition_max_out_of_contact,
            ),
        ];
        for (n, v) in frac {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::Invalid(format!("[phase] {n} = {v} must be in 0..1")));
            }
        }
        if !(self.gas_max_coordination >= 0.0 && self.solid_max_expansion >= 0.0) {
            return Err(Error::Invalid(
                "[phase] gas_max_coordination and solid_max_expansion must not be negative".into(),
            ));
        }
        if self.solid_max_sliding > self.transition_max_sliding
            || self.solid_max_out_of_contact > self.transition_max_out_of_contact
            || self.solid_max_expansion > self.transition_max_expansion
            || self.transition_max_out_of_contact > self.gas_min_out_of_contact
        {
            return Err(Error::Invalid(
                "[phase] thresholds out of order: need solid ≤ transition limits and \
                 transition_max_out_of_contact ≤ gas_min_out_of_contact"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// Classify one point (see the module doc for the rule and its source).
pub fn classify(s: &BedStatistics, t: &PhaseThresholds) -> Result<Phase> {
    let vals = [
        s.sliding_contact_fraction,
        s.coordination_number,
        s.time_out_of_contact_fraction,
        s.bed_expansion_fraction,
    ];
    for (n, v) in STATISTIC_FIELDS.iter().zip(vals) {
        if !v.is_finite() {
            return Err(Error::Invalid(format!("phase: {n} = {v} is not finite")));
        }
    }
    for (n, v) in [
        (STATISTIC_FIELDS[0], s.sliding_contact_fraction),
        (STATISTIC_FIELDS[2], s.time_out_of_contact_fraction),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(Error::Invalid(format!(
                "phase: {n} = {v} is a fraction and must be in 0..1"
            )));
        }
    }
    if s.coordination_number < 0.0 {
        return Err(Error::Invalid(format!(
            "phase: coordination_number = {} must not be negative",
            s.coordination_number
        )));
    }
    Ok(
        if s.time_out_of_contact_fraction >= t.gas_min_out_of_contact
            || s.coordination_number < t.gas_max_coordination
        {
            Phase::Gas
        } else if s.sliding_contact_fraction <= t.solid_max_sliding
            && s.time_out_of_contact_fraction <= t.solid_max_out_of_contact
            && s.bed_expansion_fraction <= t.solid_max_expansion
        {
            Phase::Solid
        } else if s.sliding_contact_fraction <= t.transition_max_sliding
            && s.time_out_of_contact_fraction <= t.transition_max_out_of_contact
            && s.bed_expansion_fraction <= t.transition_max_expansion
        {
            Phase::Transition
        } else {
            Phase::Convection
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(sl: f64, z: f64, out: f64, exp: f64) -> BedStatistics {
        BedStatistics {
            sliding_contact_fraction: sl,
            coordination_number: z,
            time_out_of_contact_fraction: out,
            bed_expansion_fraction: exp,
        }
    }

    #[test]
    fn constructed_beds_land_in_their_zones() {
        let t = PhaseThresholds::default();
        // Zone a: a settled bed (Z ≈ 5), nothing slides or flies.
        assert_eq!(classify(&st(0.0, 5.2, 0.0, 0.0), &t).unwrap(), Phase::Solid);
        // Zone b: 8 % of contacts slide (spinning), the network holds.
        assert_eq!(
            classify(&st(0.08, 4.9, 0.002, 0.004), &t).unwrap(),
            Phase::Transition
        );
        // Zone c: 40 % sliding, 15 % of particle-time in flight, bed 10 % higher.
        assert_eq!(
            classify(&st(0.4, 3.0, 0.15, 0.1), &t).unwrap(),
            Phase::Convection
        );
        // Zone c also when sliding is low but flights are regular.
        assert_eq!(
            classify(&st(0.1, 3.5, 0.1, 0.03), &t).unwrap(),
            Phase::Convection
        );
        // Zone d: most particle-time out of contact …
        assert_eq!(classify(&st(0.3, 1.5, 0.7, 0.8), &t).unwrap(), Phase::Gas);
        // … or a sparse network.
        assert_eq!(classify(&st(0.3, 0.6, 0.3, 0.4), &t).unwrap(), Phase::Gas);
    }

    #[test]
    fn boundaries_are_inclusive_as_stated() {
        let t = PhaseThresholds::default();
        assert_eq!(
            classify(&st(0.02, 5.0, 0.01, 0.01), &t).unwrap(),
            Phase::Solid
        );
        assert_eq!(
            classify(&st(0.0201, 5.0, 0.0, 0.0), &t).unwrap(),
            Phase::Transition
        );
        assert_eq!(
            classify(&st(0.2, 5.0, 0.05, 0.05), &t).unwrap(),
            Phase::Transition
        );
        assert_eq!(
            classify(&st(0.2001, 5.0, 0.0, 0.0), &t).unwrap(),
            Phase::Convection
        );
        assert_eq!(classify(&st(0.0, 5.0, 0.5, 0.0), &t).unwrap(), Phase::Gas);
        assert_eq!(
            classify(&st(0.0, 5.0, 0.4999, 0.0), &t).unwrap(),
            Phase::Convection
        );
    }

    #[test]
    fn statistics_are_found_under_one_prefix() {
        let f = |v: &[(&str, f64)]| -> Vec<(String, f64)> {
            v.iter().map(|(k, x)| (k.to_string(), *x)).collect()
        };
        // A stray top-level coordination number (whole-run counter) does not mix with the
        // four under `phase_statistics.`.
        let r = f(&[
            ("coordination_number", 9.0),
            ("phase_statistics.sliding_contact_fraction", 0.1),
            ("phase_statistics.coordination_number", 4.0),
            ("phase_statistics.time_out_of_contact_fraction", 0.02),
            ("phase_statistics.bed_expansion_fraction", 0.03),
        ]);
        assert_eq!(
            BedStatistics::from_fields(&r),
            Some(st(0.1, 4.0, 0.02, 0.03))
        );
        let top = f(&[
            ("sliding_contact_fraction", 0.1),
            ("coordination_number", 4.0),
            ("time_out_of_contact_fraction", 0.02),
            ("bed_expansion_fraction", 0.03),
        ]);
        assert_eq!(
            BedStatistics::from_fields(&top),
            Some(st(0.1, 4.0, 0.02, 0.03))
        );
        assert_eq!(BedStatistics::from_fields(&r[..4]), None);
    }

    #[test]
    fn bad_statistics_and_thresholds_are_errors() {
        let t = PhaseThresholds::default();
        assert!(classify(&st(f64::NAN, 5.0, 0.0, 0.0), &t).is_err());
        assert!(classify(&st(1.5, 5.0, 0.0, 0.0), &t).is_err());
        assert!(classify(&st(0.0, -1.0, 0.0, 0.0), &t).is_err());
        let bad = PhaseThresholds {
            solid_max_sliding: 0.5,
            ..PhaseThresholds::default()
        };
        assert!(bad.validate().is_err());
        assert!(PhaseThresholds::default().validate().is_ok());
    }
}
