//! Prescribed box motions. The box moves rigidly; a [`Motion`] gives its displacement at any
//! time (the engine differences displacements, so velocities are leapfrog-consistent).

use nalgebra::Vector3;

/// A prescribed rigid displacement of the box, u(t) in metres.
pub trait Motion: Send + Sync {
    /// Displacement at time `t` (s).
    fn displacement(&self, t: f64) -> Vector3<f64>;
    /// Fundamental (excitation) frequencies in Hz, for the analysers.
    fn frequencies_hz(&self) -> Vec<f64>;
}

/// The box at rest.
#[derive(Debug, Clone, Copy, Default)]
pub struct AtRest;

impl Motion for AtRest {
    fn displacement(&self, _t: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
    fn frequencies_hz(&self) -> Vec<f64> {
        Vec::new()
    }
}

/// A sinusoidal velocity V·sin(ωt) along a unit direction (the thesis applies "a translational
/// sinusoidal velocity to all the walls", section 6.3), so the box starts from rest:
/// u(t) = X·(1 − cos ωt)·d with X = V/ω.
#[derive(Debug, Clone, Copy)]
pub struct Sinusoid {
    /// Displacement amplitude X, m.
    pub amplitude_m: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Unit direction.
    pub direction: Vector3<f64>,
}

impl Sinusoid {
    /// From an acceleration amplitude Γ·g (Γ = Xω²/g, eq 2-2).
    pub fn from_acceleration(accel_m_s2: f64, frequency_hz: f64, direction: Vector3<f64>) -> Self {
        let w = 2.0 * std::f64::consts::PI * frequency_hz;
        Self {
            amplitude_m: accel_m_s2 / (w * w),
            frequency_hz,
            direction: direction.normalize(),
        }
    }
    /// Angular frequency, rad/s.
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency_hz
    }
}

impl Motion for Sinusoid {
    fn displacement(&self, t: f64) -> Vector3<f64> {
        self.direction * (self.amplitude_m * (1.0 - (self.omega() * t).cos()))
    }
    fn frequencies_hz(&self) -> Vec<f64> {
        vec![self.frequency_hz]
    }
}
