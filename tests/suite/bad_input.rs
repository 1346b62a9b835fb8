//! Bad input of every kind in the table "Bad input" of docs/validation.md — scene files, meshes, `--set`
//! overrides, command-line arguments and damaged caches — each run through the `hysph` binary in a fresh
//! temporary folder. For each kind the test asserts the exit status, fragments of the message that name the
//! file, key or line and what is allowed, and what is written: nothing for a rejected scene, mesh,
//! override or argument (the out folder does not exist afterwards); for a damaged cache, every file under
//! the cache (names and bytes) as before the run except those the table names. Every kind tested here has
//! its row in the table, and all failing kinds are reported together.

use crate::common::{hysph, run};
use std::collections::BTreeMap;
use std::path::Path;

/// A small scene (tests/golden/tiny.toml, 0.1 s: 3 frames, a checkpoint after frame 2), spelled out here
/// so the line numbers the errors give stay fixed.
const SCENE: &str = r#"# The bad-input scene.
name = "tiny"
[simulation]
solver = "hysph"
particle_radius = 0.025
end_time = 0.1
fps = 20.0
checkpoint_every = 2
[container]
min = [-0.5, 0.0, -0.25]
max = [0.5, 0.6, 0.25]
[[fluid]]
min = [-0.5, 0.0, -0.2]
max = [-0.15, 0.3, 0.2]
[[obstacle]]
min = [0.1, 0.0, -0.25]
max = [0.15, 0.15, 0.05]
"#;

/// A closed tetrahedron with outward normals, 0.1 m along each axis.
const TETRA: &str =
    "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

/// What a kind leaves behind, by the table's last column.
#[derive(Default)]
enum Written {
    /// The out folder does not exist afterwards.
    #[default]
    Nothing,
    /// Everything under the out path (a cache, or a file) has the same names and bytes as before the run.
    Unchanged,
    /// A damaged cache after the run: `restored` files have their undamaged bake's bytes again,
    /// `volatile` ones may differ (stats.csv holds wall times), exactly the `added` files are new, and
    /// every other file is as before the run. Paths relative to the cache root.
    Repaired {
        restored: &'static [&'static str],
        volatile: &'static [&'static str],
        added: &'static [&'static str],
    },
    /// Not bad input after all: these files exist afterwards (relative to the out folder).
    Made(&'static [&'static str]),
}

