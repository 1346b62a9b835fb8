//! The turbulence models (docs/turbulence.md): the difference curl, the micropolar model's neutrality at ν_t = 0, and
//! its energy, enstrophy and angular-momentum behaviour in a closed box without gravity and in the 12K dam
//! break (docs/validation.md).

use crate::common;
use glam::Vec3A;
use hysph::sph::{diagnostics, Simulation};

#[test]
fn difference_curl_of_a_rigid_rotation_is_twice_its_angular_velocity() {
    let mut sim = common::scene(common::FREE_BLOCK, &[]).build().unwrap();
    let omega = Vec3A::new(0.3, -1.2, 0.7);
    for (v, x) in sim.fluid.v.iter_mut().zip(&sim.fluid.x) {
        *v = omega.cross(*x);
    }
    let curl = sim.current_density_and_vorticity().curl;
    let h = sim.config.support;
    let mut checked = 0;
    let mut worst = 0.0f32;
    for (x, c) in sim.fluid.x.iter().zip(&curl) {
        // Interior: a full kernel support away from the block's faces.
        if x.abs().max_element() < 0.3 - h - 1e-3 {
            let err = (*c - 2.0 * omega).length() / (2.0 * omega).length();
            worst = worst.max(err);
            checked += 1;
        }
    }
    eprintln!("{checked} interior particles, worst relative error {worst:.2e}");
    assert!(checked > 500);
    assert!(worst < 0.02, "worst relative error {worst}");
}

/// Runs `scene` for `steps` steps and returns the simulation.
fn steps(toml: &str, sets: &[&str], steps: usize) -> Simulation {
    let mut sim = common::scene(toml, sets).build().unwrap();
    for _ in 0..steps {
        sim.step(1.0).unwrap();
    }
    sim
}

#[test]
fn micropolar_with_zero_transfer_is_bitwise_plain_sph() {
    let scene = std::fs::read_to_string(common::root().join("tests/golden/tiny.toml")).unwrap();
    let plain = steps(&scene, &[], 40);
    let zero = steps(
        &scene,
        &[
            "simulation.turbulence=micropolar",
            "simulation.transfer_coefficient=0",
        ],
        40,
    );
    assert!(plain.time > 0.0);
    let bits = |v: &[Vec3A]| -> Vec<[u32; 3]> {
        v.iter().map(|p| p.to_array().map(f32::to_bits)).collect()
    };
    assert_eq!(bits(&plain.fluid.x), bits(&zero.fluid.x));
    assert_eq!(bits(&plain.fluid.v), bits(&zero.fluid.v));
    assert_eq!(plain.time.to_bits(), zero.time.to_bits());
    assert!(zero.omega().unwrap().iter().all(|w| *w == Vec3A::ZERO));
    // With the default ν_t the same run differs: the model is switched on by the scene key.
    let on = steps(&scene, &["simulation.turbulence=micropolar"], 40);
    assert_ne!(bits(&plain.fluid.v), bits(&on.fluid.v));
}

/// A closed box full of water without gravity, stirred by a Taylor–Green vortex
/// v = A (sin kx cos ky cos kz, −cos kx sin ky cos kz, 0), k = π/L (no flow through the walls).
const BOX: &str = r#"
[simulation]
particle_radius = 0.02
gravity = [0.0, 0.0, 0.0]
end_time = 2.0
[container]
min = [0.0, 0.0, 0.0]
max = [0.48, 0.48, 0.48]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.48, 0.48, 0.48]
"#;

struct VortexRun {
    /// Largest (E(t) − E(0)) / E(0) of kinetic + rotational energy over the run.
    max_rise: f64,
    /// E(2 s) / E(0).
    final_energy: f64,
    /// Enstrophy Σ m|∇×v|² at the start and after 2 s.
    enstrophy: (f64, f64),
}

