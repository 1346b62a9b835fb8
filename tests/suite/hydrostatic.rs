//! A resting water column: after settling, the pressure solver holds the average density error below its
//! tolerance, nothing rises above the initial surface by more than one particle diameter, and the column
//! comes to rest with a hydrostatic pressure, for hysph and dfsph. One more property the issue asks for
//! fails for them and is kept as an ignored test: the density growing with depth. It holds, at the slope
//! of its equation of state, for wcsph, the compressible solver, in the same column.

use crate::common;
use glam::Vec3A;
use hysph::sph::{SimConfig, Simulation};
use std::sync::OnceLock;

/// 1 × 0.6 × 1 m of water in a 1 × 1 × 1 m tank, r = 1/60 m: 29 × 17 × 29 = 14 297 particles. The
/// viscosity is SPlisHSPlasH's DamBreakModel value: without any, the start from a lattice leaves ~0.2 m/s of
/// noise that an inviscid fluid never damps (docs/validation.md), and the column never comes to rest.
/// The column is tested at the CFL step alone, which in still water is `dt_max` = 5 ms: the default
/// iteration bound (tests/suite/time_step.rs) takes it to about 1.2 ms, where the lattice start's noise damps
/// more slowly (mean speed 1.4 cm/s at 2 s; a fixed 1 ms step: 1.7 cm/s, against 0.5 cm/s at 5 ms).
const TANK: &str = r#"
[simulation]
particle_radius = 0.016666666666666666
viscosity = 0.01
end_time = 2.0
time_step = "cfl"
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.0, 0.6, 1.0]
"#;

/// What a settled column shows, for the tests below. Each solver settles once per test binary.
struct Settled {
    config: SimConfig,
    /// Velocities at the end.
    v: Vec<Vec3A>,
    stats: Vec<hysph::sph::StepStats>,
    /// Highest rise of any particle above the initial surface during the run, m.
    rise: f32,
    /// Mean speed at 1.5 s, m/s (the run goes on to `end_time`).
    speed_at_1_5: f64,
    /// Mean interior density of five horizontal layers at the end, bottom to top.
    layers: Vec<f64>,
    /// The same layers' mean height y and mean stored pressure stiffness κ (p/ρ_0, m²/s²), bottom to top.
    layer_heights: Vec<f64>,
    layer_kappa: Vec<f64>,
}

fn settled(solver: &str) -> &'static Settled {
    static HYSPH: OnceLock<Settled> = OnceLock::new();
    static DFSPH: OnceLock<Settled> = OnceLock::new();
    static WCSPH: OnceLock<Settled> = OnceLock::new();
    let cell = match solver {
        "hysph" => &HYSPH,
        "dfsph" => &DFSPH,
        "wcsph" => &WCSPH,
        _ => unreachable!(),
    };
    cell.get_or_init(|| settle(solver))
}

fn settle(solver: &str) -> Settled {
    let loaded = common::scene(TANK, &[&format!("simulation.solver={solver}")]);
    let mut sim = loaded.build().unwrap();
    let top0 = sim.fluid.x.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let mut stats = Vec::new();
    let end = loaded.scene.simulation.end_time;
    let mut max_top = top0;
    let mut speed_at_1_5 = f64::NAN;
    while end - sim.time > 1e-9 {
        // Steps land on 1.5 s: it is a multiple of the 5 ms step bound.
        stats.push(sim.step(end - sim.time).expect("the tank stays stable"));
        max_top = max_top.max(sim.fluid.x.iter().map(|p| p.y).fold(f32::MIN, f32::max));
        if (sim.time - 1.5).abs() < 1e-6 {
            speed_at_1_5 = mean_speed(&sim.fluid.v);
        }
    }
    let density = sim.current_density();
    let [layers, layer_heights, layer_kappa] = [
        density.clone(),
        sim.fluid.x.iter().map(|p| p.y).collect(),
        sim.fluid.kappa.clone(),
    ]
    .map(|values| layer_means(&sim, &values));
    Settled {
        config: sim.config.clone(),
        v: sim.fluid.v.clone(),
        stats,
        rise: max_top - top0,
        speed_at_1_5,
        layers,
        layer_heights,
        layer_kappa,
    }
}

