//! One formula, one contact or [`LANES`] contacts at a time.
//!
//! A law whose arithmetic is written over [`Real`] runs the same source for a single
//! contact (`f64`, what [`super::law::Contact`], the wall pass and every other caller use)
//! and for [`LANES`] contacts side by side ([`Lanes`], the DEM pair loop's touching
//! contacts: [`crate::dem`]), so that there is one implementation of each formula. A
//! [`Lanes`] operation is the same IEEE-754 operation on every lane — add, subtract,
//! multiply, divide and square root correctly rounded, no fused multiply-add — so each lane
//! gives the bits the `f64` instantiation gives for that contact; the compiler turns the
//! lane loops into vector instructions (two AVX-512 registers hold the sixteen lanes).
//!
//! Branches become [`Real::select`] on a mask: both sides are computed and each lane takes
//! its own, which for `f64` is the value the branch would have given (NaN compares false,
//! as in a branch). Work done for a side a lane does not take may divide by zero or take
//! the root of a negative number; the lane discards it.
//!
//! Left out: integer lanes, horizontal sums (the engine adds the lanes' results one
//! contact at a time, in list order, so that sums keep the order of a one-at-a-time loop).

use nalgebra::Vector3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Contacts computed side by side. Measured on the 200-sphere scene, one thread, the x86-64-v4
/// copy (`grainrig bench --threads 1 --repeats 5`, alternating builds, two rounds): 4 lanes
/// 0.484–0.485 s, 8 lanes 0.480–0.481, 16 lanes 0.465–0.468, 32 lanes 0.574 (why was not
/// looked into); one contact at a time 0.535–0.538.
pub const LANES: usize = 16;

/// The arithmetic a law written once for one contact or for [`LANES`] needs.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// One truth value per lane.
    type Mask: Copy;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// √x, correctly rounded.
    fn sqrt(self) -> Self;
    /// `self > o` (false where either is NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self < o` (false where either is NaN).
    fn lt(self, o: Self) -> Self::Mask;
    /// Where `self` is NaN.
    fn is_nan(self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether any lane of `m` is set: work only some lanes need is skipped when none does
    /// (for `f64`, the branch of a one-contact formula).
    fn any(m: Self::Mask) -> bool;
    /// Whether every lane of `m` is set: work for the other side of a branch is skipped
    /// when no lane takes it.
    fn all(m: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
}

/// [`LANES`] values, one per contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    /// Lane by lane from `f`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }
}

macro_rules! lanes_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                Lanes::from_fn(|l| self.0[l] $op o.0[l])
            }
        }
    };
}
lanes_op!(Add, add, +);
lanes_op!(Sub, sub, -);
lanes_op!(Mul, mul, *);
lanes_op!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        Lanes::from_fn(|l| -self.0[l])
    }
}

impl Real for Lanes {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Lanes::from_fn(|l| self.0[l].sqrt())
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; LANES] {
        std::array::from_fn(|l| self.0[l] > o.0[l])
    }
    #[inline(always)]
    fn lt(self, o: Self) -> [bool; LANES] {
        std::array::from_fn(|l| self.0[l] < o.0[l])
    }
    #[inline(always)]
    fn is_nan(self) -> [bool; LANES] {
        std::array::from_fn(|l| self.0[l].is_nan())
    }
    #[inline(always)]
    fn select(m: [bool; LANES], a: Self, b: Self) -> Self {
        Lanes::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] })
    }
    #[inline(always)]
    fn any(m: [bool; LANES]) -> bool {
        m.iter().fold(false, |a, &b| a | b)
    }
    #[inline(always)]
    fn all(m: [bool; LANES]) -> bool {
        m.iter().fold(true, |a, &b| a & b)
    }
}

/// A 3-vector over [`Real`], with nalgebra's order of operations (so that `Vec3<f64>`
/// gives the bits of [`Vector3<f64>`]): `dot` = x·x' + y·y' + z·z' left to right, `cross`
/// the usual determinant rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vec3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

