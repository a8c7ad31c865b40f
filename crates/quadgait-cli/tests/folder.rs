//! A run folder is one run: killed at any moment, written by two processes at once, or
//! left half-done by a killed writer, `out/run` holds the files of one complete run (the
//! old or the new one) or nothing.

mod common;
use common::{temp, BIN};

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A scenario of `duration` s recorded every step (so that writing takes a while).
fn scenario(dir: &Path, name: &str, duration: f64) -> PathBuf {
    let p = dir.join(format!("{name}.toml"));
    fs::write(
        &p,
        format!(
            "name = \"{name}\"\nduration = {duration}\n[initial]\ngait = \"trot\"\n[speed]\nprofile = \"constant\"\nvalue = 3.0\n[output]\nevery = 1\n"
        ),
    )
    .unwrap();
    p
}

/// The run in `dir` is whole: the summary, the scenario and the trace are of one run.
/// Returns its duration, or None when the folder is absent.
fn whole_run(dir: &Path) -> Option<f64> {
    if !dir.exists() {
        return None;
    }
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let duration = summary["duration"].as_f64().unwrap();
    assert_eq!(summary["scenario"]["duration"].as_f64(), Some(duration));
    let trace = fs::read_to_string(dir.join("trace.csv")).unwrap();
    // The header, the start, then a row after every step.
    let rows = trace.lines().count() - 2;
    assert_eq!(
        rows as f64,
        (duration / 0.001).round(),
        "trace of another run"
    );
    let scen = fs::read_to_string(dir.join("scenario.toml")).unwrap();
    assert!(
        scen.contains(&format!("duration = {duration}")),
        "{scen:.200}"
    );
    let events = fs::read_to_string(dir.join("events.csv")).unwrap();
    let last_event: f64 = events
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or(0.0);
    assert!(last_event <= duration + 1e-9);
    // Nothing else: no temporary file of a killed write.
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["events.csv", "scenario.toml", "summary.json", "trace.csv"]
    );
    Some(duration)
}