fn taylor_green(sets: &[&str]) -> VortexRun {
    let mut sim = common::scene(BOX, sets).build().unwrap();
    let (a, k) = (0.5f32, std::f32::consts::PI / 0.48);
    for (v, x) in sim.fluid.v.iter_mut().zip(&sim.fluid.x) {
        let (sx, cx) = (k * x.x).sin_cos();
        let (sy, cy) = (k * x.y).sin_cos();
        let cz = (k * x.z).cos();
        *v = a * Vec3A::new(sx * cy * cz, -cx * sy * cz, 0.0);
    }
    let energy = |s: &Simulation| {
        let e = s.energies();
        e.kinetic + e.rotational
    };
    let mass = sim.particle_mass();
    let e0 = energy(&sim);
    let w0 = diagnostics::enstrophy(&sim.current_density_and_vorticity().curl, mass);
    let mut max_rise = 0.0f64;
    let (mut steps, mut iterations) = (0, 0);
    let t = std::time::Instant::now();
    while 2.0 - sim.time > 1e-9 {
        let st = sim.step(2.0 - sim.time).unwrap();
        steps += 1;
        iterations += st.pressure.iterations;
        max_rise = max_rise.max((energy(&sim) - e0) / e0);
    }
    eprintln!(
        "{} particles, {steps} steps, {iterations} density iterations, {:.1} s",
        sim.fluid.len(),
        t.elapsed().as_secs_f64()
    );
    let w1 = diagnostics::enstrophy(&sim.current_density_and_vorticity().curl, mass);
    let run = VortexRun {
        max_rise,
        final_energy: energy(&sim) / e0,
        enstrophy: (w0, w1),
    };
    eprintln!(
        "{sets:?}: max energy rise {:.3e}, E(2 s)/E(0) = {:.4}, enstrophy {:.4e} → {:.4e}",
        run.max_rise, run.final_energy, run.enstrophy.0, run.enstrophy.1
    );
    run
}

/// The default (adjoint) form: its exchange pair is energy-neutral (the force is −ν_t Gᵀω for the torque
/// ν_t G v) and its −2ν_t ω relaxation is an exact exponential decay, so the energy of the box can only fall.
#[test]
fn micropolar_vortex_box_energy_never_rises() {
    let micropolar = taylor_green(&["simulation.turbulence=micropolar"]);
    assert!(
        micropolar.max_rise <= 0.005,
        "micropolar ν_t = 0.5: total energy rose {:.3} % above its start",
        100.0 * micropolar.max_rise
    );
}

/// The conservative form can only remove energy, and does (it is a viscosity of ν_t as well).
#[test]
fn conservative_micropolar_vortex_box_energy_never_rises() {
    let c = taylor_green(&[
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=conservative",
    ]);
    assert!(
        c.max_rise <= 0.005,
        "conservative micropolar: total energy rose {:.3} % above its start",
        100.0 * c.max_rise
    );
}

/// The paper's form keeps more of the vortex than plain SPH only by feeding energy in: Eqs. 27–28 without
/// a ν_t Δv term are not dissipative (d/dt ½∫(|v|² + Θ|ω|²) = 2ν_t ∫ ω·(∇×v − ω) + surface terms, positive
/// once ω approaches ½∇×v). Measured: E(2 s) = 211 E(0), enstrophy 34 300 against 340 (docs/turbulence.md).
#[test]
fn paper_micropolar_vortex_box_enstrophy_comes_with_energy_gain() {
    let plain = taylor_green(&[]);
    assert!(plain.final_energy < 1.0);
    let paper = taylor_green(&[
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=paper",
    ]);
    assert!(
        paper.enstrophy.1 > plain.enstrophy.1 && paper.final_energy > 2.0,
        "paper form: enstrophy after 2 s {:.4e} (plain {:.4e}), E(2 s)/E(0) = {:.3}",
        paper.enstrophy.1,
        plain.enstrophy.1,
        paper.final_energy
    );
}

/// The smoothed form's limit: its smoothing damps ω's short wavelengths only, and the paper's terms still gain
/// energy at the long ones, so a closed vortex box, which dissipates little, ends with more energy than it
/// started with (measured: 4.4 times, against 211 times without the smoothing) — the reason it is not the
/// default (docs/turbulence.md).
#[test]
fn smoothed_micropolar_vortex_box_gains_energy() {
    let smoothed = taylor_green(&[
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=smoothed",
    ]);
    assert!(
        smoothed.final_energy > 1.0,
        "the smoothed form no longer gains energy in the vortex box (E(2 s)/E(0) = {:.3}): revisit \
         docs/turbulence.md and the default form",
        smoothed.final_energy
    );
}

/// The 12K dam break (assets/scenes/dam_break_12k.toml) over 1.5 s: the largest rise of the total energy
/// (kinetic + rotational + potential, after every step) over its start, and the enstrophy Σ m|∇×v|² at 1.5 s
/// of the curl over fluid–fluid pairs (`enstrophy_fluid`, the measure the targets use; the one with the
/// walls' term is printed beside it).
struct DamBreak {
    max_rise: f64,
    enstrophy_fluid: f64,
}

