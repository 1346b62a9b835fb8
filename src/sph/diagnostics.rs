//! Energy and vorticity accounting (docs/turbulence.md): linear kinetic energy ½ Σ m|v|², the micro-rotation's
//! kinetic energy ½ Σ m Θ |ω|² (the rotational part whose momentum Σ m Θ ω Eq. 22 balances), potential
//! energy −Σ m g·x, enstrophy Σ m |∇×v|² and mean |ω|. Sums are deterministic ([`super::reduce`]).

use super::particles::Fluid;
use super::reduce;
use glam::Vec3A;

/// Energies (J) and mean |ω| (1/s) of the fluid at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    pub kinetic: f64,
    pub rotational: f64,
    pub potential: f64,
    pub mean_omega: f64,
}

impl Energies {
    /// The figures of `fluid` with micro-rotations `omega` (slot order; `None`: ω = 0, no micropolar
    /// model), particle mass `mass`, microinertia Θ `theta` and gravity `g`.
    pub fn of(fluid: &Fluid, omega: Option<&[Vec3A]>, mass: f32, theta: f32, g: Vec3A) -> Self {
        let n = fluid.len();
        let (v, x) = (&fluid.v, &fluid.x);
        let w = Micro(omega);
        let m = mass as f64;
        Self {
            kinetic: 0.5 * m * reduce::sum(n, |i| v[i].length_squared() as f64),
            rotational: 0.5
                * m
                * theta as f64
                * reduce::sum(n, |i| w.at(i).length_squared() as f64),
            potential: -m * reduce::sum(n, |i| g.dot(x[i]) as f64),
            mean_omega: reduce::mean(n, |i| w.at(i).length() as f64),
        }
    }

    /// Kinetic + rotational + potential.
    pub fn total(&self) -> f64 {
        self.kinetic + self.rotational + self.potential
    }
}

/// Enstrophy Σ m |∇×v|² of the vorticities `curl` of particles of mass `mass`.
pub fn enstrophy(curl: &[Vec3A], mass: f32) -> f64 {
    mass as f64 * reduce::sum(curl.len(), |i| curl[i].length_squared() as f64)
}

/// Mean |∇×v|.
pub fn mean_vorticity(curl: &[Vec3A]) -> f64 {
    reduce::mean(curl.len(), |i| curl[i].length() as f64)
}

/// Angular momentum about the origin, linear part Σ m x × v plus micro-rotation part Σ m Θ ω (Eq. 22), in
/// f64, for micro-rotations `omega` as in [`Energies::of`].
pub fn angular_momentum(fluid: &Fluid, omega: Option<&[Vec3A]>, mass: f32, theta: f32) -> [f64; 3] {
    let n = fluid.len();
    let m = mass as f64;
    let w = Micro(omega);
    let comp = |a: usize| {
        m * reduce::sum(n, |i| {
            let (x, v, w) = (fluid.x[i].as_dvec3(), fluid.v[i].as_dvec3(), w.at(i));
            x.cross(v)[a] + theta as f64 * w[a] as f64
        })
    };
    [comp(0), comp(1), comp(2)]
}

/// The micro-rotations of a run: ω_i of the micropolar unit, or zero for every particle without one.
#[derive(Clone, Copy)]
struct Micro<'a>(Option<&'a [Vec3A]>);

impl Micro<'_> {
    #[inline(always)]
    fn at(self, i: usize) -> Vec3A {
        self.0.map_or(Vec3A::ZERO, |w| w[i])
    }
}
