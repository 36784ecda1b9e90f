//! Mixed beds: particle species with their own contact law (the thesis's future work,
//! section 9.2: particles of two sizes and materials). [`Mixed`] composes one law of any
//! family per species pair — particle–particle pairs (0,0), (0,1), (1,1), or particle–wall
//! contacts by the particle's species — into one [`ContactLaw`], so the DEM engine stays
//! monomorphised over a single law type. Each contact's coefficients carry the index of its
//! pair's law, chosen once from the bodies' species ([`Bodies::species_a`], `species_b`); a
//! step is the part law's step. States are the part law's, so the contact table stays flat.
//!
//! Up to [`MAX_SPECIES`] species. A single-species bed does not use this wrapper.
//!
//! How the parts of unlike pairs are set is the caller's (the container scene takes the
//! linear law's series rule, [`crate::rig::container::species`]).

use super::law::{
    Bodies, ContactLaw, Dissipation, NormalLaw, NormalStep, TangentialLaw, TangentialStep,
};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Most species a mixed bed holds.
pub const MAX_SPECIES: usize = 2;

/// Number of unordered species pairs.
pub const PAIRS: usize = MAX_SPECIES * (MAX_SPECIES + 1) / 2;

/// Index of the unordered species pair (a, b) in a pair table: (0,0) → 0, (0,1) → 1,
/// (1,1) → 2.
#[inline]
pub fn pair_index(a: u8, b: u8) -> usize {
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    let (lo, hi) = (lo as usize, hi as usize);
    // Row-major upper triangle.
    lo * MAX_SPECIES - lo * (lo + 1) / 2 + hi
}

/// Whether a table is indexed by species pair (particle–particle) or by the particle's
/// species alone (particle–wall, the wall being body a).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Table {
    /// Particle–particle: [`pair_index`].
    Pairs,
    /// Particle–wall: body b's species.
    Walls,
}

/// One part law per species pair (or per species against a wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixed<L> {
    /// The laws, indexed as [`Table`] says.
    pub laws: [L; PAIRS],
    /// How the table is indexed.
    pub table: Table,
}

/// The normal parts of a [`Mixed`] law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedNormal<N> {
    parts: [N; PAIRS],
    table: Table,
}

/// The tangential parts of a [`Mixed`] law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedTangential<T> {
    parts: [T; PAIRS],
    table: Table,
}

fn index(table: Table, bodies: &Bodies) -> usize {
    match table {
        Table::Pairs => pair_index(bodies.species_a, bodies.species_b),
        Table::Walls => bodies.species_b as usize,
    }
    .min(PAIRS - 1)
}

/// A contact's coefficients under a mixed law: its part's index and that part's coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Indexed<C> {
    /// Index of the part law.
    pub part: u8,
    /// The part's coefficients.
    pub coeffs: C,
}

/// The part law a contact's coefficients name (an index past the table takes the last).
#[inline(always)]
fn part<'a, P, C>(parts: &'a [P; PAIRS], c: &Indexed<C>) -> &'a P {
    &parts[(c.part as usize).min(PAIRS - 1)]
}

impl<N: NormalLaw> MixedNormal<N> {
    #[inline(always)]
    fn part(&self, c: &Indexed<N::Coeffs>) -> &N {
        part(&self.parts, c)
    }
}

impl<T: TangentialLaw> MixedTangential<T> {
    #[inline(always)]
    fn part(&self, c: &Indexed<T::Coeffs>) -> &T {
        part(&self.parts, c)
    }
}

impl<N: NormalLaw> NormalLaw for MixedNormal<N> {
    type Coeffs = Indexed<N::Coeffs>;
    type State = N::State;

    fn coefficients(&self, bodies: &Bodies) -> Self::Coeffs {
        let i = index(self.table, bodies);
        Indexed {
            part: i as u8,
            coeffs: self.parts[i].coefficients(bodies),
        }
    }

