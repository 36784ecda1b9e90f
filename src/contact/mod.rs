//! Contact mechanics (SPEC §3; thesis chapters 5 and 6): Hertz, Mindlin–Deresiewicz, linear
//! spring–dashpot with Coulomb slip, and the viscoelastic (Prony) Hertz contact.