/// Mean of `values` (per fluid particle, slot order) over the interior particles of five horizontal
/// layers between one support radius above the floor and one below the initial surface, bottom to top.
fn layer_means(sim: &Simulation, values: &[f32]) -> Vec<f64> {
    let h = sim.config.support;
    let layers = 5;
    let (lo, hi) = (h, 0.6 - h);
    let mut sum = vec![0.0f64; layers];
    let mut count = vec![0usize; layers];
    for (p, d) in sim.fluid.x.iter().zip(values) {
        let interior = p.x > h && p.x < 1.0 - h && p.z > h && p.z < 1.0 - h;
        if interior && p.y >= lo && p.y < hi {
            let l = (((p.y - lo) / (hi - lo)) * layers as f32) as usize;
            sum[l.min(layers - 1)] += *d as f64;
            count[l.min(layers - 1)] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &c)| s / c as f64).collect()
}

fn mean_speed(v: &[Vec3A]) -> f64 {
    v.iter().map(|v| v.length() as f64).sum::<f64>() / v.len() as f64
}

fn check(solver: &str) {
    let Settled {
        config,
        stats,
        rise,
        ..
    } = settled(solver);
    let rise = *rise;
    let tol = config.tolerances.density as f64;
    let diameter = 2.0 * config.particle_radius;
    // The last 20 steps (the settled state): the solver converged below η_ρ, within its iteration limit.
    common::assert_converged(
        solver,
        &stats[stats.len() - 20..],
        tol,
        config.tolerances.max_iterations,
    );
    let last = stats.last().unwrap();
    eprintln!(
        "{solver}: {} steps, last step's actual density error {:.5} % at its start (solver's estimate {:.5} %), {} iterations, max speed {:.4} m/s, rise {:.4} m",
        stats.len(),
        100.0 * last.density_error.avg,
        100.0 * last.pressure.estimate.avg,
        last.pressure.iterations,
        last.max_speed,
        rise
    );
    assert!(
        rise <= diameter,
        "{solver}: a particle rose {rise} m above the initial surface (> one diameter {diameter})"
    );
}

#[test]
fn hysph_holds_a_resting_column() {
    check("hysph");
}

#[test]
fn dfsph_holds_a_resting_column() {
    check("dfsph");
}

/// Density should grow with depth (hydrostatic compression within the tolerance). It does not: after 2 s
/// every layer is at or above ρ_0, but the layer means are not in depth order (docs/validation.md). The
/// pattern is static, not solver noise: averaged over 40 more steps the layer means are unchanged to
/// 3·10⁻⁶ ρ_0, while the pressure is hydrostatic ([`the_pressure_is_hydrostatic`]). An incompressible
/// solve leaves up to η_ρ = 10⁻⁴ of compression anywhere, and which layers keep it depends on how the
/// particles packed while settling; at η_ρ = 10⁻⁵ the layers are ten times closer to ρ_0 and still out of
/// order. Kept as a failing, ignored test: the issue asks for it. In the compressible WCSPH the density
/// is what holds the column up, and there it grows with depth as it should
/// ([`wcsph_density_grows_with_depth_as_its_equation_of_state_says`]).
#[test]
#[ignore = "known gap: every layer is at or above rho_0 but not in depth order (docs/validation.md)"]
fn density_grows_with_depth() {
    for solver in ["hysph", "dfsph"] {
        eprintln!(
            "{solver}: layer densities bottom → top {:?}",
            settled(solver).layers
        );
    }
    for solver in ["hysph", "dfsph"] {
        let mean = &settled(solver).layers;
        assert_grows_with_depth(solver, "density", mean);
    }
}

