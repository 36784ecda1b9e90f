//! DEM worlds compared bit for bit (the thread, skipping and instruction-set tests).

use grainrig::contact::ContactLaw;
use grainrig::dem::World;
use nalgebra::Vector3;

/// The bits of each component, so that −0 and 0, or two NaNs, are told apart.
pub fn bits(v: &[Vector3<f64>]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
        .collect()
}

/// The same positions, velocities and spins bit for bit, the same contact table and wall
/// contacts, and the same ledger (its JSON, every digit).
pub fn assert_same_world<L>(a: &World<L>, b: &World<L>)
where
    L: ContactLaw + PartialEq + std::fmt::Debug,
{
    assert_eq!(bits(&a.pos), bits(&b.pos));
    assert_eq!(bits(&a.vel), bits(&b.vel));
    assert_eq!(bits(&a.omega), bits(&b.omega));
    assert_eq!(a.pairs(), b.pairs());
    assert_eq!(a.wall_contacts, b.wall_contacts);
    let la = serde_json::to_string(&a.ledger).unwrap();
    let lb = serde_json::to_string(&b.ledger).unwrap();
    assert_eq!(la, lb);
}
