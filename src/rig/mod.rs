//! Virtual instruments around the models: the particle stiffness rig (thesis section 5.5.1),
//! the shaken container (sections 4.4.1, 7.3), the drop test (section 5.4) and the SDOF
//! slider (section 8.2), with the sensor models ([`sensors`], [`camera`]) that turn simulated
//! signals into bench-like traces (sample rate, noise, quantisation). Rigs never compute
//! their own results except through the [`crate::signal`] analysers; each returns a typed,
//! serialisable result and builds its report from it. Rigs know nothing of scene files:
//! the scene layer ([`crate::scene`]) reads those and hands the rigs their typed specs.
//! [`vtk`] writes a DEM bed's snapshots as a VTK XML time series (ParaView, meshio).

pub mod camera;
pub mod container;
pub mod drop;
pub mod particle;
pub mod sdof;
pub mod sensors;
pub mod vtk;
