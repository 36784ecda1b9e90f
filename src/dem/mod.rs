//! The Discrete Element Method engine (SPEC §4; thesis chapter 6): spheres, planar walls,
//! neighbour search, leapfrog integration and the energy ledger.
