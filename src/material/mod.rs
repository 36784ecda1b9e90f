//! Viscoelastic materials (SPEC §2; thesis chapter 3): Kelvin–Voigt, Maxwell, generalised
//! Maxwell (Prony) models, time–temperature superposition (WLF), master curves and Prony
//! fitting from DMTA data.
