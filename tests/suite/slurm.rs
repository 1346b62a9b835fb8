//! `hysph farm slurm` against a real Slurm: the generated scripts are submitted to the single-node cluster
//! that pipeline/slurm/local-cluster.sh starts on localhost (pipeline/test.sh and CI run it first), and the
//! caches the jobs leave are complete and verify.

use crate::common;
use common::{hysph, run};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// How long a test waits for its jobs: the three farm tests share the cluster's 2 CPUs and run beside
/// the rest of the suite, so a job may wait in the queue for the others' (each test's jobs run in
/// under a minute on an idle node).
const QUEUE_WAIT: Duration = Duration::from_secs(600);

/// Asserts that a Slurm cluster answers (pipeline/test.sh and CI start one on localhost). A node busy with
/// another test's jobs (allocated, completing) answers too; a node in any other state gets 30 s to come back.
fn assert_cluster_up() {
    let answering = || {
        Command::new("sinfo")
            .args(["-h", "-o", "%T"])
            .output()
            .map(|o| {
                String::from_utf8_lossy(&o.stdout).lines().any(|state| {
                    ["idle", "mixed", "allocated", "completing"].contains(&state.trim())
                })
            })
            .unwrap_or(false)
    };
    let start = Instant::now();
    while !answering() && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(500));
    }
    assert!(
        answering(),
        "no Slurm cluster answers; start one with `bash pipeline/slurm/local-cluster.sh` (root), as pipeline/test.sh does"
    );
}

/// Writes the jobs file `jobs` into `dir`, runs `hysph farm slurm` on it (1 CPU per task, 2 frames per
/// array task) and returns the scripts folder.
fn farm_scripts(dir: &Path, jobs: &str) -> PathBuf {
    farm_scripts_with(dir, jobs, 2)
}