impl<T: Real> Vec3<T> {
    /// From components.
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Vec3 { x, y, z }
    }
    /// The zero vector.
    #[inline(always)]
    pub fn zeros() -> Self {
        let z = T::splat(0.0);
        Vec3 { x: z, y: z, z }
    }
    /// Scalar product.
    #[inline(always)]
    pub fn dot(&self, o: &Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Vector product.
    #[inline(always)]
    pub fn cross(&self, o: &Self) -> Self {
        Vec3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// |v|².
    #[inline(always)]
    pub fn norm_squared(&self) -> T {
        self.dot(self)
    }
    /// |v|.
    #[inline(always)]
    pub fn norm(&self) -> T {
        self.norm_squared().sqrt()
    }
    /// Each component times `s`.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Self {
        Vec3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// Each component divided by `s`.
    #[inline(always)]
    pub fn unscale(&self, s: T) -> Self {
        Vec3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
    /// `a` where `m`, else `b`, component by component.
    #[inline(always)]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        Vec3 {
            x: T::select(m, a.x, b.x),
            y: T::select(m, a.y, b.y),
            z: T::select(m, a.z, b.z),
        }
    }
}

impl<T: Real> Add for Vec3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> Sub for Vec3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl From<Vector3<f64>> for Vec3<f64> {
    #[inline(always)]
    fn from(v: Vector3<f64>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl From<Vec3<f64>> for Vector3<f64> {
    #[inline(always)]
    fn from(v: Vec3<f64>) -> Self {
        Vector3::new(v.x, v.y, v.z)
    }
}

impl Vec3<Lanes> {
    /// Lane `l` as a nalgebra vector.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Vector3<f64> {
        Vector3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }
    /// Lane by lane from `f`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> Vector3<f64>) -> Self {
        let v: [Vector3<f64>; LANES] = std::array::from_fn(&mut f);
        Vec3::new(
            Lanes::from_fn(|l| v[l].x),
            Lanes::from_fn(|l| v[l].y),
            Lanes::from_fn(|l| v[l].z),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane operations against nalgebra's on the same inputs, bit for bit (the
    /// reference is nalgebra's own `dot`, `cross` and `norm`, not this module).
    #[test]
    fn lanes_give_the_bits_of_one_vector_at_a_time() {
        let a: Vec<Vector3<f64>> = (0..LANES)
            .map(|l| {
                Vector3::new(
                    0.1 + l as f64 / 7.0,
                    -1.0 / (l + 3) as f64,
                    3.7e-4 * l as f64,
                )
            })
            .collect();
        let b: Vec<Vector3<f64>> = (0..LANES)
            .map(|l| Vector3::new((l as f64).sin(), 1.0 / 3.0, -(l as f64 + 0.5).ln()))
            .collect();
        let va = Vec3::<Lanes>::from_fn(|l| a[l]);
        let vb = Vec3::<Lanes>::from_fn(|l| b[l]);
        let (dot, cross, norm) = (va.dot(&vb), va.cross(&vb), va.norm());
        let q = va.unscale(norm);
        for l in 0..LANES {
            assert_eq!(dot.0[l].to_bits(), a[l].dot(&b[l]).to_bits());
            assert_eq!(cross.lane(l), a[l].cross(&b[l]));
            assert_eq!(norm.0[l].to_bits(), a[l].norm().to_bits());
            assert_eq!(q.lane(l), a[l] / a[l].norm());
            let one: Vec3<f64> = a[l].into();
            assert_eq!(one.dot(&b[l].into()).to_bits(), a[l].dot(&b[l]).to_bits());
        }
        let m = dot.gt(Lanes::splat(0.0));
        let s = Lanes::select(m, dot, -dot);
        for l in 0..LANES {
            assert_eq!(s.0[l], dot.0[l].abs());
        }
        let nan = Lanes::splat(f64::NAN);
        assert!(nan.gt(Lanes::splat(0.0)).iter().all(|&x| !x));
        assert!(nan.is_nan().iter().all(|&x| x));
    }
}
