//! End-to-end tests of the `quadgait` binary: the default run, every shipped scenario,
//! batches with failures, bad inputs, and atomic output files.
//!
//! Expected switch speeds come from the closed form of docs/MODEL.md section 8, computed here:
//! `x_up = r + sqrt(r^2 - 1)` with `r = 1.2`, `v0 = 1, 3, 9` m/s; never from the program.

mod common;
use common::{listing, quadgait, repo, summary, temp, text, BIN};

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Number of trace columns of the contract (12 + 4 x 12 + 6).
const TRACE_COLUMNS: usize = 73;

fn scenarios_dir() -> PathBuf {
    repo().join("scenarios")
}

/// The switch speeds of docs/MODEL.md section 8 for the default parameters.
fn x_up() -> f64 {
    let r: f64 = 1.2;
    r + (r * r - 1.0).sqrt()
}

/// The trace header the column table describes: each entry's name, a per-leg group as
/// `NAME_LF NAME_RF NAME_LH NAME_RH`.
fn table_header() -> Vec<String> {
    let mut names = Vec::new();
    for c in quadgait_scenario::COLUMNS {
        if c.per_leg {
            names.extend(["LF", "RF", "LH", "RH"].map(|leg| format!("{}_{leg}", c.name)));
        } else {
            names.push(c.name.to_string());
        }
    }
    names
}

/// A trace file is complete: the column table's header of 73 names, exactly `rows` rows
/// of 73 numbers, a final newline, the first row at 0 s (the start) and the last at `end`
/// s (the last step is always recorded).
fn assert_complete_trace(path: &Path, end: f64, rows: usize) {
    let t = fs::read_to_string(path).unwrap();
    assert!(
        t.ends_with('\n'),
        "{} does not end with a newline",
        path.display()
    );
    let mut lines = t.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), TRACE_COLUMNS);
    assert_eq!(header, table_header());
    assert_eq!(header[..5], ["time", "x", "y", "psi", "xdot"]);
    let first: f64 = t
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(first, 0.0, "the first row is the start");
    let mut last = f64::NAN;
    let mut count = 0;
    for l in lines {
        count += 1;
        let cells: Vec<&str> = l.split(',').collect();
        assert_eq!(
            cells.len(),
            TRACE_COLUMNS,
            "short row in {}",
            path.display()
        );
        for c in &cells {
            assert!(c.parse::<f64>().is_ok(), "not a number: {c:?}");
        }
        last = cells[0].parse().unwrap();
    }
    assert!(
        (last - end).abs() < 1e-9,
        "last row at {last} s, expected {end} s"
    );
    assert_eq!(count, rows, "rows of {}", path.display());
}

/// One row of events.csv: time, kind, and the other cells as text.
struct EventRow {
    time: f64,
    kind: String,
    cells: Vec<String>,
}

/// events.csv parsed: the header must be the documented one.
fn read_events(dir: &Path) -> Vec<EventRow> {
    let t = fs::read_to_string(dir.join("events.csv")).unwrap();
    let mut lines = t.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,event,leg,foot_x,from,to,speed,energy,amplitude,reason"
    );
    lines
        .map(|l| {
            let cells: Vec<String> = l.split(',').map(str::to_owned).collect();
            assert_eq!(cells.len(), 10, "{l}");
            EventRow {
                time: cells[0].parse().unwrap(),
                kind: cells[1].clone(),
                cells,
            }
        })
        .collect()
}

/// Contact events alternate per leg (a leg lifts off only after it touched down and vice
/// versa), carry a foot position only at touch-down, and come in time order.
fn assert_contacts_alternate(events: &[EventRow]) {
    let mut last_kind: [Option<&str>; 4] = [None; 4];
    let mut t = 0.0;
    for e in events {
        assert!(e.time >= t, "events out of order at {}", e.time);
        t = e.time;
        if e.kind != "touch_down" && e.kind != "lift_off" {
            continue;
        }
        let leg = ["LF", "RF", "LH", "RH"]
            .iter()
            .position(|n| *n == e.cells[2])
            .expect("a leg name");
        assert_ne!(
            last_kind[leg],
            Some(e.kind.as_str()),
            "{} twice at {}",
            e.kind,
            e.time
        );
        last_kind[leg] = Some(if e.kind == "touch_down" {
            "touch_down"
        } else {
            "lift_off"
        });
        assert_eq!(
            e.cells[3].is_empty(),
            e.kind == "lift_off",
            "foot_x at {}",
            e.time
        );
    }
}

fn assert_no_temp_files(dir: &Path) {
    for name in listing(dir) {
        assert!(
            !name.starts_with('.') && !name.contains(".tmp"),
            "temporary file left behind: {}",
            dir.join(name).display()
        );
    }
}

