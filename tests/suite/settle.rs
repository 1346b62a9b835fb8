//! The settled start (`[settle]`, docs/validation.md "The settled start"): the import stage relaxes the
//! lattice to rest with the scene's solver before t = 0. What it reaches, measured: a still pool moving at a
//! third of the lattice start's speed, a dam-break column that stays a column, the lighthouse shot without
//! foam before its waves; what it does not reach (the still-water target itself) is the ignored test of
//! tests/suite/still_water.rs. Its determinism on 1 and 2 threads is `meshes::mesh_import_is_deterministic`.

use crate::common;
use glam::Vec3A;
use hysph::scene::LoadedScene;

/// The still pool of tests/suite/still_water.rs: 0.2 m of water in a 0.5 × 0.5 m tank, r = 0.01 m.
const POOL: &str = r#"
[simulation]
particle_radius = 0.01
[container]
min = [0.0, 0.0, 0.0]
max = [0.5, 0.5, 0.5]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.5, 0.2, 0.5]
"#;

/// The mean particle speed after `end` s from the scene's lattice or from its settled start, m/s.
fn mean_speed_at(ls: &LoadedScene, settled: bool, end: f64) -> f64 {
    let mut sim = match settled {
        true => common::settled(ls),
        false => ls.build().unwrap(),
    };
    while end - sim.time > 1e-9 {
        sim.step(end - sim.time).expect("the pool stays stable");
    }
    let v = &sim.fluid.v;
    v.iter().map(|v| v.length() as f64).sum::<f64>() / v.len() as f64
}

/// Settled, the pool moves at 0.5 s at most half as fast as from the lattice, for hysph and dfsph
/// (measured with the start projection, the default: hysph 2.72 against 11.36 cm/s; dfsph 2.86 against
/// 11.40 cm/s; with the paper's projection as the default hysph 2.55 against 7.56). The target of
/// 0.2 cm/s is not met: the solvers themselves set the settled water moving again (docs/validation.md).
#[test]
fn a_settled_pool_moves_at_most_half_as_fast_as_the_lattice_start() {
    for solver in ["hysph", "dfsph"] {
        let ls = common::scene(POOL, &[&format!("simulation.solver={solver}")]);
        let lattice = mean_speed_at(&ls, false, 0.5);
        let settled = mean_speed_at(&ls, true, 0.5);
        eprintln!(
            "{solver}: mean speed at 0.5 s {:.3} cm/s from the lattice, {:.3} cm/s settled",
            100.0 * lattice,
            100.0 * settled
        );
        assert!(
            settled <= 0.5 * lattice,
            "{solver}: settled {settled} m/s against {lattice} m/s from the lattice"
        );
    }
}

/// A dam break's column settles in its temporary walls: no particle leaves the block's box (by more than
/// r/2), the centre of mass ends sinking below `settle.tolerance`, the top of the water stays within
/// 1.5 r of the lattice's top layer, and the particles keep the block's velocity.
#[test]
fn a_dam_break_column_settles_in_its_own_walls() {
    let ls = common::scene(
        common::SMALL_DAM_BREAK,
        &["fluid[0].velocity=[0.0, 0.0, 0.1]"],
    );
    let p = ls.prepare().unwrap();
    let (settled, report) = ls.settle(p.clone(), None, &mut |_| {}).unwrap();
    eprintln!("{report:?}");
    assert!(report.holding_particles > 0, "no temporary walls");
    assert!(report.sink_speed <= ls.scene.settle.tolerance);
    let b = ls.scene.fluid[0].as_box().unwrap();
    let r = ls.scene.simulation.particle_radius as f32;
    let lo = Vec3A::new(b.min[0] as f32, b.min[1] as f32, b.min[2] as f32) - 0.5 * r;
    let hi = Vec3A::new(b.max[0] as f32, b.max[1] as f32, b.max[2] as f32) + 0.5 * r;
    let out = settled
        .fluid_x
        .iter()
        .filter(|x| x.cmplt(lo).any() || x.cmpgt(hi).any())
        .count();
    assert_eq!(
        out, 0,
        "{out} particles left the column's box while it settled"
    );
    let top = |x: &[Vec3A]| x.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let (before, after) = (top(&p.fluid_x), top(&settled.fluid_x));
    eprintln!("top particle: lattice {before:.4} m, settled {after:.4} m");
    assert!(
        (before - after).abs() <= 1.5 * r,
        "the top moved from {before} to {after}"
    );
    assert!(settled
        .fluid_v
        .iter()
        .all(|v| *v == Vec3A::new(0.0, 0.0, 0.1)));
}

/// The lighthouse shot makes no foam before its waves arrive: no whitewater particle in the first 0.5 s
/// (from the lattice start it made 506 around the rock).
#[test]
fn the_lighthouse_shot_makes_no_whitewater_before_its_waves() {
    let scene = common::root().join("assets/scenes/lighthouse_waves.toml");
    let tmp = tempfile::tempdir().unwrap();
    let o = common::run(
        common::hysph()
            .arg("whitewater")
            .arg(&scene)
            .arg("--out")
            .arg(tmp.path())
            .args(["--set", "simulation.end_time=0.5"]),
    );
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{said}");
    assert!(said.contains("settled in"), "{said}");
    assert!(said.contains("at most 0 diffuse particles"), "{said}");
}

/// A settle that cannot finish within `settle.time_limit` stops naming the key and the sinking speed, and
/// writes no import stage; an out-of-range `[settle]` value names its key.
#[test]
fn a_settle_that_does_not_finish_names_its_key_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("pool.toml");
    std::fs::write(&scene, common::SMALL_DAM_BREAK).unwrap();
    let o = common::run(
        common::hysph()
            .args(["import", scene.to_str().unwrap(), "--out"])
            .arg(tmp.path().join("out"))
            .args(["--set", "settle.time_limit=0.02"]),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("settle.time_limit") && err.contains("mm/s"),
        "{err}"
    );
    assert!(!tmp.path().join("out/small/import").exists(), "{err}");
    for (set, key) in [
        ("settle.tolerance=0", "settle.tolerance"),
        ("settle.time_limit=-1", "settle.time_limit"),
    ] {
        let o = common::run(
            common::hysph()
                .args(["import", scene.to_str().unwrap(), "--out"])
                .arg(tmp.path().join("out"))
                .args(["--set", set]),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(key), "{set}: {err}");
    }
}