/// [`farm_scripts`] with `per_task` frames per array task.
fn farm_scripts_with(dir: &Path, jobs: &str, per_task: usize) -> PathBuf {
    let file = dir.join("jobs.toml");
    fs::write(&file, jobs).unwrap();
    let o = run(hysph().args(["farm", "slurm"]).arg(&file).args([
        "--cpus-per-task",
        "1",
        "--frames-per-task",
        &per_task.to_string(),
    ]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join("cache/slurm")
}

/// Runs the scripts' `submit.sh` (it must succeed) and returns what it printed.
fn submit(scripts: &Path) -> String {
    let submit = Command::new("bash")
        .arg(scripts.join("submit.sh"))
        .output()
        .unwrap();
    assert!(
        submit.status.success(),
        "{}",
        String::from_utf8_lossy(&submit.stderr)
    );
    String::from_utf8_lossy(&submit.stdout).into_owned()
}

/// The JSON of a manifest, if it can be read.
fn read_manifest(m: &Path) -> Option<serde_json::Value> {
    fs::read_to_string(m)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
}

/// Waits (at most [`QUEUE_WAIT`]) until every manifest says complete; on a timeout names what `submit.sh` said
/// and the jobs' logs.
/// Waits until every manifest says complete and no job from `scripts` is left in the queue: a manifest is
/// complete once all its frames are there, and the job that brought the last frame then writes the stage's
/// whole-run files (contact sheet, plots) and ends.
fn wait_complete(manifests: &[PathBuf], scripts: &Path, said: &str) {
    let start = Instant::now();
    let queued = || {
        let out = std::process::Command::new("squeue")
            .args(["-h", "-o", "%o"])
            .output()
            .expect("squeue runs");
        let list = String::from_utf8_lossy(&out.stdout).into_owned();
        list.lines()
            .any(|l| l.contains(&*scripts.to_string_lossy()))
    };
    while !manifests
        .iter()
        .all(|m| read_manifest(m).is_some_and(|v| v["complete"] == true))
        || queued()
    {
        let logs: Vec<String> = fs::read_dir(scripts.join("logs"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .map(|e| fs::read_to_string(e.path()).unwrap_or_default())
                    .collect()
            })
            .unwrap_or_default();
        assert!(
            start.elapsed() < QUEUE_WAIT,
            "jobs did not finish in {QUEUE_WAIT:?}; submit said {said}; logs: {logs:?}"
        );
        std::thread::sleep(Duration::from_millis(300));
    }
}

#[test]
fn farm_scripts_run_on_a_real_slurm() {
    assert_cluster_up();
    let tmp = tempfile::tempdir().unwrap();
    let golden = common::root().join("tests/golden/tiny.toml");
    let jobs = format!(
            "out = \"cache\"\n[[job]]\nscene = \"{}\"\nset = [\"simulation.end_time=0.1\"]\n[job.vary]\n\"simulation.solver\" = [\"hysph\", \"dfsph\"]\n",
            golden.display()
    );
    let scripts = farm_scripts(tmp.path(), &jobs);
    let job = fs::read_to_string(scripts.join("sim_tiny-solver_dfsph.sbatch")).unwrap();
    assert!(
        job.contains("#SBATCH --requeue") && job.contains("'simulation.solver=\"dfsph\"'"),
        "{job}"
    );

    let said = submit(&scripts);
    assert_eq!(said.matches("simulation job").count(), 2, "{said}");
    // end_time 0.1 s at 20 fps: 3 frames, so 2 array tasks of 2 frames behind each simulation.
    for stage in ["surface", "vdb", "preview"] {
        assert_eq!(
            said.matches(&format!("{stage} array job")).count(),
            2,
            "{said}"
        );
    }
    assert!(said.contains("2 tasks of 2 frames"), "{said}");
    let array = fs::read_to_string(scripts.join("surface_tiny-solver_hysph.sbatch")).unwrap();
    assert!(
        array.contains("#SBATCH --array=1-2") && array.contains("--frames"),
        "{array}"
    );

    let manifests = ["tiny-solver_hysph", "tiny-solver_dfsph"].map(|n| {
        ["sim", "surface", "vdb", "preview"]
            .map(|stage| tmp.path().join(format!("cache/{n}/{stage}/manifest.json")))
    });
    let manifests: Vec<_> = manifests.into_iter().flatten().collect();
    wait_complete(&manifests, &scripts, &said);
    let v = run(hysph().arg("verify").arg(tmp.path().join("cache")));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
    // The job logs (.log; stderr goes to .err) are the JSON lines of --log-format json, for every job.
    let mut logs = 0;
    for e in fs::read_dir(scripts.join("logs")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "log") {
            for line in fs::read_to_string(&path).unwrap().lines() {
                let v: serde_json::Value = serde_json::from_str(line)
                    .unwrap_or_else(|_| panic!("{}: not JSON: {line}", path.display()));
                assert!(v["stage"].is_string(), "{line}");
            }
            logs += 1;
        }
    }
    // Per variant: the simulation and 2 tasks of each of 3 arrays.
    assert_eq!(logs, 2 * (1 + 3 * 2));
    // Two array tasks wrote into each surface manifest: all three frames are listed, once each.
    let m: serde_json::Value = serde_json::from_str(
        &fs::read_to_string(
            tmp.path()
                .join("cache/tiny-solver_dfsph/surface/manifest.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let frames: Vec<u64> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(frames, [1, 2, 3]);
}

/// A variant with `[whitewater]` gets a requeueable whitewater job behind its simulation and its arrays
/// behind both; a variant without it gets neither. On the real Slurm every stage completes in that order
/// and the preview has the whitewater counts plot.
#[test]
fn farm_scripts_chain_whitewater_behind_the_simulation() {
    assert_cluster_up();
    let tmp = tempfile::tempdir().unwrap();
    let golden = common::root().join("tests/golden/tiny.toml");
    let jobs = format!(
            "out = \"cache\"\n\
             [[job]]\nscene = \"{0}\"\nset = [\"simulation.end_time=0.1\"]\n\
             [[job]]\nscene = \"{0}\"\nset = [\"simulation.end_time=0.1\", \"name=\\\"tiny_ww\\\"\", \"whitewater.seed=0\"]\n",
            golden.display()
    );
    let scripts = farm_scripts(tmp.path(), &jobs);
    let job = fs::read_to_string(scripts.join("whitewater_tiny_ww.sbatch")).unwrap();
    assert!(
        job.contains("#SBATCH --requeue")
            && job.contains("--log-format json whitewater ")
            && job.contains("'whitewater.seed=0'")
            && !job.contains("--array"),
        "{job}"
    );
    assert!(!scripts.join("whitewater_tiny.sbatch").exists());
    let script = fs::read_to_string(scripts.join("submit.sh")).unwrap();
    let lines: Vec<&str> = script.lines().collect();
    let at = |needle: &str| {
        lines
            .iter()
            .position(|l| l.contains(needle))
            .unwrap_or_else(|| panic!("no `{needle}` in {script}"))
    };
    let ww = at("ww=$(sbatch --parsable --dependency=afterok:$sim whitewater_tiny_ww.sbatch)");
    assert!(at("sim=$(sbatch --parsable sim_tiny_ww.sbatch)") < ww);
    for stage in ["surface", "vdb", "preview"] {
        assert!(
            at(&format!(
                "--dependency=afterok:$sim:$ww {stage}_tiny_ww.sbatch"
            )) > ww,
            "{script}"
        );
        at(&format!("--dependency=afterok:$sim {stage}_tiny.sbatch"));
    }

    let said = submit(&scripts);
    assert_eq!(said.matches("whitewater job").count(), 1, "{said}");
    let manifest =
        |n: &str, stage: &str| tmp.path().join(format!("cache/{n}/{stage}/manifest.json"));
    let mut manifests: Vec<_> = ["sim", "whitewater", "surface", "vdb", "preview"]
        .iter()
        .map(|s| manifest("tiny_ww", s))
        .collect();
    manifests.push(manifest("tiny", "preview"));
    wait_complete(&manifests, &scripts, &said);
    assert!(!tmp.path().join("cache/tiny/whitewater").exists());
    let preview = read_manifest(&manifest("tiny_ww", "preview")).unwrap();
    assert!(
        preview["frames"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["frame"] == 0 && e["file"] == "whitewater_counts.png"),
        "{preview}"
    );
    // The whitewater job's log is JSON lines of its stage.
    let log = fs::read_dir(scripts.join("logs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.starts_with("whitewater_tiny_ww_") && n.ends_with(".log")
        })
        .expect("the whitewater job's log");
    let text = fs::read_to_string(&log).unwrap();
    assert!(!text.is_empty());
    for line in text.lines() {
        let v: serde_json::Value =
            serde_json::from_str(line).unwrap_or_else(|_| panic!("not JSON: {line}"));
        assert!(v["stage"].is_string(), "{line}");
    }
    let v = run(hysph().arg("verify").arg(tmp.path().join("cache")));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
}

/// An array task cancelled mid-frame (`scancel`, as a preemption or an operator does) and put back with
/// `scontrol requeue` runs again and leaves the surface stage byte-identical to an uninterrupted local
/// run, with no temporary left behind.
#[test]
fn a_cancelled_and_requeued_array_task_resumes_to_the_same_bytes() {
    assert_cluster_up();
    let tmp = tempfile::tempdir().unwrap();
    let golden = common::root().join("tests/golden/tiny.toml");
    // 31 frames of fine surfaces (about 25 ms each here), 16 per task.
    let sets = ["simulation.end_time=1.5", "surface.cube_size=0.25"];
    let jobs = format!(
        "out = \"cache\"\n[[job]]\nscene = \"{}\"\nset = {sets:?}\n",
        golden.display()
    );
    let scripts = farm_scripts_with(tmp.path(), &jobs, 16);
    let said = submit(&scripts);
    let array: String = said
        .lines()
        .find_map(|l| l.split("surface array job ").nth(1))
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("no surface array job in {said}"))
        .to_string();
    let task = format!("{array}_1");
    let manifest = tmp.path().join("cache/tiny/surface/manifest.json");
    // Task 1 (frames 1-16) is cancelled once it has made a frame and before it has made them all.
    let made = || {
        read_manifest(&manifest).map_or(0, |v| {
            v["frames"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|e| (1..=16).contains(&e["frame"].as_u64().unwrap()))
                .count()
        })
    };
    let start = Instant::now();
    while made() == 0 {
        assert!(
            start.elapsed() < QUEUE_WAIT,
            "task 1 never made a frame; {said}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let o = Command::new("scancel").arg(&task).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cut = made();
    assert!(
        cut < 16,
        "task 1 finished ({cut} frames) before it was cancelled"
    );
    // Wait until Slurm has ended the task, then requeue it and let it start at once.
    let state = || {
        let o = Command::new("squeue")
            .args(["-h", "-t", "all", "-o", "%T", "-j", &task])
            .output()
            .unwrap();
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    while !state().contains("CANCELLED") {
        assert!(start.elapsed() < QUEUE_WAIT, "task 1: {}", state());
        std::thread::sleep(Duration::from_millis(100));
    }
    let o = Command::new("scontrol")
        .args(["requeue", &task])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new("scontrol")
        .args(["update", &format!("JobId={task}"), "StartTime=now"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    wait_complete(std::slice::from_ref(&manifest), &scripts, &said);
    let restarts = Command::new("scontrol")
        .args(["show", "job", &task])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&restarts.stdout);
    assert!(
        text.contains("Restarts=1"),
        "task 1 did not run again: {text}"
    );

    // The same stage made in one go, locally.
    let local = tmp.path().join("local");
    common::run_stage("surface", &golden, &local, "1", &sets);
    let files = |d: &Path| {
        let mut v: Vec<(String, Vec<u8>)> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    fs::read(&p).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let farmed = files(&tmp.path().join("cache/tiny/surface"));
    let expected = files(&local.join("tiny/surface"));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&farmed),
        names(&expected),
        "cancelled after {cut} frames"
    );
    for ((n, a), (_, b)) in farmed.iter().zip(&expected) {
        assert!(
            a == b,
            "{n} differs from the uninterrupted run (cancelled after {cut} frames)"
        );
    }
    let v = run(hysph().arg("verify").arg(tmp.path().join("cache")));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
}