fn run(cwd: &Path, file: &Path, out: &str) -> std::process::Child {
    Command::new(BIN)
        .current_dir(cwd)
        .args(["run", file.to_str().unwrap(), "-o", out])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_run_killed_at_any_moment_leaves_the_old_run_or_the_new_one() {
    let cwd = temp("kill");
    let old = scenario(&cwd, "old", 2.0);
    let new = scenario(&cwd, "new", 6.0);
    assert!(run(&cwd, &old, "out/run").wait().unwrap().success());
    assert_eq!(whole_run(&cwd.join("out/run")), Some(2.0));
    let mut seen = std::collections::BTreeSet::new();
    for k in 0..24 {
        let mut child = run(&cwd, &new, "out/run");
        std::thread::sleep(Duration::from_millis(15 * k));
        let _ = child.kill();
        let _ = child.wait();
        // What a reader finds now; then what the next writer makes of the leftovers.
        let now = whole_run(&cwd.join("out/run"));
        assert!(matches!(now, None | Some(2.0) | Some(6.0)), "{now:?}");
        seen.insert(format!("{now:?}"));
        // The next run (the old scenario) finishes the killed one's swap or discards it,
        // and leaves exactly its own run.
        assert!(run(&cwd, &old, "out/run").wait().unwrap().success());
        assert_eq!(whole_run(&cwd.join("out/run")), Some(2.0));
        let leftovers: Vec<String> = fs::read_dir(cwd.join("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "run")
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
    // The kills fell both before and after the swap.
    assert!(seen.len() >= 2, "{seen:?}");
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn two_runs_into_one_folder_never_mix_and_the_second_is_told_why() {
    let cwd = temp("two");
    let a = scenario(&cwd, "a", 3.0);
    let b = scenario(&cwd, "b", 4.0);
    let mut refused = 0;
    for _ in 0..6 {
        let (mut x, mut y) = (run(&cwd, &a, "out/run"), run(&cwd, &b, "out/run"));
        for child in [&mut x, &mut y] {
            let status = child.wait().unwrap();
            if !status.success() {
                let mut err = String::new();
                use std::io::Read;
                child
                    .stderr
                    .take()
                    .unwrap()
                    .read_to_string(&mut err)
                    .unwrap();
                assert!(err.contains("another quadgait (process "), "{err}");
                assert!(err.contains("out/run"), "{err}");
                refused += 1;
            }
        }
        let d = whole_run(&cwd.join("out/run"));
        assert!(matches!(d, Some(3.0) | Some(4.0)), "{d:?}");
    }
    // Started together, they overlap at least once.
    assert!(refused > 0);
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn an_unwritable_or_file_target_fails_before_simulating() {
    let cwd = temp("unwritable");
    fs::write(cwd.join("a-file"), b"x").unwrap();
    let long = scenario(&cwd, "long", 600.0);
    let start = std::time::Instant::now();
    let out = Command::new(BIN)
        .current_dir(&cwd)
        .args(["run", long.to_str().unwrap(), "-o", "a-file"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("a-file") && err.contains("is a file"), "{err}");
    let out = Command::new(BIN)
        .current_dir(&cwd)
        .args(["run", long.to_str().unwrap(), "-o", "a-file/run"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    // 600 s of model time would take seconds: the error came first.
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_stale_lock_and_a_killed_writers_ready_folder_are_taken_over() {
    use quadgait_scenario::folder::RunFolder;
    let cwd = temp("stale");
    let target = cwd.join("run");
    // A process id that does not exist.
    let dead = (400_000..4_000_000)
        .find(|p| !Path::new(&format!("/proc/{p}")).exists())
        .unwrap();
    fs::write(cwd.join(".run.lock"), format!("{dead}\n")).unwrap();
    let ready = cwd.join(format!(".run.ready-{dead}-0"));
    fs::create_dir(&ready).unwrap();
    fs::write(ready.join("summary.json"), b"{}").unwrap();
    let staging = cwd.join(format!(".run.staging-{dead}-1"));
    fs::create_dir(&staging).unwrap();
    fs::write(staging.join("trace.csv"), b"half").unwrap();
    // The writer was killed between its two renames: no target; the complete `.ready`
    // folder takes its place, the half-written staging folder goes.
    let f = RunFolder::begin(&target).unwrap();
    assert_eq!(fs::read(target.join("summary.json")).unwrap(), b"{}");
    assert!(!staging.exists() && !ready.exists());
    // Held: a second writer in this process is refused.
    let e = RunFolder::begin(&target).unwrap_err().to_string();
    assert!(e.contains("another quadgait (process "), "{e}");
    fs::write(f.staging().join("summary.json"), b"new").unwrap();
    f.commit().unwrap();
    assert_eq!(fs::read(target.join("summary.json")).unwrap(), b"new");
    // Dropped without a commit: the target stays, nothing is left over.
    let f = RunFolder::begin(&target).unwrap();
    fs::write(f.staging().join("summary.json"), b"never").unwrap();
    drop(f);
    assert_eq!(fs::read(target.join("summary.json")).unwrap(), b"new");
    let names: Vec<_> = fs::read_dir(&cwd)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["run"]);
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_folder_of_other_files_is_never_replaced() {
    // `-o .` or `-o my-project` must not delete the user's files.
    let cwd = temp("foreign");
    let mine = cwd.join("my-project");
    fs::create_dir_all(&mine).unwrap();
    fs::write(mine.join("notes.txt"), b"keep me").unwrap();
    fs::write(mine.join("summary.json"), b"{}").unwrap();
    let s = scenario(&cwd, "s", 0.2);
    let out = Command::new(BIN)
        .current_dir(&cwd)
        .args(["run", s.to_str().unwrap(), "-o", "my-project"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not a quadgait run (notes.txt)"), "{err}");
    assert_eq!(fs::read(mine.join("notes.txt")).unwrap(), b"keep me");
    let out = Command::new(BIN)
        .current_dir(&mine)
        .args(["run", s.to_str().unwrap(), "-o", "."])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(fs::read(mine.join("notes.txt")).unwrap(), b"keep me");
    fs::remove_dir_all(&cwd).unwrap();
}
