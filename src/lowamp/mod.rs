//! The low-amplitude equivalent-solid model (SPEC §6; thesis chapter 4): Walton effective
//! moduli, wave speed, confining pressure and the modal standing-wave dissipation model.