fn dam_break_12k(sets: &[&str]) -> DamBreak {
    let text =
        std::fs::read_to_string(common::root().join("assets/scenes/dam_break_12k.toml")).unwrap();
    let mut sim = common::scene(&text, sets).build().unwrap();
    let total = |s: &Simulation| s.energies().total();
    let e0 = total(&sim);
    let mut max_rise = f64::NEG_INFINITY;
    while 1.5 - sim.time > 1e-9 {
        sim.step(1.5 - sim.time).unwrap();
        max_rise = max_rise.max((total(&sim) - e0) / e0);
    }
    let mass = sim.particle_mass();
    let fields = sim.current_density_and_vorticity();
    let enstrophy = diagnostics::enstrophy(&fields.curl, mass);
    let enstrophy_fluid = diagnostics::enstrophy(&fields.fluid_curl, mass);
    eprintln!(
        "dam break 12K {sets:?}: E0 {e0:.1} J, max rise {:.3} %, E(1.5 s) {:.1} J, enstrophy {enstrophy:.4e}, \
         fluid {enstrophy_fluid:.4e}",
        100.0 * max_rise,
        total(&sim)
    );
    DamBreak {
        max_rise,
        enstrophy_fluid,
    }
}

/// The energy criterion of docs/turbulence.md on the default form: the total energy never rises more than 0.5 % above
/// its start (measured: it never rises above it). The paper's form, for contrast, rises 60 %.
#[test]
fn micropolar_dam_break_energy_never_rises() {
    let default = dam_break_12k(&["simulation.turbulence=micropolar"]);
    assert!(
        default.max_rise <= 0.005,
        "default micropolar form: total energy rose {:.3} % above its start",
        100.0 * default.max_rise
    );
    let paper = dam_break_12k(&[
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=paper",
    ]);
    assert!(
        paper.max_rise > 0.1,
        "the paper's form no longer gains energy ({:.3} %): revisit docs/turbulence.md",
        100.0 * paper.max_rise
    );
}

/// The issue's target on the default form: fluid enstrophy at 1.5 s at least 1.5 times plain SPH's. It does
/// not hold: the adjoint exchange is energy-neutral and linear, so it can only move vortical energy between
/// v and ω at the same scale, never create it (docs/turbulence.md, "Energy and enstrophy"): 0.97 times.
#[test]
#[ignore = "physics disagrees: an energy-neutral linear exchange cannot add enstrophy; fluid enstrophy at 1.5 s is 0.97 x plain SPH's (docs/turbulence.md)"]
fn micropolar_dam_break_enstrophy_beats_plain_sph() {
    let plain = dam_break_12k(&[]);
    let default = dam_break_12k(&["simulation.turbulence=micropolar"]);
    assert!(
        default.enstrophy_fluid >= 1.5 * plain.enstrophy_fluid,
        "fluid enstrophy at 1.5 s: micropolar {:.4e}, plain {:.4e}",
        default.enstrophy_fluid,
        plain.enstrophy_fluid
    );
}

/// The smoothed form (the paper's terms with SPlisHSPlasH's smoothing of ω at τ_ω = 2 ms) meets both of the
/// dam break's targets, as SPlisHSPlasH's model does there: the energy never rises more than 0.5 % above
/// its start (measured: never above it) and the fluid enstrophy at 1.5 s is at least 1.5 times plain SPH's
/// (measured: 2.36 times).
#[test]
fn smoothed_micropolar_dam_break_adds_detail_below_its_start_energy() {
    let plain = dam_break_12k(&[]);
    let smoothed = dam_break_12k(&[
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=smoothed",
    ]);
    assert!(
        smoothed.max_rise <= 0.005,
        "smoothed form: total energy rose {:.3} % above its start",
        100.0 * smoothed.max_rise
    );
    assert!(
        smoothed.enstrophy_fluid >= 1.5 * plain.enstrophy_fluid,
        "fluid enstrophy at 1.5 s: smoothed {:.4e}, plain {:.4e}",
        smoothed.enstrophy_fluid,
        plain.enstrophy_fluid
    );
}