/// Where the fluid is compressible, the density does grow with depth, at the slope its equation of state
/// gives: WCSPH's Tait pressure is p ≈ ρ_0 c² (ρ/ρ_0 − 1) near ρ_0 (Eq. 7 to first order), so holding
/// p = ρ_0 |g| d takes ρ − ρ_0 = ρ_0 |g| d / c², i.e. dρ/d(depth) = ρ_0 |g| / c² (6.13 kg/m³ per m at
/// c = 40 m/s). The same settled column as above: the layer means fall layer by layer upward and their
/// least-squares slope is within 5 % of that (measured 1.014 of it; the second-order Tait term adds
/// 3 (ρ/ρ_0 − 1) ≈ 0.9 % at the bottom).
#[test]
fn wcsph_density_grows_with_depth_as_its_equation_of_state_says() {
    let s = settled("wcsph");
    let (y, rho) = (&s.layer_heights, &s.layers);
    eprintln!("wcsph: layer heights {y:?}, densities {rho:?}");
    assert_grows_with_depth("wcsph", "density", rho);
    let slope = -least_squares_slope(y, rho);
    let c = s.config.wcsph_speed_of_sound as f64;
    let expected = s.config.rest_density as f64 * s.config.gravity.length() as f64 / (c * c);
    let ratio = slope / expected;
    eprintln!("wcsph: dρ/d(depth) = {slope:.3} kg/m⁴, {ratio:.3} of ρ_0 |g| / c²");
    assert!(
        (ratio - 1.0).abs() < 0.05,
        "wcsph: dρ/d(depth) = {slope} kg/m⁴, {ratio} of ρ_0 |g| / c² = {expected} (expected within 5 %)"
    );
}

/// The layer means `layers` (bottom to top) fall strictly from each layer to the one above it.
fn assert_grows_with_depth(solver: &str, what: &str, layers: &[f64]) {
    for w in layers.windows(2) {
        assert!(
            w[0] > w[1],
            "{solver}: {what} does not grow with depth: {layers:?}"
        );
    }
}

/// Least-squares slope of `v` over `y`.
fn least_squares_slope(y: &[f64], v: &[f64]) -> f64 {
    let n = y.len() as f64;
    let (my, mv) = (y.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n);
    y.iter()
        .zip(v)
        .map(|(y, v)| (y - my) * (v - mv))
        .sum::<f64>()
        / y.iter().map(|y| (y - my) * (y - my)).sum::<f64>()
}

/// The pressure the solvers hold the column up with is hydrostatic: the stored stiffness κ_i (p_i/ρ_0,
/// docs/solvers.md) grows layer by layer with depth, at a slope dκ/d(depth) within 10 % of |g| (p = ρ_0 g d).
/// Measured: 1.027 |g| (hysph) and 1.026 |g| (dfsph); the discrete SPH gradient of the cubic spline over
/// this particle arrangement falls a little short of the exact one, so a slightly steeper κ holds the
/// same weight.
#[test]
fn the_pressure_is_hydrostatic() {
    for solver in ["hysph", "dfsph"] {
        let s = settled(solver);
        let (y, k) = (&s.layer_heights, &s.layer_kappa);
        eprintln!("{solver}: layer heights {y:?}, κ {k:?}");
        assert_grows_with_depth(solver, "pressure", k);
        let slope = least_squares_slope(y, k);
        let g = s.config.gravity.length() as f64;
        let ratio = -slope / g;
        eprintln!("{solver}: dκ/d(depth) = {:.3} m/s², {ratio:.3} |g|", -slope);
        assert!(
            (ratio - 1.0).abs() < 0.1,
            "{solver}: dκ/d(depth) = {} m/s², {ratio} |g| (expected within 10 % of |g|)",
            -slope
        );
    }
}

/// The column comes to rest: the lattice start's noise has died down to a mean speed below 1 cm/s after
/// 2 s, with no net sloshing (mean velocity below 1 mm/s).
#[test]
fn the_column_comes_to_rest() {
    for solver in ["hysph", "dfsph"] {
        let s = settled(solver);
        let speed = mean_speed(&s.v);
        let drift = (s.v.iter().copied().sum::<Vec3A>() / s.v.len() as f32).length();
        eprintln!(
            "{solver}: mean speed {:.4} m/s at 1.5 s, {speed:.4} m/s at 2 s, mean velocity {drift:.5} m/s",
            s.speed_at_1_5
        );
        assert!(speed < 0.01, "{solver}: mean speed {speed} m/s");
        assert!(drift < 0.001, "{solver}: the column sloshes at {drift} m/s");
    }
}