#[test]
fn default_run_works_from_an_empty_folder_and_switches_at_the_predicted_speeds() {
    let cwd = temp("default");
    let out = quadgait(&cwd, &["run"]);
    assert!(out.status.success(), "stderr: {}", text(&out.stderr));
    assert!(out.stderr.is_empty(), "stderr: {}", text(&out.stderr));
    let stdout = text(&out.stdout);
    for pair in [
        "walk -> trot",
        "trot -> gallop",
        "gallop -> trot",
        "trot -> walk",
    ] {
        assert!(stdout.contains(pair), "table lacks {pair}:\n{stdout}");
    }
    assert!(stdout.contains("mean speed") && stdout.contains("falls"));
    assert!(stdout.contains("energy per distance"));

    let dir = cwd.join("out/default-ramp");
    assert_eq!(
        listing(&dir),
        ["events.csv", "scenario.toml", "summary.json", "trace.csv"]
    );
    let s = summary(&dir);
    assert_eq!(s["falls"], 0);
    assert!(s["halted"].is_null());

    let x = x_up();
    let expected = [
        ("walk", "trot", x * 1.0),
        ("trot", "gallop", x * 3.0),
        ("gallop", "trot", 9.0 / x),
        ("trot", "walk", 3.0 / x),
    ];
    let switches = s["switches"].as_array().unwrap();
    assert_eq!(switches.len(), 4, "{switches:?}");
    // The measured speed, read back from the trace near each switch time.
    let trace = fs::read_to_string(dir.join("trace.csv")).unwrap();
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (it, iv) = (
        header.iter().position(|c| *c == "time").unwrap(),
        header.iter().position(|c| *c == "xdot").unwrap(),
    );
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (c[it], c[iv])
        })
        .collect();
    for (sw, (from, to, v)) in switches.iter().zip(expected) {
        assert_eq!(sw["from_name"], from);
        assert_eq!(sw["to_name"], to);
        let speed = sw["speed"].as_f64().unwrap();
        // Measured worst 1.9e-4 (trot -> walk); the bound is about 3x.
        assert!(
            (speed - v).abs() / v < 7e-4,
            "{from} -> {to} at {speed} m/s, MODEL.md section 8 predicts {v} m/s"
        );
        let t = sw["time"].as_f64().unwrap();
        let near = rows
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .unwrap();
        // The row nearest the switch is at most 5 ms away: the speed moves by at most
        // 5 ms x 0.4 m/s^2 (the ramp) there.
        assert!(
            (near.1 - v).abs() / v < 2e-3,
            "{from} -> {to}: trace speed {} m/s at {} s, predicted {v}",
            near.1,
            near.0
        );
        // The switch happens while the command moves the right way.
        assert!(t > 2.0);
    }
    // 74 000 steps, a row every 10 steps.
    assert_complete_trace(&dir.join("trace.csv"), 74.0, 7401);
    // events.csv holds the same switches, in order, with the summary's bits.
    let events = read_events(&dir);
    assert_contacts_alternate(&events);
    let sw_rows: Vec<&EventRow> = events.iter().filter(|e| e.kind == "switch").collect();
    assert_eq!(sw_rows.len(), 4);
    for (row, (sw, (from, to, _))) in sw_rows.iter().zip(switches.iter().zip(expected)) {
        assert_eq!((row.cells[4].as_str(), row.cells[5].as_str()), (from, to));
        assert_eq!(row.time, sw["time"].as_f64().unwrap());
        assert_eq!(
            row.cells[6].parse::<f64>().unwrap(),
            sw["speed"].as_f64().unwrap()
        );
    }
    assert!(events.iter().all(|e| e.kind != "halt"));
    assert_no_temp_files(&dir);
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn the_schema_reference_names_exactly_the_required_keys() {
    // scenarios/default-ramp.toml and the README say which keys are required; a file of
    // only those runs, and one without any of them fails naming it.
    let reference = fs::read_to_string(scenarios_dir().join("default-ramp.toml")).unwrap();
    let readme = fs::read_to_string(repo().join("README.md")).unwrap();
    assert!(
        reference.contains("# This file doubles as the schema reference. Required: `name`, `duration` and `[speed]`;"),
        "{reference:.1200}"
    );
    assert!(readme.contains("`name`, `duration` and\n`[speed]` are required"));
    let cwd = temp("required");
    let parts = [
        ("name", "name = \"m\"\n"),
        ("duration", "duration = 0.1\n"),
        ("speed", "[speed]\nprofile = \"constant\"\nvalue = 1.0\n"),
    ];
    let all: String = parts.iter().map(|(_, t)| *t).collect();
    fs::write(cwd.join("all.toml"), &all).unwrap();
    let o = quadgait(&cwd, &["check", "all.toml"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for (key, t) in parts {
        fs::write(cwd.join("less.toml"), all.replace(t, "")).unwrap();
        let o = quadgait(&cwd, &["check", "less.toml"]);
        assert_eq!(o.status.code(), Some(1), "without {key}");
        assert!(
            text(&o.stderr).contains(&format!("missing field `{key}`")),
            "{}",
            text(&o.stderr)
        );
    }
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn the_shipped_default_ramp_file_is_the_embedded_default() {
    let cwd = temp("same-default");
    let a = quadgait(&cwd, &["run", "-o", "a"]);
    let file = scenarios_dir().join("default-ramp.toml");
    let b = quadgait(&cwd, &["run", file.to_str().unwrap(), "-o", "b"]);
    assert!(a.status.success() && b.status.success());
    for f in ["summary.json", "trace.csv", "events.csv", "scenario.toml"] {
        assert!(
            fs::read(cwd.join("a").join(f)).unwrap() == fs::read(cwd.join("b").join(f)).unwrap(),
            "{f} differs between `run` and `run scenarios/default-ramp.toml`"
        );
    }
    // The folder alone repeats the run, bit for bit.
    let c = quadgait(&cwd, &["run", "a/scenario.toml", "-o", "c"]);
    assert!(c.status.success(), "{}", text(&c.stderr));
    assert!(
        fs::read(cwd.join("a/trace.csv")).unwrap() == fs::read(cwd.join("c/trace.csv")).unwrap()
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn every_shipped_scenario_runs_and_does_what_its_comment_says() {
    let x = x_up();
    // name, expected switch (from, to, speed), steady command speed
    type Expect<'a> = (&'a str, Option<(&'a str, &'a str, f64)>, Option<f64>);
    let expect: &[Expect] = &[
        ("steady-walk", None, Some(1.0)),
        ("steady-trot", None, Some(3.0)),
        ("steady-gallop", None, Some(9.0)),
        ("walk-to-trot", Some(("walk", "trot", x)), None),
        ("trot-to-gallop", Some(("trot", "gallop", 3.0 * x)), None),
        ("gallop-to-trot", Some(("gallop", "trot", 9.0 / x)), None),
        ("trot-to-walk", Some(("trot", "walk", 3.0 / x)), None),
    ];
    let cwd = temp("all");
    let mut seen = 0;
    let mut steady_seen = 0;
    for entry in fs::read_dir(scenarios_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        seen += 1;
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let dir = cwd.join(&stem);
        let check = quadgait(&cwd, &["check", path.to_str().unwrap()]);
        assert!(check.status.success(), "{stem}: {}", text(&check.stderr));
        let out = quadgait(
            &cwd,
            &["run", path.to_str().unwrap(), "-o", dir.to_str().unwrap()],
        );
        assert!(out.status.success(), "{stem}: {}", text(&out.stderr));
        let s = summary(&dir);
        assert_eq!(s["falls"], 0, "{stem} fell");
        assert_eq!(
            s["name"],
            stem.as_str(),
            "file name and scenario name differ"
        );
        let Some((_, switch, steady)) = expect.iter().find(|e| e.0 == stem) else {
            assert_eq!(stem, "default-ramp", "a scenario this test does not know");
            continue;
        };
        let switches = s["switches"].as_array().unwrap();
        match switch {
            None => assert!(switches.is_empty(), "{stem}: {switches:?}"),
            Some((from, to, v)) => {
                assert_eq!(switches.len(), 1, "{stem}: {switches:?}");
                assert_eq!(switches[0]["from_name"], *from);
                assert_eq!(switches[0]["to_name"], *to);
                let speed = switches[0]["speed"].as_f64().unwrap();
                // Measured worst 1.5e-4 (core locomotion tests); 3x.
                assert!((speed - v).abs() / v < 5e-4, "{stem}: {speed} vs {v}");
                let events = read_events(&dir);
                let sw: Vec<&EventRow> = events.iter().filter(|e| e.kind == "switch").collect();
                assert_eq!(sw.len(), 1, "{stem}");
                assert_eq!(
                    (sw[0].cells[4].as_str(), sw[0].cells[5].as_str()),
                    (*from, *to)
                );
            }
        }
        let events = read_events(&dir);
        assert_contacts_alternate(&events);
        if let Some(v) = steady {
            let m = s["mean_speed"].as_f64().unwrap();
            // Steady gaits hold the command to 1e-13 (core locomotion tests).
            assert!(
                (m - v).abs() / v < 1e-9,
                "{stem}: mean speed {m}, commanded {v}"
            );
            // One touch-down per leg and period T = T_sw / (1 - beta) over the 10 s run.
            let beta = [("walk", 0.75), ("trot", 0.5), ("gallop", 0.25)]
                .iter()
                .find(|(g, _)| stem.ends_with(g))
                .unwrap()
                .1;
            let strides = 10.0 * (1.0 - beta) / 0.35;
            for leg in ["LF", "RF", "LH", "RH"] {
                let n = events
                    .iter()
                    .filter(|e| e.kind == "touch_down" && e.cells[2] == leg)
                    .count() as f64;
                assert!(
                    (n - strides).abs() <= 1.0,
                    "{stem} {leg}: {n} touch-downs, {strides} strides"
                );
            }
            steady_seen += 1;
        }
    }
    assert_eq!(seen, 8, "scenarios/ should hold the 8 paper scenarios");
    assert_eq!(steady_seen, 3, "the three steady scenarios were checked");
    fs::remove_dir_all(&cwd).unwrap();
}

const GOOD: &str =
    "name = \"good\"\nduration = 1.0\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";

#[test]
fn a_bad_file_in_a_batch_fails_alone_and_is_named() {
    let cwd = temp("batch");
    let inputs = cwd.join("in");
    fs::create_dir_all(&inputs).unwrap();
    for (f, name) in [
        ("a.toml", "first"),
        ("c.toml", "third"),
        ("d.toml", "fourth"),
    ] {
        fs::write(
            inputs.join(f),
            GOOD.replace("\"good\"", &format!("\"{name}\"")),
        )
        .unwrap();
    }
    fs::write(
        inputs.join("b-broken.toml"),
        GOOD.replace("\"good\"", "\"second\"") + "[body]\nmass = -3\n",
    )
    .unwrap();
    fs::write(inputs.join("notes.txt"), "not a scenario").unwrap();
    let out = quadgait(&cwd, &["batch", "in", "-j", "2", "-o", "res"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains("b-broken.toml"),
        "{err}"
    );
    assert!(lines[0].contains("body.mass must be > 0, got -3"), "{err}");
    assert!(lines[1].contains("1 of 4"), "{err}");
    for name in ["first", "third", "fourth"] {
        assert!(
            cwd.join("res").join(name).join("summary.json").is_file(),
            "{name}"
        );
    }
    assert!(!cwd.join("res/second").exists());
    assert_eq!(
        text(&out.stdout)
            .lines()
            .filter(|l| l.starts_with("ok "))
            .count(),
        3
    );

    // Two files with one name would overwrite each other: the second is refused.
    fs::write(inputs.join("e.toml"), GOOD.replace("\"good\"", "\"first\"")).unwrap();
    let out = quadgait(
        &cwd,
        &[
            "batch",
            "in/a.toml",
            "in/e.toml",
            "in/missing.toml",
            "-o",
            "res2",
        ],
    );
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(err.contains("also used by"), "{err}");
    assert!(err.contains("missing.toml"), "{err}");
    assert!(cwd.join("res2/first/summary.json").is_file());
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn shards_partition_the_sorted_list() {
    let cwd = temp("shard");
    let inputs = cwd.join("in");
    fs::create_dir_all(&inputs).unwrap();
    for i in 0..5 {
        fs::write(
            inputs.join(format!("s{i}.toml")),
            GOOD.replace("\"good\"", &format!("\"s{i}\""))
                .replace("1.0\n[speed]", "0.05\n[speed]"),
        )
        .unwrap();
    }
    for k in 0..2 {
        let shard = format!("{k}/2");
        let out = quadgait(
            &cwd,
            &["batch", "in", "--shard", &shard, "-o", "res", "-j", "1"],
        );
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    // Each shard leaves its manifest beside the folders, for `merge`.
    assert_eq!(
        listing(&cwd.join("res")),
        [
            "batch-shard-0-of-2.json",
            "batch-shard-1-of-2.json",
            "s0",
            "s1",
            "s2",
            "s3",
            "s4"
        ]
    );
    let out = quadgait(&cwd, &["batch", "in", "--shard", "0/2", "-o", "r2"]);
    assert_eq!(
        listing(&cwd.join("r2")),
        ["batch-shard-0-of-2.json", "s0", "s2", "s4"]
    );
    assert!(out.status.success());
    let bad = quadgait(&cwd, &["batch", "in", "--shard", "2/2"]);
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(text(&bad.stderr).lines().count(), 1);
    fs::remove_dir_all(&cwd).unwrap();
}

/// One bad input: the file's text (None: no file is written), extra arguments, and the
/// words the one-line message must contain.
struct Bad {
    what: &'static str,
    toml: Option<String>,
    output: Option<&'static str>,
    expect: &'static [&'static str],
}

fn with(extra: &str) -> Option<String> {
    Some(format!("{GOOD}{extra}"))
}

#[test]
fn bad_inputs_give_one_clear_line_and_a_non_zero_exit() {
    let cwd = temp("bad");
    fs::write(cwd.join("plain-file"), "x").unwrap();
    let cases = vec![
        Bad {
            what: "negative mass",
            toml: with("[body]\nmass = -3\n"),
            output: None,
            expect: &["body.mass", "> 0", "-3", ":7:"],
        },
        Bad {
            what: "beta 1.2",
            toml: with("[[gaits]]\nname = \"walk\"\nbeta = 1.2\n"),
            output: None,
            expect: &["gaits[0].beta", "1.2"],
        },
        Bad {
            what: "unknown key",
            toml: with("[body]\nmas = 500\n"),
            output: None,
            expect: &["body.mas", "unknown field", ":7:"],
        },
        Bad {
            what: "unknown top-level key",
            toml: Some(format!("colour = \"red\"\n{GOOD}")),
            output: None,
            expect: &["colour", "unknown field", ":1:"],
        },
        Bad {
            what: "wrong type",
            toml: with("[body]\nmass = \"heavy\"\n"),
            output: None,
            expect: &["body.mass must be a number, got the string \"heavy\""],
        },
        Bad {
            what: "dt = 0",
            toml: Some(GOOD.replace("duration = 1.0", "duration = 1.0\ndt = 0")),
            output: None,
            expect: &["dt must be > 0, got 0"],
        },
        Bad {
            what: "duration NaN",
            toml: Some(GOOD.replace("duration = 1.0", "duration = nan")),
            output: None,
            expect: &["duration", "NaN"],
        },
        Bad {
            what: "empty speed profile",
            toml: Some(GOOD.replace(
                "profile = \"constant\"\nvalue = 1.0",
                "profile = \"points\"\npoints = []",
            )),
            output: None,
            expect: &["speed.points", "empty"],
        },
        Bad {
            what: "time points out of order",
            toml: Some(GOOD.replace(
                "profile = \"constant\"\nvalue = 1.0",
                "profile = \"points\"\npoints = [{ time = 0, speed = 1 }, { time = 2, speed = 2 }, { time = 1, speed = 3 }]",
            )),
            output: None,
            expect: &["speed.points[2].time", "got 1"],
        },
        Bad {
            what: "E_sw ratio 1.1",
            toml: with("[switching]\nratio = 1.1\n"),
            output: None,
            expect: &["switching.ratio", "1.1", "must be > 1.155, got 1.1"],
        },
        Bad {
            what: "negative speed",
            toml: Some(GOOD.replace("value = 1.0", "value = -2")),
            output: None,
            expect: &["speed.value", "-2"],
        },
        Bad {
            what: "unknown profile kind",
            toml: Some(GOOD.replace("\"constant\"", "\"wobbly\"")),
            output: None,
            expect: &["speed.profile", "wobbly"],
        },
        Bad {
            what: "hip offsets of the wrong length",
            toml: with("[body]\nhip_offset = [0.6, 0.6, -0.6]\n"),
            output: None,
            expect: &["body.hip_offset", "length 3"],
        },
        Bad {
            what: "unknown initial gait",
            toml: with("[initial]\ngait = \"canter\"\n"),
            output: None,
            expect: &["initial.gait", "canter"],
        },
        Bad {
            what: "not TOML",
            toml: Some("name = \"x\n".into()),
            output: None,
            expect: &[":1:"],
        },
        Bad {
            what: "missing file",
            toml: None,
            output: None,
            expect: &["cannot read", "no-such-file.toml"],
        },
        Bad {
            what: "output folder that cannot be written",
            toml: Some(GOOD.into()),
            output: Some("plain-file/sub"),
            expect: &["cannot write", "plain-file/sub"],
        },
    ];
    assert_eq!(cases.len(), 17);
    for c in &cases {
        let file = match &c.toml {
            Some(t) => {
                let f = cwd.join(format!("{}.toml", c.what.replace(' ', "-")));
                fs::write(&f, t).unwrap();
                f
            }
            None => cwd.join("no-such-file.toml"),
        };
        let f = file.to_str().unwrap();
        let mut runs = vec![vec!["run", f, "-o", c.output.unwrap_or("out-bad")]];
        if c.output.is_none() {
            runs.push(vec!["check", f]);
            runs.push(vec!["batch", f, "-o", "out-batch"]);
        }
        for args in runs {
            let out = quadgait(&cwd, &args);
            let err = text(&out.stderr);
            assert!(!out.status.success(), "{}: {args:?} succeeded", c.what);
            assert_eq!(out.status.code(), Some(1), "{}: {err}", c.what);
            assert!(
                !err.contains("panicked") && !err.contains("backtrace"),
                "{err}"
            );
            let lines: Vec<&str> = err.lines().collect();
            let first = lines.first().copied().unwrap_or("");
            if args[0] != "batch" {
                assert_eq!(lines.len(), 1, "{}: not one line: {err}", c.what);
            }
            assert!(first.starts_with("error: "), "{}: {err}", c.what);
            for word in c.expect {
                assert!(
                    first.contains(word),
                    "{}: {word:?} not in {first:?}",
                    c.what
                );
            }
        }
    }
    assert!(
        !cwd.join("out-bad").exists(),
        "a bad scenario still wrote output"
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn usage_errors_are_one_line_and_help_works() {
    let cwd = temp("usage");
    let out = quadgait(&cwd, &["run", "--no-such-flag"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        text(&out.stderr).lines().count(),
        1,
        "{}",
        text(&out.stderr)
    );
    let out = quadgait(&cwd, &["batch", "x", "-j", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(text(&out.stderr).lines().count(), 1);
    for sub in ["run", "batch", "check", "figures"] {
        let out = quadgait(&cwd, &[sub, "--help"]);
        assert!(out.status.success(), "{sub} --help");
        assert!(text(&out.stdout).contains("Usage: quadgait"), "{sub}");
    }
    assert!(text(&quadgait(&cwd, &["figures", "--help"]).stdout).contains("--output"));
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_closed_stdout_is_not_an_error() {
    let cwd = temp("pipe");
    let mut child = Command::new(BIN)
        .args(["run", "-o", "o"])
        .current_dir(&cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the table is printed.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn outputs_are_replaced_atomically() {
    let cwd = temp("atomic");
    // Long enough that a kill often lands inside a write: 60 s recorded at every step.
    let big = "name = \"big\"\nduration = 60.0\n[output]\nevery = 1\n[speed]\nprofile = \"constant\"\nvalue = 3.0\n[initial]\ngait = \"trot\"\n";
    fs::write(cwd.join("big.toml"), big).unwrap();
    let ok = quadgait(&cwd, &["run", "big.toml", "-o", "o"]);
    assert!(ok.status.success(), "{}", text(&ok.stderr));
    let dir = cwd.join("o");
    assert_complete_trace(&dir.join("trace.csv"), 60.0, 60_001);
    assert_no_temp_files(&dir);
    let first = fs::read(dir.join("trace.csv")).unwrap();

    // Interrupt reruns at several moments: whatever is under a final name stays complete
    // (the old file or the new one, never half of one).
    for delay_ms in [20u64, 60, 120, 250] {
        let mut child = Command::new(BIN)
            .args(["run", "big.toml", "-o", "o"])
            .current_dir(&cwd)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        assert_complete_trace(&dir.join("trace.csv"), 60.0, 60_001);
        serde_json::from_str::<serde_json::Value>(
            &fs::read_to_string(dir.join("summary.json")).unwrap(),
        )
        .expect("summary.json is complete JSON");
        // Same inputs, same bits.
        assert!(fs::read(dir.join("trace.csv")).unwrap() == first);
    }
    // A run to the end replaces everything and removes what killed runs left behind.
    let ok = quadgait(&cwd, &["run", "big.toml", "-o", "o"]);
    assert!(ok.status.success());
    assert_eq!(
        listing(&dir),
        ["events.csv", "scenario.toml", "summary.json", "trace.csv"]
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_short_run_off_the_row_grid_keeps_every_row_and_the_last_step() {
    // 37 steps recorded every 10: the start, rows after steps 10, 20, 30 and the last, 37;
    // and one step, the start and one row. Short traces take the single-threaded
    // formatting path.
    let cwd = temp("short");
    for (duration, rows) in [("0.037", 5), ("0.001", 2), ("0.03", 4)] {
        fs::write(
            cwd.join("s.toml"),
            GOOD.replace("duration = 1.0", &format!("duration = {duration}")),
        )
        .unwrap();
        let out = quadgait(&cwd, &["run", "s.toml", "-o", "o"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let end: f64 = duration.parse().unwrap();
        assert_complete_trace(&cwd.join("o/trace.csv"), end, rows);
        assert_eq!(
            summary(&cwd.join("o"))["steps"],
            (end * 1000.0).round() as u64
        );
    }
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn figures_writes_each_of_the_papers_figures_as_a_complete_svg() {
    // docs/MODEL.md section 13: Figs. 3, 4, 5, 6, 8, 9 and the four speed steps 10-13, plus one
    // footfall diagram per steady gait (3) and per speed step (4): 17 files.
    let cwd = temp("figures");
    let out = quadgait(&cwd, &["figures", "-o", "figs"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let names = listing(&cwd.join("figs"));
    assert_eq!(names.len(), 17, "{names:?}");
    for fig in [
        "fig03", "fig04", "fig05", "fig06", "fig08", "fig09", "fig10", "fig11", "fig12", "fig13",
    ] {
        assert_eq!(
            names.iter().filter(|n| n.starts_with(fig)).count(),
            1,
            "{fig}: {names:?}"
        );
    }
    for gait in ["walk", "trot", "gallop"] {
        assert!(names.contains(&format!("footfall_{gait}.svg")), "{names:?}");
    }
    assert_eq!(
        names.iter().filter(|n| n.starts_with("footfall_")).count(),
        7
    );
    for n in &names {
        let svg = fs::read_to_string(cwd.join("figs").join(n)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{n}"
        );
        assert!(
            svg.contains("<path") || svg.contains("<polyline"),
            "{n} draws nothing"
        );
    }
    assert!(
        text(&out.stdout).contains("17 figures in figs"),
        "{}",
        text(&out.stdout)
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn figures_validation_writes_the_three_validation_figures_by_default_in_out_validation() {
    let cwd = temp("validation");
    let out = quadgait(&cwd, &["figures", "--validation"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let names = listing(&cwd.join("out/validation"));
    assert_eq!(
        names,
        [
            "validation_energy.svg",
            "validation_froude.svg",
            "validation_timing.svg"
        ]
    );
    let froude = fs::read_to_string(cwd.join("out/validation/validation_froude.svg")).unwrap();
    assert!(froude.contains("walk → trot: 0.295"));
    assert!(text(&out.stdout).contains("3 figures in out/validation"));
    assert!(!cwd.join("out/figures").exists());
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn missing_arguments_are_named_with_the_subcommands_help() {
    let cwd = temp("missing");
    for (sub, named) in [
        ("batch", "<FILES...|DIR>"),
        ("check", "<SCENARIO>"),
        ("sweep", "<SWEEP>"),
        ("merge", "--output <DIR>"),
    ] {
        let out = quadgait(&cwd, &[sub]);
        assert_eq!(out.status.code(), Some(2), "{sub}");
        let err = text(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("missing required argument") && err.contains(named),
            "{err}"
        );
        assert!(
            err.contains(&format!("(see `quadgait {sub} --help`)")),
            "{err}"
        );
    }
    let err = text(&quadgait(&cwd, &["run", "--bogus"]).stderr);
    assert!(
        err.contains("'--bogus'") && err.contains("quadgait run --help"),
        "{err}"
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_run_that_stops_early_exits_3_unless_falls_are_allowed_and_batch_counts_them_apart() {
    let cwd = temp("fell");
    // A friction coefficient below what the walk needs: a slip on the first steps.
    let slip = "name = \"slips\"\nduration = 2.0\n[body]\nfriction = 0.01\n[initial]\ngait = \"walk\"\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";
    let fine = "name = \"fine\"\nduration = 0.5\n[initial]\ngait = \"walk\"\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n";
    fs::create_dir_all(cwd.join("in")).unwrap();
    fs::write(cwd.join("in/slips.toml"), slip).unwrap();
    fs::write(cwd.join("in/fine.toml"), fine).unwrap();
    let out = quadgait(&cwd, &["run", "in/slips.toml", "-o", "r"]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("the run stopped at t = "));
    assert!(
        cwd.join("r/summary.json").exists(),
        "the files are written anyway"
    );
    let out = quadgait(&cwd, &["run", "in/slips.toml", "-o", "r", "--allow-fall"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(quadgait(&cwd, &["run", "in/fine.toml", "-o", "f"])
        .status
        .success());

    let out = quadgait(&cwd, &["batch", "in", "-o", "b", "-j", "1"]);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("1 ok, 1 stopped early (fall, slip or divergence), 0 failed"),
        "{stdout}"
    );
    assert!(
        stdout.lines().any(|l| l.starts_with("fell  in/slips.toml")),
        "{stdout}"
    );
    let out = quadgait(&cwd, &["batch", "in", "-o", "b", "--allow-fall"]);
    assert!(out.status.success());
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn check_validates_sweeps_too_and_json_in_a_toml_file_gets_a_hint() {
    let cwd = temp("check-more");
    let out = quadgait(&repo(), &["check", "sweeps/animals.toml"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).starts_with("ok: sweeps/animals.toml: sweep \"animals\", 4 grid points")
    );
    fs::write(
        cwd.join("bad-sweep.toml"),
        "name = \"x\"\n[grid]\n\"body.mass\" = [-1.0]\n[cost_table]\n",
    )
    .unwrap();
    let out = quadgait(&cwd, &["check", "bad-sweep.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("body.mass must be > 0, got -1"),
        "{}",
        text(&out.stderr)
    );
    fs::write(cwd.join("j.toml"), "{\"name\": \"x\", \"duration\": 1.0}\n").unwrap();
    let out = quadgait(&cwd, &["check", "j.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("looks like JSON: name it .json"),
        "{}",
        text(&out.stderr)
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn shipped_scenarios_and_sweeps_can_be_named() {
    let cwd = temp("named");
    let by_name = quadgait(&cwd, &["run", "walk-to-trot", "-o", "a"]);
    assert!(by_name.status.success(), "{}", text(&by_name.stderr));
    let file = scenarios_dir().join("walk-to-trot.toml");
    let by_path = quadgait(&cwd, &["run", file.to_str().unwrap(), "-o", "b"]);
    assert!(by_path.status.success());
    for f in ["summary.json", "trace.csv", "events.csv", "scenario.toml"] {
        assert!(
            fs::read(cwd.join("a").join(f)).unwrap() == fs::read(cwd.join("b").join(f)).unwrap(),
            "{f}"
        );
    }
    let bad = quadgait(&cwd, &["run", "walk-to-tro"]);
    assert_eq!(bad.status.code(), Some(1));
    let err = text(&bad.stderr);
    assert!(
        err.contains(
            "walk-to-tro: no such file, nor a shipped scenario (default-ramp, steady-walk"
        ),
        "{err}"
    );
    let bad = quadgait(&cwd, &["sweep", "default-mapp"]);
    assert!(
        text(&bad.stderr).contains("nor an example sweep (animals, default-map, ratio-and-mass)"),
        "{}",
        text(&bad.stderr)
    );
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_run_on_real_feet_prints_and_records_what_its_feet_could_not_deliver() {
    // The trot stepped from 3 to 4.5 m/s on 0.15 m feet with mu 0.8 under the contact-aware
    // law: the feet reach their ends (tests/test_contact_qp.py) and the wrench falls short.
    let cwd = temp("real-feet");
    let scenario = "name = \"feet\"\nduration = 4.0\n[initial]\ngait = \"trot\"\n\
        [speed]\nprofile = \"steps\"\ninitial = 3.0\nsteps = [{ time = 1.0, speed = 4.5 }]\n\
        [control]\ndistribution = \"contact_qp\"\n[body]\nfriction = 0.8\nfoot_length = 0.15\n\
        [output]\nevery = 1\n";
    fs::write(cwd.join("s.toml"), scenario).unwrap();
    let out = quadgait(&cwd, &["run", "s.toml", "-o", "o"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let peak = summary(&cwd.join("o"))["peak_shortfall"].as_f64().unwrap();
    assert!(peak > 0.05, "{peak}");
    // The printed line is the summary's value, to 3 digits.
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("wrench shortfall"))
        .unwrap_or_else(|| panic!("no shortfall line:\n{stdout}"));
    let printed: f64 = line.split_whitespace().nth(2).unwrap().parse().unwrap();
    assert!((printed - peak).abs() <= 0.005 * peak, "{line} vs {peak}");
    // The trace has the columns, and the largest shortfall over body weight is the peak.
    let trace = fs::read_to_string(cwd.join("o/trace.csv")).unwrap();
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (sx, sy, sm) = (at("shortfall_x"), at("shortfall_y"), at("shortfall_psi"));
    let bits: Vec<usize> = ["LF", "RF", "LH", "RH"]
        .iter()
        .map(|l| at(&format!("constraints_{l}")))
        .collect();
    let (mut largest, mut heel_or_toe) = (0.0_f64, 0);
    for row in lines.skip(1) {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let norm = (v[sx].powi(2) + v[sy].powi(2) + (v[sm] / 0.6).powi(2)).sqrt();
        largest = largest.max(norm / (500.0 * 9.81));
        heel_or_toe += bits
            .iter()
            .filter(|&&b| (v[b] as u32) & (8 | 16) != 0)
            .count();
    }
    assert!(
        (largest - peak).abs() <= 1e-12 * peak,
        "{largest} vs {peak}"
    );
    assert!(heel_or_toe > 100, "{heel_or_toe}");
    fs::remove_dir_all(&cwd).unwrap();
}