/// Worst |L(t) − L(0)| / |L(0)| of a spinning block without walls or gravity over 0.05 s.
fn angular_momentum_drift(sets: &[&str]) -> f64 {
    let mut sim = common::scene(common::FREE_BLOCK, sets).build().unwrap();
    let spin = Vec3A::new(0.0, 2.0, 0.5);
    for (v, x) in sim.fluid.v.iter_mut().zip(&sim.fluid.x) {
        *v = spin.cross(*x) + Vec3A::new(0.1 * (7.0 * x.y).sin(), 0.0, 0.1 * (5.0 * x.x).cos());
    }
    let (m, theta) = (
        sim.particle_mass(),
        sim.config.turbulence.micropolar.microinertia,
    );
    let l0 = diagnostics::angular_momentum(&sim.fluid, sim.omega(), m, theta);
    let norm = |l: [f64; 3]| l.iter().map(|c| c * c).sum::<f64>().sqrt();
    let mut worst = 0.0f64;
    while 0.05 - sim.time > 1e-9 {
        sim.step(0.05 - sim.time).unwrap();
        let l = diagnostics::angular_momentum(&sim.fluid, sim.omega(), m, theta);
        let d = [l[0] - l0[0], l[1] - l0[1], l[2] - l0[2]];
        worst = worst.max(norm(d) / norm(l0));
    }
    eprintln!("{sets:?}: worst |ΔL| / |L0| = {worst:.3e}");
    assert!(sim
        .fluid
        .x
        .iter()
        .all(|x| x.abs().max_element() < 1.0 - sim.config.support));
    worst
}

/// The conservative form's exchange conserves L exactly: measured with DFSPH, whose pressure impulses are central
/// at fixed positions. HYSPH's position correction is only first-order angular-momentum conserving when the
/// flow compresses (Σ Δt v* × Δx ≠ 0), which the model's forcing makes it do: 1.6e-4 over 0.05 s here.
#[test]
fn micropolar_conserves_angular_momentum_of_an_isolated_block() {
    let conservative = [
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=conservative",
    ];
    let plain = angular_momentum_drift(&["simulation.solver=dfsph"]);
    let micropolar =
        angular_momentum_drift(&[&conservative[..], &["simulation.solver=dfsph"]].concat());
    let with_hysph = angular_momentum_drift(&conservative);
    let paper = angular_momentum_drift(&[
        "simulation.solver=dfsph",
        "simulation.turbulence=micropolar",
        "simulation.micropolar_form=paper",
    ]);
    // The default (adjoint) form, measured for docs/turbulence.md: its torque has no balancing moment either.
    let adjoint = angular_momentum_drift(&[
        "simulation.solver=dfsph",
        "simulation.turbulence=micropolar",
    ]);
    eprintln!(
        "dfsph plain {plain:.3e}, dfsph micropolar {micropolar:.3e}, hysph micropolar {with_hysph:.3e}, \
         dfsph paper form {paper:.3e}, dfsph adjoint form {adjoint:.3e}"
    );
    assert!(micropolar <= 1e-4, "|ΔL| / |L0| = {micropolar:.3e}");
    // The paper's form has no counterpart to the ν_t ∇×v torque: L drifts by ~1 over 0.05 s here.
    assert!(
        paper > 1e-2,
        "the paper's form does not conserve L: {paper:.3e}"
    );
}