/// One kind of bad input.
#[derive(Default)]
struct Kind {
    /// The table's first column, word for word.
    what: &'static str,
    /// Files written into the kind's folder first (`scene.toml`, meshes, a jobs file).
    files: Vec<(&'static str, Vec<u8>)>,
    /// For a damaged cache: the bake of [`SCENE`] is copied into `{out}` and this damages it.
    damage: Option<fn(&Path)>,
    /// The arguments; `{dir}` is the kind's folder, `{out}` its `out` folder, `{scene}` its scene.toml,
    /// `{baked}` the scene file the damaged caches were baked from.
    args: Vec<&'static str>,
    exit: i32,
    /// Fragments stderr must contain.
    stderr: Vec<String>,
    /// Fragments stdout must contain.
    stdout: Vec<String>,
    written: Written,
}

fn scene(text: &str) -> (&'static str, Vec<u8>) {
    ("scene.toml", text.as_bytes().to_vec())
}

/// [`SCENE`] with `from` replaced by `to` (which must be there).
fn edited(from: &str, to: &str) -> (&'static str, Vec<u8>) {
    assert!(SCENE.contains(from), "{from:?}");
    scene(&SCENE.replacen(from, to, 1))
}

/// [`SCENE`] with `more` appended.
fn plus(more: &str) -> (&'static str, Vec<u8>) {
    scene(&format!("{SCENE}{more}"))
}

fn file(name: &'static str, text: &str) -> (&'static str, Vec<u8>) {
    (name, text.as_bytes().to_vec())
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

/// Every file under `path` (or the file itself, as ""), by path relative to it.
fn snapshot(path: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, rel: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let name = format!("{rel}{}", p.file_name().unwrap().to_string_lossy());
            if p.is_dir() {
                walk(&p, &format!("{name}/"), out);
            } else {
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    if path.is_dir() {
        walk(path, "", &mut out);
    } else if path.exists() {
        out.insert(String::new(), std::fs::read(path).unwrap());
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let target = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &target);
        } else {
            std::fs::copy(&p, &target).unwrap();
        }
    }
}

/// The bad-input rows of docs/validation.md, by their first column.
fn documented() -> Vec<String> {
    let doc = std::fs::read_to_string(crate::common::root().join("docs/validation.md")).unwrap();
    let section = doc
        .split("\n## Bad input\n")
        .nth(1)
        .expect("docs/validation.md has a section \"Bad input\"");
    let section = section.split("\n## ").next().unwrap();
    section
        .lines()
        .filter_map(|l| l.strip_prefix("| ")?.split(" | ").next())
        .map(str::to_string)
        .collect()
}

/// The problems of one kind, run in `dir`; `baked`: the scene file and the bake the damaged-cache kinds
/// copy.
fn problems(k: &Kind, dir: &Path, baked: Option<(&Path, &Path)>) -> Vec<String> {
    std::fs::create_dir_all(dir).unwrap();
    for (name, bytes) in &k.files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let out = dir.join("out");
    if let Some(damage) = k.damage {
        let (_, base) = baked.expect("a damaged-cache kind needs the bake");
        copy_dir(base, &out);
        damage(&out);
    }
    let before = snapshot(&out);
    let baked_scene = baked
        .map(|(s, _)| s.display().to_string())
        .unwrap_or_default();
    let args: Vec<String> = k
        .args
        .iter()
        .map(|a| {
            a.replace("{out}", &out.display().to_string())
                .replace("{scene}", &dir.join("scene.toml").display().to_string())
                .replace("{baked}", &baked_scene)
                .replace("{dir}", &dir.display().to_string())
        })
        .collect();
    let o = run(hysph().args(&args).env("RAYON_NUM_THREADS", "1"));
    let (err, said) = (
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout),
    );
    let mut p = Vec::new();
    if o.status.code() != Some(k.exit) {
        p.push(format!("exit {:?}, not {}", o.status.code(), k.exit));
    }
    for n in &k.stderr {
        if !err.contains(n.as_str()) {
            p.push(format!("stderr does not say {n:?}"));
        }
    }
    for n in &k.stdout {
        if !said.contains(n.as_str()) {
            p.push(format!("stdout does not say {n:?}"));
        }
    }
    let after = snapshot(&out);
    match &k.written {
        Written::Nothing => {
            if out.exists() {
                p.push(format!(
                    "wrote {:?}",
                    after.keys().cloned().collect::<Vec<_>>()
                ));
            }
        }
        Written::Unchanged => {
            for (name, bytes) in &after {
                if before.get(name) != Some(bytes) {
                    p.push(format!("changed or added {name:?}"));
                }
            }
            for name in before.keys().filter(|n| !after.contains_key(*n)) {
                p.push(format!("removed {name:?}"));
            }
        }
        Written::Repaired {
            restored,
            volatile,
            added,
        } => {
            let base = snapshot(baked.expect("the bake").1);
            for name in restored.iter().chain(*volatile).chain(*added) {
                if !after.contains_key(*name) {
                    p.push(format!("no {name:?} afterwards"));
                }
            }
            for name in before.keys().filter(|n| !after.contains_key(*n)) {
                p.push(format!("removed {name:?}"));
            }
            for (name, bytes) in &after {
                let ok = if restored.contains(&name.as_str()) {
                    base.get(name) == Some(bytes)
                } else if volatile.contains(&name.as_str()) {
                    true
                } else if let Some(old) = before.get(name) {
                    old == bytes
                } else {
                    added.contains(&name.as_str())
                };
                if !ok {
                    p.push(format!("{name:?} is not as the table says"));
                }
            }
        }
        Written::Made(files) => {
            for f in *files {
                if !after.contains_key(*f) {
                    p.push(format!("no {f:?} afterwards"));
                }
            }
        }
    }
    if !p.is_empty() {
        p.push(format!("stderr:\n{err}\nstdout:\n{said}"));
    }
    p
}

