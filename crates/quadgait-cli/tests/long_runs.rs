//! Long work as a user on a cluster meets it: a long run streams its trace in bounded
//! memory, SIGINT and SIGTERM stop run, batch and sweep cleanly (finished work stays whole,
//! unfinished leaves nothing, exit 130 or 143), `--resume` runs only the rest and gives
//! the bytes of an uninterrupted run, a full disk leaves the old run, and `merge` refuses
//! an incomplete set of batch shards. Linux: signals through `sh -c kill`, memory from
//! /proc.
#![cfg(target_os = "linux")]

mod common;
use common::{listing, temp, text, BIN};

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A steady trot at 3 m/s of `duration` s, a trace row every `every` steps.
fn trot(dir: &Path, name: &str, duration: f64, every: u64) -> PathBuf {
    let p = dir.join(format!("{name}.toml"));
    fs::write(
        &p,
        format!(
            "name = \"{name}\"\nduration = {duration}\n[initial]\ngait = \"trot\"\n[speed]\nprofile = \"constant\"\nvalue = 3.0\n[output]\nevery = {every}\n"
        ),
    )
    .unwrap();
    p
}

fn spawn(cwd: &Path, args: &[&str]) -> Child {
    Command::new(BIN)
        .current_dir(cwd)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn quadgait(cwd: &Path, args: &[&str]) -> Output {
    spawn(cwd, args).wait_with_output().unwrap()
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("sh")
        .args(["-c", &format!("kill -{sig} {}", child.id())])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Waits (at most 60 s) until `ready()`.
fn wait_for(what: &str, ready: impl Fn() -> bool) {
    let t = Instant::now();
    while !ready() {
        assert!(t.elapsed() < Duration::from_secs(60), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Every file under `dir` (recursively) with its bytes, paths relative to `dir`.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.push((rel, fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_1000_s_run_traced_every_step_streams_in_bounded_memory() {
    // 10^6 rows of 66 numbers (the trace's width then): held in memory they were 528 MB of values and about 0.8 GB
    // of CSV text; streamed, a few blocks of 4096 rows. Bound: 64 MiB of resident memory.
    let d = temp("rss");
    let f = trot(&d, "long", 1000.0, 1);
    let child = spawn(&d, &["run", f.to_str().unwrap(), "-o", "out/long"]);
    let status = format!("/proc/{}/status", child.id());
    let mut peak_kib = 0u64;
    let mut child = child;
    loop {
        if let Ok(s) = fs::read_to_string(&status) {
            if let Some(kib) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            {
                peak_kib = peak_kib.max(kib);
            }
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Off a terminal no progress bar: stderr stays empty.
    assert_eq!(text(&out.stderr), "");
    assert!(peak_kib > 1000, "no reading of the run's memory");
    assert!(
        peak_kib < 64 * 1024,
        "peak resident memory {peak_kib} KiB, bound 65536 KiB"
    );
    // Every row is there, in order: the start at t = 0, the last at t = 1000 s.
    let trace = fs::File::open(d.join("out/long/trace.csv")).unwrap();
    let (mut rows, mut last) = (0u64, String::new());
    for (i, line) in BufReader::new(trace).lines().enumerate() {
        let line = line.unwrap();
        if i > 0 {
            let t: f64 = line.split(',').next().unwrap().parse().unwrap();
            assert!((t - (i - 1) as f64 * 1e-3).abs() < 1e-9, "row {i}: t = {t}");
            rows += 1;
        }
        last = line;
    }
    assert_eq!(rows, 1_000_001);
    assert!(
        last.starts_with("1000,") || last.starts_with("1000.0000"),
        "{last:.40}"
    );
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sigint_and_sigterm_stop_a_run_and_leave_the_old_one() {
    let d = temp("run-signal");
    // The old run in the folder.
    let short = trot(&d, "short", 0.5, 10);
    let o = quadgait(&d, &["run", short.to_str().unwrap(), "-o", "out/run"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let before = tree(&d.join("out/run"));
    // A run of 20 000 s (2e7 steps, several seconds), stopped once it is under way.
    let long = trot(&d, "long", 20000.0, 1000);
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let child = spawn(&d, &["run", long.to_str().unwrap(), "-o", "out/run"]);
        wait_for("the run's staging folder", || {
            listing(&d.join("out"))
                .iter()
                .any(|n| n.starts_with(".run.staging-"))
        });
        std::thread::sleep(Duration::from_millis(200));
        signal(&child, sig);
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(code), "{}", text(&out.stderr));
        let err = text(&out.stderr);
        assert!(
            err.contains(&format!("stopped by SIG{sig}"))
                && err.contains("nothing written")
                && err.lines().count() == 1,
            "{err}"
        );
        assert_eq!(text(&out.stdout), "");
        assert_eq!(tree(&d.join("out/run")), before, "SIG{sig}");
        assert_eq!(listing(&d.join("out")), ["run"], "leftovers after SIG{sig}");
    }
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_full_disk_fails_with_the_file_named_and_leaves_the_old_run() {
    // The shell limits the file size (as a full disk would stop the writes) and ignores
    // SIGXFSZ, so a write past 2 MiB fails with EFBIG instead of killing the process.
    let d = temp("full");
    let short = trot(&d, "short", 0.5, 10);
    let o = quadgait(&d, &["run", short.to_str().unwrap(), "-o", "out/run"]);
    assert!(o.status.success());
    let before = tree(&d.join("out/run"));
    let long = trot(&d, "long", 30.0, 1);
    let script = format!(
        "trap '' XFSZ; ulimit -f 2048; exec {BIN} run {} -o out/run",
        long.display()
    );
    let out = Command::new("sh")
        .current_dir(&d)
        .args(["-c", &script])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.starts_with("error: cannot write ") && err.contains("trace.csv"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(tree(&d.join("out/run")), before);
    assert_eq!(listing(&d.join("out")), ["run"]);
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_interrupted_batch_keeps_what_finished_and_resume_runs_the_rest() {
    let d = temp("batch");
    let inputs = d.join("in");
    fs::create_dir_all(&inputs).unwrap();
    for i in 0..5 {
        trot(&inputs, &format!("s{i}"), 400.0, 100);
    }
    // The reference: the whole batch, uninterrupted.
    let o = quadgait(&d, &["batch", "in", "-j", "1", "-o", "clean"]);
    assert!(o.status.success(), "{}", text(&o.stderr));

    let mut child = spawn(&d, &["batch", "in", "-j", "1", "-o", "res"]);
    // Each scenario's line comes as it finishes: wait for the first, then stop.
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    stdout.read_line(&mut first).unwrap();
    assert!(first.starts_with("ok  ") && first.contains("s0"), "{first}");
    signal(&child, "TERM");
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stdout, &mut rest).unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("stopped by SIGTERM") && err.contains("--resume"),
        "{err}"
    );
    assert!(rest.contains("not finished (SIGTERM)"), "{rest}");
    // Finished folders are whole and equal to the clean ones; the rest are absent.
    let done = listing(&d.join("res"));
    assert!(!done.is_empty() && done.len() < 5, "{done:?}");
    for name in &done {
        assert!(name.starts_with('s'), "leftover {name}");
        assert_eq!(
            tree(&d.join("res").join(name)),
            tree(&d.join("clean").join(name))
        );
    }

    let o = quadgait(&d, &["batch", "in", "-j", "1", "-o", "res", "--resume"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.starts_with("done ") && l.contains("complete already"))
            .count(),
        done.len(),
        "{stdout}"
    );
    assert_eq!(tree(&d.join("res")), tree(&d.join("clean")));
    // A changed scenario is not "complete": it runs again.
    trot(&inputs, "s0", 1.0, 100);
    let o = quadgait(&d, &["batch", "in", "-j", "1", "-o", "res", "--resume"]);
    let stdout = text(&o.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("ok  ") && l.contains("s0")),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("done ")).count(),
        4,
        "{stdout}"
    );
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_interrupted_sweep_resumes_to_the_bytes_of_an_uninterrupted_one() {
    let d = temp("sweep");
    // A transition map and 3 gaits x 4 speeds of 500 s: 13 runs of some 0.15 s each.
    let sweep = "name = \"sw\"\n[transition_map]\n[cost_table]\nspeeds = [1.0, 2.0, 3.0, 4.0]\nduration = 500.0\nmeasure = 4.0\n";
    fs::write(d.join("sw.toml"), sweep).unwrap();
    let o = quadgait(&d, &["sweep", "sw.toml", "-j", "1", "-o", "clean"]);
    assert!(o.status.success(), "{}", text(&o.stderr));

    let child = spawn(&d, &["sweep", "sw.toml", "-j", "1", "-o", "res"]);
    let journal = d.join("res/sweep-progress.jsonl");
    wait_for("three runs in the journal", || {
        fs::read_to_string(&journal).is_ok_and(|t| t.lines().count() >= 4)
    });
    signal(&child, "INT");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("stopped by SIGINT") && err.contains("--resume"),
        "{err}"
    );
    let kept = fs::read_to_string(&journal).unwrap().lines().count() - 1;
    assert!((3..13).contains(&kept), "{kept} runs in the journal");
    assert!(!d.join("res/sweep.json").exists());

    let o = quadgait(
        &d,
        &["sweep", "sw.toml", "-j", "2", "-o", "res", "--resume"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains(&format!("{kept} of 13 runs resumed")),
        "{}",
        text(&o.stdout)
    );
    assert!(
        !journal.exists(),
        "the journal goes once the outputs are written"
    );
    assert_eq!(tree(&d.join("res")), tree(&d.join("clean")));
    // Complete: nothing runs again.
    let o = quadgait(&d, &["sweep", "sw.toml", "-o", "res", "--resume"]);
    assert!(
        text(&o.stdout).contains("complete already"),
        "{}",
        text(&o.stdout)
    );
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn merge_refuses_a_batch_with_a_shard_missing() {
    let d = temp("merge");
    let inputs = d.join("in");
    fs::create_dir_all(&inputs).unwrap();
    for i in 0..4 {
        trot(&inputs, &format!("s{i}"), 0.2, 10);
    }
    for k in [0, 2] {
        let o = quadgait(
            &d,
            &[
                "batch",
                "in",
                "--shard",
                &format!("{k}/3"),
                "-o",
                &format!("p{k}"),
            ],
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let o = quadgait(&d, &["merge", "p0", "p2", "-o", "all"]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(
        err.contains("batch shard 1/3 is missing") && err.contains("--shard 1/3"),
        "{err}"
    );
    assert!(!d.join("all").exists());
    // With it, the merge has every scenario.
    let o = quadgait(&d, &["batch", "in", "--shard", "1/3", "-o", "p1"]);
    assert!(o.status.success());
    let o = quadgait(&d, &["merge", "p0", "p1", "p2", "-o", "all"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        listing(&d.join("all")),
        ["index.csv", "s0", "s1", "s2", "s3"]
    );
    // A folder that is not a shard's is named.
    fs::create_dir_all(d.join("stray/s9")).unwrap();
    let o = quadgait(&d, &["merge", "p0", "p1", "p2", "stray", "-o", "all2"]);
    assert!(
        text(&o.stderr).contains("stray: no batch-shard-K-of-N.json"),
        "{}",
        text(&o.stderr)
    );
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_long_run_on_a_terminal_shows_its_progress_and_eta() {
    // `script` (util-linux) gives the run a terminal; off one (every other test here)
    // stderr stays empty.
    let d = temp("tty");
    let f = trot(&d, "tty", 8000.0, 1000);
    let cmd = format!("{BIN} run {} -o out/tty", f.display());
    let out = Command::new("script")
        .current_dir(&d)
        // A CI shell may have no TERM; the bar draws on a terminal that names itself.
        .env("TERM", "xterm-256color")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
        .expect("script (util-linux) runs the command on a terminal");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let screen = text(&out.stdout);
    assert!(
        screen.contains("s model time") && screen.contains("eta "),
        "{screen:.2000}"
    );
    assert!(screen.contains("scenario tty: 8000.000 s of model time"));
    fs::remove_dir_all(&d).unwrap();
}