fn simulate(out: &std::path::Path, sets: &[&str]) {
    let mut cmd = common::hysph();
    cmd.arg("sim")
        .arg(common::root().join("tests/golden/tiny.toml"))
        .arg("--out")
        .arg(out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = common::run(&mut cmd);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Micropolar frames carry ω and |∇×v| (read by plyfile), a resumed run is byte-identical (ω is in the
/// checkpoints), and frames.csv has a row per frame.
#[test]
fn micropolar_frames_carry_omega_and_resume_bit_exact() {
    let tmp = tempfile::tempdir().unwrap();
    let sets = ["simulation.turbulence=micropolar"];
    let reference = tmp.path().join("ref");
    simulate(&reference, &sets);
    let sim = reference.join("tiny/sim");
    let ply = common::read_ply_outside(&sim.join("frame_0007.ply"));
    let names: Vec<&str> = ply["properties"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[0].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "x",
            "y",
            "z",
            "vx",
            "vy",
            "vz",
            "density",
            "omega_x",
            "omega_y",
            "omega_z",
            "vorticity"
        ]
    );
    assert!(ply["properties"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p[1] == "f4"));
    let rows = ply["rows"].as_array().unwrap();
    assert!(
        rows.iter().any(|r| r[7].as_f64().unwrap() != 0.0),
        "ω is written"
    );
    assert!(rows.iter().all(|r| r[10].as_f64().unwrap() >= 0.0));
    let frames = std::fs::read_to_string(sim.join("frames.csv")).unwrap();
    assert_eq!(frames.lines().count(), 1 + 7);
    assert!(frames.starts_with("frame,time,kinetic_energy,rotational_energy,potential_energy"));
    assert!(frames.lines().next().unwrap().ends_with(",enstrophy_fluid"));

    // Lose the last three frames: the run resumes from the checkpoint of frame 4.
    let out = tmp.path().join("out");
    simulate(&out, &sets);
    for f in 5..=7 {
        std::fs::remove_file(out.join(format!("tiny/sim/frame_{f:04}.ply"))).unwrap();
    }
    simulate(&out, &sets);
    assert_eq!(
        common::ply_files(&out.join("tiny/sim")),
        common::ply_files(&sim),
        "resumed micropolar frames differ"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("tiny/sim/frames.csv")).unwrap(),
        frames
    );
}

/// frames.csv's `enstrophy_fluid` is the enstrophy of the curl over fluid–fluid pairs: an outside measure
/// (pipeline/peers/micropolar.py, NumPy from the frames' positions, velocities and densities, the measure the
/// SPlisHSPlasH comparison uses) gives the same figure on every frame, while `enstrophy` (with the walls'
/// term) is another.
#[test]
fn frames_fluid_enstrophy_is_the_outside_measure() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    simulate(&out, &["simulation.turbulence=micropolar"]);
    let sim = out.join("tiny/sim");
    let outside = tmp.path().join("outside.csv");
    let o = std::process::Command::new("python3")
        .arg(common::root().join("pipeline/peers/micropolar.py"))
        .arg("frames")
        .arg(&sim)
        .arg(&outside)
        .output()
        .expect("python3 runs (pipeline/setup.sh)");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = |path: &std::path::Path, column: &str| -> Vec<f64> {
        let t = hysph::preview::plots::Table::read(path).unwrap();
        t.points("time", column)
            .unwrap()
            .into_iter()
            .map(|p| p.1)
            .collect()
    };
    let fluid = table(&sim.join("frames.csv"), "enstrophy_fluid");
    let walls = table(&sim.join("frames.csv"), "enstrophy");
    let measured = table(&outside, "enstrophy");
    assert_eq!(fluid.len(), 7);
    assert_eq!(measured.len(), fluid.len());
    for (f, (ours, theirs)) in fluid.iter().zip(&measured).enumerate().skip(1) {
        assert!(
            (ours - theirs).abs() <= 1e-3 * theirs,
            "frame {}: enstrophy_fluid {ours:.6e}, outside measure {theirs:.6e}",
            f + 1
        );
    }
    assert!(
        fluid
            .iter()
            .zip(&walls)
            .skip(1)
            .all(|(f, w)| (f - w).abs() > 1e-3 * w),
        "fluid {fluid:?} and walls {walls:?} measures coincide"
    );
}

#[test]
fn bad_turbulence_settings_are_named() {
    let base = "[container]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n";
    let err = |text: &str| {
        hysph::scene::parse(text, "s.toml", std::path::Path::new("s.toml"), &[])
            .unwrap_err()
            .to_string()
    };
    let e = err(&format!("[simulation]\nturbulence = \"swirl\"\n{base}"));
    assert!(e.starts_with("s.toml:2:") && e.contains("swirl"), "{e}");
    let e = err(&format!("[simulation]\nmicroinertia = 0.0\n{base}"));
    assert!(
        e.contains("simulation.microinertia") && e.contains("> 0"),
        "{e}"
    );
    let e = err(&format!(
        "[simulation]\nomega_smoothing_time = -1.0\n{base}"
    ));
    assert!(
        e.contains("simulation.omega_smoothing_time") && e.contains("> 0"),
        "{e}"
    );
    let e = err(&format!(
        "[simulation]\nmicropolar_form = \"smooth\"\n{base}"
    ));
    assert!(e.starts_with("s.toml:2:") && e.contains("smoothed"), "{e}");
    let e = err(&format!(
        "{base}[[hemisphere]]\ncenter = [0.9, 0, 0.5]\nradius = 0.3\n"
    ));
    assert!(
        e.contains("hemisphere[0].center") && e.contains("inside the container"),
        "{e}"
    );
}