/// Runs every kind, each in a folder of its own under a fresh temporary folder, and fails naming every
/// kind that does not behave as the table says (or has no row in it). `baked`: the scene file and the
/// bake the damaged-cache kinds copy.
fn check(kinds: Vec<Kind>, root: &Path, baked: Option<(&Path, &Path)>) {
    let rows = documented();
    let mut failed = Vec::new();
    for (i, k) in kinds.iter().enumerate() {
        let mut p = problems(k, &root.join(format!("kind{i:02}")), baked);
        if !rows.iter().any(|r| r == k.what) {
            p.insert(0, "no row in docs/validation.md, \"Bad input\"".into());
        }
        if !p.is_empty() {
            failed.push(format!("{} ({:?}):\n  {}", k.what, k.args, p.join("\n  ")));
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {} kinds fail:\n\n{}",
        failed.len(),
        kinds.len(),
        failed.join("\n\n")
    );
}

/// `hysph sim {scene} --out {out}`.
fn sim() -> Vec<&'static str> {
    vec!["sim", "{scene}", "--out", "{out}"]
}

#[test]
fn bad_scene_files_are_rejected_naming_file_line_and_key() {
    let kinds = vec![
        Kind {
            what: "TOML syntax error",
            files: vec![edited("[simulation]", "[simulation")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:3:", "invalid table header", "expected"]),
            ..Kind::default()
        },
        Kind {
            what: "unknown key",
            files: vec![edited("fps = 20.0", "fps = 20.0\nvisocity = 0.1")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:8:1:", "unknown field `visocity`", "`viscosity`"]),
            ..Kind::default()
        },
        Kind {
            what: "unknown section",
            files: vec![edited("[simulation]", "[simulatoin]")],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "scene.toml:3:",
                "unknown field `simulatoin`",
                "`simulation`",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "wrong type",
            files: vec![edited("end_time = 0.1", "end_time = \"soon\"")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:6:12:", "simulation.end_time", "expected f64"]),
            ..Kind::default()
        },
        Kind {
            what: "unknown solver",
            files: vec![edited("solver = \"hysph\"", "solver = \"sphx\"")],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "scene.toml:4:10:",
                "simulation.solver",
                "`hysph`, `dfsph`, `wcsph`",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "negative particle radius",
            files: vec![edited(
                "particle_radius = 0.025",
                "particle_radius = -0.025",
            )],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:5:1:", "simulation.particle_radius", "> 0"]),
            ..Kind::default()
        },
        Kind {
            what: "end time ≤ 0",
            files: vec![edited("end_time = 0.1", "end_time = 0.0")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:6:1:", "simulation.end_time", "> 0 (seconds)"]),
            ..Kind::default()
        },
        Kind {
            what: "value out of its range",
            files: vec![edited("fps = 20.0", "fps = 20.0\ncfl = 1.5")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:8:1:", "simulation.cfl", "(0, 1]"]),
            ..Kind::default()
        },
        Kind {
            what: "wall spacing out of its range",
            files: vec![edited("fps = 20.0", "fps = 20.0\nwall_spacing = 0.1")],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "scene.toml:8:1:",
                "simulation.wall_spacing",
                "between 0.25 and 1",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "obstacle thinner than a particle spacing",
            files: vec![edited(
                "max = [0.15, 0.15, 0.05]",
                "max = [0.12, 0.15, 0.05]",
            )],
            args: sim(),
            exit: 1,
            stderr: s(&["obstacle[0].max", "0.0200 m thick along x", "at least"]),
            ..Kind::default()
        },
        Kind {
            what: "fluid block outside the container",
            files: vec![edited("max = [-0.15, 0.3, 0.2]", "max = [0.7, 0.3, 0.2]")],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "scene.toml:14:1:",
                "fluid[0].max",
                "inside the container",
                "max = [0.5, 0.6, 0.25]",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "overlapping fluid blocks",
            files: vec![plus(
                "[[fluid]]\nmin = [-0.4, 0.0, -0.2]\nmax = [-0.2, 0.3, 0.2]\n",
            )],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:19:1:", "fluid[1].min", "overlap", "disjoint"]),
            ..Kind::default()
        },
        Kind {
            what: "no fluid",
            files: vec![edited(
                "[[fluid]]\nmin = [-0.5, 0.0, -0.2]\nmax = [-0.15, 0.3, 0.2]\n",
                "",
            )],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml: fluid:", "no fluid", "[[fluid]]"]),
            ..Kind::default()
        },
        Kind {
            what: "container with min ≥ max",
            files: vec![edited("max = [0.5, 0.6, 0.25]", "max = [-0.5, 0.6, 0.25]")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:11:1:", "container.max", "min < max"]),
            ..Kind::default()
        },
        Kind {
            what: "bad scene name",
            files: vec![edited("name = \"tiny\"", "name = \"../tiny\"")],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml:2:1:", "name:", "letters, digits"]),
            ..Kind::default()
        },
        Kind {
            what: "scene file that is not text",
            files: vec![("scene.toml", b"\xff\xfe[simulation]\n".to_vec())],
            args: sim(),
            exit: 1,
            stderr: s(&["scene.toml: cannot read the scene file", "UTF-8"]),
            ..Kind::default()
        },
    ];
    let tmp = tempfile::tempdir().unwrap();
    check(kinds, tmp.path(), None);
}

#[test]
fn bad_meshes_are_rejected_before_any_stage_writes() {
    let boundary = |obj: &str| plus(&format!("[[boundaries]]\nmesh = \"{obj}\"\n"));
    let open = file("open.obj", TETRA.trim_end_matches("f 2 3 4\n"));
    let kinds = vec![
        Kind {
            what: "missing OBJ file",
            files: vec![boundary("missing.obj")],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "scene.toml:19:1:",
                "boundaries[0].mesh",
                "missing.obj: cannot read the mesh file",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "OBJ that does not parse",
            files: vec![
                boundary("malformed.obj"),
                file("malformed.obj", "v 0 0 0\nv 0.1 0 0\nv 0 zero 0\nf 1 2 3\n"),
            ],
            args: vec!["surface", "{scene}", "--out", "{out}"],
            exit: 1,
            stderr: s(&[
                "scene.toml:19:1:",
                "boundaries[0].mesh",
                "malformed.obj:3:",
                "needs three numbers x y z",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "empty mesh",
            files: vec![
                boundary("empty.obj"),
                file("empty.obj", "# no faces\nv 0 0 0\n"),
            ],
            args: vec!["run", "{scene}", "--out", "{out}"],
            exit: 1,
            stderr: s(&[
                "boundaries[0].mesh",
                "empty.obj: the mesh has no faces",
                "needs triangles",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "open mesh as fluid",
            files: vec![
                plus("[[fluid]]\nmesh = \"open.obj\"\ntranslate = [0.3, 0.3, 0.0]\n"),
                open.clone(),
            ],
            args: vec!["import", "{scene}", "--out", "{out}"],
            exit: 1,
            stderr: s(&[
                "scene.toml:19:1:",
                "fluid[1].mesh",
                "open.obj: the mesh must be closed",
                "open edges",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "open mesh as rigid body",
            files: vec![
                plus(
                    "[[rigid_bodies]]\nmesh = \"open.obj\"\ntranslate = [0.3, 0.3, 0.0]\n\
                     density = 500.0\n",
                ),
                open,
            ],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "rigid_bodies[0].mesh",
                "open.obj: the mesh must be closed to be a rigid body",
                "every edge shared by two triangles",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "mesh fluid outside the container",
            files: vec![
                plus("[[fluid]]\nmesh = \"tetra.obj\"\ntranslate = [0.45, 0.3, 0.0]\n"),
                file("tetra.obj", TETRA),
            ],
            args: sim(),
            exit: 1,
            stderr: s(&["fluid[1].mesh", "not inside the container", "translate"]),
            ..Kind::default()
        },
        Kind {
            what: "bad mesh in a batch",
            files: vec![
                boundary("missing.obj"),
                file(
                    "jobs.toml",
                    "out = \"out\"\n[[job]]\nscene = \"scene.toml\"\n",
                ),
            ],
            args: vec!["batch", "{dir}/jobs.toml"],
            exit: 1,
            stderr: s(&[
                "jobs.toml: job[0]:",
                "boundaries[0].mesh",
                "missing.obj: cannot read the mesh file",
            ]),
            ..Kind::default()
        },
    ];
    let tmp = tempfile::tempdir().unwrap();
    check(kinds, tmp.path(), None);
}

#[test]
fn bad_overrides_are_rejected_naming_the_argument() {
    let set = |arg: &'static str| vec!["sim", "{scene}", "--out", "{out}", "--set", arg];
    let kinds = vec![
        Kind {
            what: "`--set` of an unknown key",
            args: set("simulation.fsp=3"),
            stderr: s(&["--set simulation.fsp=3:", "unknown field `fsp`", "`fps`"]),
            ..Kind::default()
        },
        Kind {
            what: "`--set` value that is not TOML",
            args: set("simulation.end_time=0.1.2"),
            stderr: s(&[
                "--set simulation.end_time=0.1.2:",
                "string \"0.1.2\"",
                "expected f64",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "`--set` value of the wrong type",
            args: set("simulation.gravity=true"),
            stderr: s(&[
                "--set simulation.gravity=true:",
                "boolean `true`",
                "expected an array of length 3",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "`--set` value out of its range",
            args: set("simulation.particle_radius=-0.01"),
            stderr: s(&[
                "--set simulation.particle_radius=-0.01:",
                "simulation.particle_radius",
                "> 0",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "`--set` without `=`",
            args: set("simulation.end_time"),
            stderr: s(&["--set simulation.end_time:", "expected KEY=VALUE"]),
            ..Kind::default()
        },
        Kind {
            what: "`--set` index past the array",
            args: set("fluid[3].velocity=[1, 0, 0]"),
            stderr: s(&["--set fluid[3].velocity", "`fluid` has 1 entries", "[3]"]),
            ..Kind::default()
        },
        Kind {
            what: "`--set` of something not a key path",
            args: set("simulation..end_time=1"),
            stderr: s(&[
                "--set simulation..end_time=1:",
                "not a key path like simulation.end_time",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "one bad `--set` among several",
            args: vec![
                "sim",
                "{scene}",
                "--out",
                "{out}",
                "--set",
                "simulation.end_time=0.1",
                "--set",
                "simulation.fps=fast",
                "--set",
                "simulation.cfl=0.5",
            ],
            stderr: s(&["error: --set simulation.fps=fast: ", "expected f64"]),
            ..Kind::default()
        },
    ]
    .into_iter()
    .map(|k| Kind {
        files: vec![scene(SCENE)],
        exit: 1,
        ..k
    })
    .collect();
    let tmp = tempfile::tempdir().unwrap();
    check(kinds, tmp.path(), None);
}

#[test]
fn bad_arguments_are_rejected_before_anything_runs() {
    let kinds = vec![
        Kind {
            what: "missing scene file",
            args: vec!["sim", "{dir}/missing.toml", "--out", "{out}"],
            exit: 1,
            stderr: s(&["missing.toml: cannot read the scene file", "No such file"]),
            ..Kind::default()
        },
        Kind {
            what: "scene path that is a folder",
            args: vec!["sim", "{dir}", "--out", "{out}"],
            exit: 1,
            stderr: s(&["cannot read the scene file", "Is a directory"]),
            ..Kind::default()
        },
        Kind {
            what: "unknown subcommand",
            args: vec!["simulatee", "{scene}", "--out", "{out}"],
            exit: 2,
            stderr: s(&["unrecognized subcommand 'simulatee'", "'sim'"]),
            ..Kind::default()
        },
        Kind {
            what: "unknown flag",
            args: vec!["sim", "{scene}", "--out", "{out}", "--frobnicate"],
            exit: 2,
            stderr: s(&["unexpected argument '--frobnicate'", "Usage:"]),
            ..Kind::default()
        },
        Kind {
            what: "`--frames` backwards",
            args: vec!["surface", "{scene}", "--out", "{out}", "--frames", "5-3"],
            exit: 2,
            stderr: s(&["--frames 5-3", "the first frame is after the last"]),
            ..Kind::default()
        },
        Kind {
            what: "`--frames` from 0",
            args: vec!["surface", "{scene}", "--out", "{out}", "--frames", "0-2"],
            exit: 2,
            stderr: s(&["'0-2' for '--frames", "frames count from 1"]),
            ..Kind::default()
        },
        Kind {
            what: "`--frames` past the last frame",
            args: vec!["surface", "{scene}", "--out", "{out}", "--frames", "5-9"],
            exit: 1,
            stderr: s(&["--frames 5-9", "the scene has frames 1-3"]),
            ..Kind::default()
        },
        Kind {
            what: "`--threads` not a number",
            args: vec!["sim", "{scene}", "--out", "{out}", "--threads", "abc"],
            exit: 2,
            stderr: s(&["'abc' for '--threads"]),
            ..Kind::default()
        },
        Kind {
            what: "`--threads 0`",
            args: vec!["sim", "{scene}", "--out", "{out}", "--threads", "0"],
            exit: 2,
            stderr: s(&["'0' for '--threads", "not a thread count", "≥ 1"]),
            ..Kind::default()
        },
        Kind {
            what: "unknown `--log-format`",
            args: vec!["sim", "{scene}", "--out", "{out}", "--log-format", "xml"],
            exit: 2,
            stderr: s(&["'xml' for '--log-format", "possible values: text, json"]),
            ..Kind::default()
        },
        Kind {
            what: "`--out` that is a file",
            files: vec![scene(SCENE), file("out", "not a folder\n")],
            args: sim(),
            exit: 1,
            stderr: s(&[
                "cannot create the output folder",
                "out/tiny: Not a directory",
            ]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph whitewater` on a scene without `[whitewater]`",
            args: vec!["whitewater", "{scene}", "--out", "{out}"],
            exit: 1,
            stderr: s(&[
                "scene.toml: the scene tiny has nothing for the `whitewater` stage",
                "add a [whitewater] section",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "`hysph ocean` on a scene without `[ocean]`",
            args: vec!["ocean", "{scene}", "--out", "{out}"],
            exit: 1,
            stderr: s(&[
                "scene.toml: the scene tiny has nothing for the `ocean` stage",
                "[ocean]",
            ]),
            ..Kind::default()
        },
        Kind {
            what: "`hysph clean --stage` of an unknown stage",
            args: vec!["clean", "{out}", "--stage", "bogus"],
            exit: 1,
            stderr: s(&["unknown stage `bogus`", "import, sim, whitewater"]),
            ..Kind::default()
        },
        Kind {
            what: "`hysph status` of a folder that does not exist",
            args: vec!["status", "{out}"],
            exit: 1,
            stderr: s(&["out: cannot read the cache folder", "No such file"]),
            ..Kind::default()
        },
    ]
    .into_iter()
    .map(|k| Kind {
        files: if k.files.is_empty() {
            vec![scene(SCENE)]
        } else {
            k.files
        },
        ..k
    })
    .collect();
    let tmp = tempfile::tempdir().unwrap();
    check(kinds, tmp.path(), None);
}

const FRAME_3: &str = "tiny/sim/frame_0003.ply";
const CHECKPOINT_2: &str = "tiny/sim/checkpoints/checkpoint_0002.bin";
const SIM_MANIFEST: &str = "tiny/sim/manifest.json";
const STATS: &str = "tiny/sim/stats.csv";
/// The wall times of the simulation's steps: not a cache, new on every run.
const TIMINGS: &str = "tiny/timings/sim.csv";

fn not_json(out: &Path) {
    std::fs::write(out.join(SIM_MANIFEST), "not json {\n").unwrap();
}

fn flip_frame_3(out: &Path) {
    let path = out.join(FRAME_3);
    let mut bytes = std::fs::read(&path).unwrap();
    let n = bytes.len() - 10;
    bytes[n] ^= 0xff;
    std::fs::write(&path, bytes).unwrap();
}

fn truncate_checkpoint(out: &Path) {
    let path = out.join(CHECKPOINT_2);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..100]).unwrap();
}

#[test]
fn damaged_caches_are_named_or_repaired_as_documented() {
    let tmp = tempfile::tempdir().unwrap();
    let baked = tmp.path().join("scene.toml");
    std::fs::write(&baked, SCENE).unwrap();
    let base = tmp.path().join("base");
    crate::common::bake(&baked, &base, "1", &[]);
    let baked_sim = || vec!["sim", "{baked}", "--out", "{out}"];
    let kinds = vec![
        Kind {
            what: "`hysph verify`: a manifest.json that is not JSON",
            damage: Some(not_json),
            args: vec!["verify", "{out}"],
            exit: 1,
            stderr: s(&["1 bad of 2 cached files under"]),
            stdout: s(&["BAD ", "tiny/sim: no readable manifest.json"]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph verify`: a corrupted frame",
            damage: Some(flip_frame_3),
            args: vec!["verify", "{out}"],
            exit: 1,
            stderr: s(&["1 bad of 8 cached files under"]),
            stdout: s(&["BAD ", FRAME_3, "content hash differs from the manifest"]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph verify`: a truncated checkpoint",
            damage: Some(truncate_checkpoint),
            args: vec!["verify", "{out}"],
            exit: 1,
            stderr: s(&["1 bad of 8 cached files under"]),
            stdout: s(&[CHECKPOINT_2, "has 100 bytes, the manifest says"]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph status`: a manifest.json that is not JSON",
            damage: Some(not_json),
            args: vec!["status", "{out}"],
            exit: 0,
            stdout: s(&["sim        damaged (no readable manifest)"]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph sim`: a manifest.json that is not JSON",
            damage: Some(not_json),
            args: baked_sim(),
            exit: 0,
            stdout: s(&["3 frames (0 from the cache)"]),
            stderr: s(&[
                "its manifest is damaged: previous cache kept in",
                "tiny/sim@damaged",
            ]),
            written: Written::Repaired {
                restored: &[SIM_MANIFEST],
                volatile: &[TIMINGS],
                added: &[
                    "tiny/sim@damaged/frame_0001.ply",
                    "tiny/sim@damaged/frame_0002.ply",
                    "tiny/sim@damaged/frame_0003.ply",
                    "tiny/sim@damaged/checkpoints/checkpoint_0002.bin",
                    "tiny/sim@damaged/stats.csv",
                    "tiny/sim@damaged/frames.csv",
                    "tiny/sim@damaged/manifest.json",
                ],
            },
            ..Kind::default()
        },
        Kind {
            what: "`hysph surface`: a corrupted upstream frame",
            damage: Some(flip_frame_3),
            args: vec!["surface", "{baked}", "--out", "{out}"],
            exit: 0,
            stderr: s(&["resuming after frame 2 from", "checkpoint_0002.bin"]),
            stdout: s(&["3 frames (2 from the cache)", "surface: frames 1-3 (3 made"]),
            written: Written::Repaired {
                restored: &[FRAME_3],
                volatile: &[TIMINGS],
                added: &[
                    "tiny/.surface.lock",
                    "tiny/surface/manifest.json",
                    "tiny/surface/surface_0001.ply",
                    "tiny/surface/surface_0002.ply",
                    "tiny/surface/surface_0003.ply",
                ],
            },
            ..Kind::default()
        },
        Kind {
            what: "`hysph sim`: a truncated checkpoint it needs",
            damage: Some(|out: &Path| {
                truncate_checkpoint(out);
                std::fs::remove_file(out.join(FRAME_3)).unwrap();
            }),
            args: baked_sim(),
            exit: 0,
            stdout: s(&["3 frames (0 from the cache)"]),
            written: Written::Repaired {
                restored: &[CHECKPOINT_2, FRAME_3],
                volatile: &[TIMINGS],
                added: &[],
            },
            ..Kind::default()
        },
        Kind {
            what: "`hysph sim`: a truncated checkpoint of a finished bake",
            damage: Some(truncate_checkpoint),
            args: baked_sim(),
            exit: 0,
            stderr: s(&["3 frames cached and verified"]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph verify`: a damaged stats.csv",
            damage: Some(|out: &Path| std::fs::write(out.join(STATS), "garbage,,,\n").unwrap()),
            args: vec!["verify", "{out}"],
            exit: 1,
            stderr: s(&["1 bad of 8 cached files under"]),
            stdout: s(&["BAD ", STATS, "(truncated)"]),
            written: Written::Unchanged,
            ..Kind::default()
        },
        Kind {
            what: "`hysph preview`: a damaged stats.csv",
            damage: Some(|out: &Path| std::fs::write(out.join(STATS), "garbage,,,\n").unwrap()),
            args: vec!["preview", "{baked}", "--out", "{out}"],
            exit: 0,
            stderr: s(&["a table does not match the manifest; simulating from the start"]),
            written: Written::Repaired {
                restored: &[STATS],
                volatile: &[TIMINGS],
                added: &[
                    "tiny/.preview.lock",
                    "tiny/preview/manifest.json",
                    "tiny/preview/frame_0001.png",
                    "tiny/preview/frame_0002.png",
                    "tiny/preview/frame_0003.png",
                    "tiny/preview/contact_sheet.png",
                    "tiny/preview/density_error.png",
                    "tiny/preview/energy.png",
                    "tiny/preview/iterations.png",
                ],
            },
            ..Kind::default()
        },
        Kind {
            what: "`hysph whitewater` before `hysph sim`",
            files: vec![scene(SCENE)],
            args: vec![
                "whitewater",
                "{scene}",
                "--out",
                "{out}",
                "--set",
                "whitewater.seed=0",
            ],
            exit: 0,
            stdout: s(&["3 frames (0 from the cache)", "whitewater: 3 frames"]),
            written: Written::Made(&[SIM_MANIFEST, "tiny/whitewater/manifest.json"]),
            ..Kind::default()
        },
    ];
    check(kinds, tmp.path(), Some((&baked, &base)));
}
