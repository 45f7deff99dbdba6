//! A real Slurm cluster: the README's job array (`scripts/sweep.sbatch`)
//! submitted unchanged to a single-node Slurm started on this machine
//! (`tests/slurm/start.sh`: munge, slurmctld and slurmd on localhost), its
//! shards merged with `itersteer merge`, and the merged JSON and JUnit
//! compared byte for byte with an unsharded sweep of the same cases.
//!
//! When Slurm cannot be started the test fails with the reason; outside CI
//! (no `CI` variable) on a machine without Slurm's tools it says so and
//! passes nothing off as tested.

use std::path::PathBuf;
use std::process::{Command, Output};

const SCRIPT: &str = "scripts/sweep.sbatch";
const WORLDS: &str = "worlds/paper_example_1.toml worlds/paper_example_3.toml";
const SEEDS: &str = "1..4";
const SETS: &str = "--set supervisor.replan_period=0.1,0.2";

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("slurm");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Starts the cluster, or explains why it cannot.
fn start_slurm() -> Result<(), String> {
    let o = Command::new("bash")
        .arg("tests/slurm/start.sh")
        .output()
        .map_err(|e| format!("cannot run tests/slurm/start.sh: {e}"))?;
    if o.status.success() {
        Ok(())
    } else {
        Err(text(&o))
    }
}

#[test]
fn readme_job_array_on_slurm_merges_to_the_unsharded_sweep() {
    if let Err(why) = start_slurm() {
        let in_ci = std::env::var_os("CI").is_some();
        assert!(!in_ci, "Slurm cannot be started: {why}");
        eprintln!("NOT TESTED: Slurm cannot be started here: {why}");
        return;
    }
    let out = out_dir();
    let results = out.join("results");
    let bin = env!("CARGO_BIN_EXE_itersteer");
    let submit = Command::new("sbatch")
        .args(["--wait", "--parsable"])
        .arg(format!("--output={}/slurm-%A_%a.out", out.display()))
        .arg(SCRIPT)
        .env("ITERSTEER", bin)
        .env("WORLDS", WORLDS)
        .env("SEEDS", SEEDS)
        .env("SETS", SETS)
        .env("RESULTS", &results)
        .output()
        .unwrap();
    assert!(submit.status.success(), "sbatch: {}", text(&submit));
    let job = String::from_utf8_lossy(&submit.stdout).trim().to_string();
    // Sixteen tasks ran, each one shard.
    let logs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with(&format!("slurm-{job}_"))
        })
        .count();
    assert_eq!(logs, 16);
    let shards: Vec<String> = (1..=16)
        .map(|k| results.join(format!("shard-{k}")).display().to_string())
        .collect();
    let merged = (out.join("merged.json"), out.join("merged.xml"));
    let mut merge = Command::new(bin);
    merge.arg("merge").args(&shards);
    merge
        .arg("--json")
        .arg(&merged.0)
        .arg("--junit")
        .arg(&merged.1);
    let m = merge.output().unwrap();
    assert!(m.status.success(), "merge: {}", text(&m));

    let whole = out.join("whole");
    let mut sweep = Command::new(bin);
    sweep
        .arg("sweep")
        .args(WORLDS.split(' '))
        .args(["--seeds", SEEDS]);
    sweep.args(SETS.split(' ')).arg("--out").arg(&whole);
    sweep
        .arg("--junit")
        .arg(whole.join("junit.xml"))
        .arg("--quiet");
    let s = sweep.output().unwrap();
    assert!(s.status.success(), "sweep: {}", text(&s));
    let read = |p: &PathBuf| std::fs::read(p).unwrap();
    assert_eq!(read(&merged.0), read(&whole.join("results.json")));
    assert_eq!(read(&merged.1), read(&whole.join("junit.xml")));
    let doc: serde_json::Value = serde_json::from_slice(&read(&merged.0)).unwrap();
    assert_eq!(doc["cases"].as_array().unwrap().len(), 16);
}

#[test]
fn book_shows_the_job_array_script_as_committed() {
    let chapter = std::fs::read_to_string("docs/src/clusters.md").unwrap();
    let script = std::fs::read_to_string(SCRIPT).unwrap();
    assert!(
        chapter.contains(&format!("```sh\n{script}```")),
        "the book's Slurm script differs from {SCRIPT}"
    );
}