    #[inline(always)]
    fn step(
        &self,
        c: &Self::Coeffs,
        s: &mut N::State,
        overlap_m: f64,
        overlap_rate_m_s: f64,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> NormalStep {
        self.part(c)
            .step(&c.coeffs, s, overlap_m, overlap_rate_m_s, dt_s, dissipated)
    }

    fn separate(
        &self,
        c: &Self::Coeffs,
        s: &mut N::State,
        overlap_m: f64,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> f64 {
        self.part(c)
            .separate(&c.coeffs, s, overlap_m, dt_s, dissipated)
    }

    #[inline(always)]
    fn apart(&self, s: &mut N::State) {
        // Every part of one family resets its state the same way; the first stands for all.
        self.parts[0].apart(s);
    }

    #[inline(always)]
    fn remembers(&self, s: &N::State) -> bool {
        // A part's memory test reads only the state, the same for every part of a family.
        self.parts[0].remembers(s)
    }

    fn recover(
        &self,
        c: &Self::Coeffs,
        s: &mut N::State,
        overlap_m: f64,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) {
        self.part(c)
            .recover(&c.coeffs, s, overlap_m, dt_s, dissipated)
    }

    fn stored_energy(&self, c: &Self::Coeffs, s: &N::State, overlap_m: f64) -> f64 {
        self.part(c).stored_energy(&c.coeffs, s, overlap_m)
    }

    fn stiffness(&self, c: &Self::Coeffs, overlap_m: f64) -> f64 {
        self.part(c).stiffness(&c.coeffs, overlap_m)
    }

    fn damping(&self, c: &Self::Coeffs, overlap_m: f64) -> f64 {
        self.part(c).damping(&c.coeffs, overlap_m)
    }

    fn contact_radius(&self, c: &Self::Coeffs, overlap_m: f64) -> f64 {
        self.part(c).contact_radius(&c.coeffs, overlap_m)
    }

    fn settled(&self, c: &Self::Coeffs, overlap_m: f64) -> N::State {
        self.part(c).settled(&c.coeffs, overlap_m)
    }

    fn prepare(&mut self, dt_s: f64) {
        for p in &mut self.parts {
            p.prepare(dt_s);
        }
    }
}

impl<T: TangentialLaw> TangentialLaw for MixedTangential<T> {
    type Coeffs = Indexed<T::Coeffs>;
    type State = T::State;

    fn coefficients(&self, bodies: &Bodies) -> Self::Coeffs {
        let i = index(self.table, bodies);
        Indexed {
            part: i as u8,
            coeffs: self.parts[i].coefficients(bodies),
        }
    }

    fn active(&self) -> bool {
        self.parts.iter().any(|p| p.active())
    }

    #[inline(always)]
    fn step(
        &self,
        c: &Self::Coeffs,
        s: &mut T::State,
        v_s: &V3,
        normal: &NormalStep,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) -> TangentialStep {
        self.part(c)
            .step(&c.coeffs, s, v_s, normal, dt_s, dissipated)
    }

    fn separate(
        &self,
        c: &Self::Coeffs,
        s: &mut T::State,
        v_s: &V3,
        dt_s: f64,
        dissipated: &mut Dissipation,
    ) {
        self.part(c).separate(&c.coeffs, s, v_s, dt_s, dissipated)
    }

    #[inline(always)]
    fn transport(s: &mut T::State, carry: impl FnOnce(V3) -> V3) {
        T::transport(s, carry)
    }

    fn stored_energy(&self, c: &Self::Coeffs, s: &T::State) -> f64 {
        self.part(c).stored_energy(&c.coeffs, s)
    }

    fn stiffness(&self, c: &Self::Coeffs, normal: &NormalStep) -> f64 {
        self.part(c).stiffness(&c.coeffs, normal)
    }

    fn damping(&self, c: &Self::Coeffs, normal: &NormalStep) -> f64 {
        self.part(c).damping(&c.coeffs, normal)
    }
}

/// The mixed law as a normal × tangential composition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedLaw<N, T> {
    normal: MixedNormal<N>,
    tangential: MixedTangential<T>,
}

impl<L: ContactLaw> Mixed<L> {
    /// The composed law the engine runs.
    pub fn law(&self) -> MixedLaw<L::Normal, L::Tangential> {
        MixedLaw {
            normal: MixedNormal {
                parts: self.laws.map(|l| *l.normal()),
                table: self.table,
            },
            tangential: MixedTangential {
                parts: self.laws.map(|l| *l.tangential()),
                table: self.table,
            },
        }
    }
}

impl<N: NormalLaw, T: TangentialLaw> ContactLaw for MixedLaw<N, T> {
    type Normal = MixedNormal<N>;
    type Tangential = MixedTangential<T>;
    #[inline(always)]
    fn normal(&self) -> &MixedNormal<N> {
        &self.normal
    }
    #[inline(always)]
    fn tangential(&self) -> &MixedTangential<T> {
        &self.tangential
    }
    fn prepare(&mut self, dt_s: f64) {
        self.normal.prepare(dt_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::law::Contact;
    use crate::contact::{LinearLaw, TensionMode};

    #[test]
    fn pair_table_indices() {
        assert_eq!(pair_index(0, 0), 0);
        assert_eq!(pair_index(0, 1), 1);
        assert_eq!(pair_index(1, 0), 1);
        assert_eq!(pair_index(1, 1), 2);
    }

    #[test]
    fn each_pair_runs_its_own_law() {
        // Three linear laws of stiffness 1, 2, 3 kN/m: a contact between species (0, 1)
        // pushes with 2 kN/m × δ, one between (1, 1) with 3 kN/m × δ (Hooke, eq 6-2).
        let l = |k: f64| LinearLaw::from_ratios(k, 0.0, k, 0.0, 0.5, TensionMode::Clamp);
        let m = Mixed {
            laws: [l(1e3), l(2e3), l(3e3)],
            table: Table::Pairs,
        }
        .law();
        for (a, b, k) in [(0u8, 0u8, 1e3), (0, 1, 2e3), (1, 0, 2e3), (1, 1, 3e3)] {
            let bodies = Bodies::spheres(0.01, 1e-3, 0.01, 1e-3).with_species(a, b);
            let mut c = Contact::new(m, &bodies);
            let s = c.step(1e-4, 0.0, V3::zeros(), 1e-5);
            assert!((s.normal_force_n - k * 1e-4).abs() < 1e-12, "({a}, {b})");
        }
        // A wall table is indexed by the particle's species.
        let w = Mixed {
            laws: [l(1e3), l(5e3), l(9e3)],
            table: Table::Walls,
        }
        .law();
        let bodies = Bodies::sphere_wall(0.01, 1e-3).with_species(0, 1);
        let s = Contact::new(w, &bodies).step(1e-4, 0.0, V3::zeros(), 1e-5);
        assert!((s.normal_force_n - 5e3 * 1e-4).abs() < 1e-12);
    }
}
