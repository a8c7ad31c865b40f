//! `quadgait animate` and `quadgait run --animate` end to end: the page written beside the
//! run, whole or not at all; bad run folders refused in one line naming the path and the
//! field; a run that fell animated up to its fall; a trace of 10^6 rows within 2 MB.
//! The browser checks of the page itself are tests/test_animate.py (headless Chromium).

mod common;
use common::{listing, quadgait, temp, text};

use std::fs;
use std::path::Path;
use std::process::Output;

/// The size bound of the issue for a page (the 74 s default ramp, a 10^6-row trace).
const MAX_BYTES: u64 = 2_000_000;

/// The page's JSON data island.
fn page_data(html: &str) -> serde_json::Value {
    let start = html.find("id=\"qg-data\">").unwrap() + "id=\"qg-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// Runs `toml` (a scenario text) into `cwd/dir`; returns the exit code.
fn run_scenario(cwd: &Path, name: &str, toml: &str, dir: &str) -> Option<i32> {
    fs::write(cwd.join(format!("{name}.toml")), toml).unwrap();
    let out = quadgait(cwd, &["run", &format!("{name}.toml"), "-o", dir]);
    out.status.code()
}

/// A failed command: exit 1, one line on stderr, containing each of `needles`.
fn assert_refused(out: &Output, needles: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

#[test]
fn the_page_goes_beside_the_run_folder_whole_from_run_animate_and_from_animate() {
    let cwd = temp("ramp");
    let out = quadgait(&cwd, &["run", "--animate"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("animation: out/default-ramp.html ("),
        "{stdout}"
    );
    // The run folder holds only the run (so that the next run may replace it); the page
    // is beside it, and no temporary file is left.
    assert_eq!(
        listing(&cwd.join("out")),
        ["default-ramp", "default-ramp.html"]
    );
    assert_eq!(
        listing(&cwd.join("out/default-ramp")),
        ["events.csv", "scenario.toml", "summary.json", "trace.csv"]
    );
    let page = fs::read_to_string(cwd.join("out/default-ramp.html")).unwrap();
    assert!((page.len() as u64) < MAX_BYTES, "{} bytes", page.len());
    assert!(page.trim_end().ends_with("</html>"));
    // The same page from `animate`, into a folder it creates.
    let out = quadgait(
        &cwd,
        &["animate", "out/default-ramp", "-o", "pages/ramp.html"],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        fs::read_to_string(cwd.join("pages/ramp.html")).unwrap(),
        page
    );
    assert_eq!(listing(&cwd.join("pages")), ["ramp.html"]);
    // And the run can be run again into its folder: the page is not in the way.
    let out = quadgait(&cwd, &["run"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_folder_that_is_not_a_whole_run_is_refused_naming_the_path_and_the_field() {
    let cwd = temp("bad");
    assert_eq!(
        run_scenario(
            &cwd,
            "short",
            "name = \"short\"\nduration = 2.0\n[initial]\ngait = \"walk\"\n[speed]\nprofile = \"constant\"\nvalue = 1.0\n",
            "good"
        ),
        Some(0)
    );
    let copy = |name: &str| {
        let d = cwd.join(name);
        fs::create_dir_all(&d).unwrap();
        for f in listing(&cwd.join("good")) {
            fs::copy(cwd.join("good").join(&f), d.join(&f)).unwrap();
        }
        d
    };
    // A page already there stays as it was when a later animate fails.
    fs::write(cwd.join("old.html"), "the previous page").unwrap();
    let animate = |dir: &str| quadgait(&cwd, &["animate", dir, "-o", "old.html"]);
    let unchanged = || {
        assert_eq!(
            fs::read_to_string(cwd.join("old.html")).unwrap(),
            "the previous page"
        );
    };

    fs::create_dir_all(cwd.join("empty")).unwrap();
    assert_refused(
        &animate("empty"),
        &["empty: not a run folder: no summary.json"],
    );
    assert_refused(&animate("missing"), &["missing: no such folder"]);
    assert_refused(&animate("short.toml"), &["short.toml: not a folder"]);
    let d = copy("no-trace");
    fs::remove_file(d.join("trace.csv")).unwrap();
    assert_refused(
        &animate("no-trace"),
        &["no-trace: not a run folder: no trace.csv"],
    );

    // The last line cut in the middle of a row.
    let d = copy("cut");
    let trace = fs::read_to_string(d.join("trace.csv")).unwrap();
    let lines = trace.lines().count();
    fs::write(d.join("trace.csv"), &trace[..trace.len() - 25]).unwrap();
    assert_refused(
        &animate("cut"),
        &[
            &format!("cut/trace.csv:{lines}: the file ends inside a row"),
            "cut short",
        ],
    );
    // Whole rows lost at the end: the summary's duration says so.
    let d = copy("rows-lost");
    let kept: Vec<&str> = trace.lines().take(lines - 3).collect();
    fs::write(d.join("trace.csv"), kept.join("\n") + "\n").unwrap();
    assert_refused(
        &animate("rows-lost"),
        &[
            "rows-lost/trace.csv: the last row is at t = ",
            "ends at t = 2 s",
        ],
    );
    // A damaged header, a damaged row, a summary without a field the drawing needs.
    let d = copy("header");
    fs::write(
        d.join("trace.csv"),
        trace.replacen("contact_LF", "contact_XX", 1),
    )
    .unwrap();
    assert_refused(
        &animate("header"),
        &["header/trace.csv:1: no column `contact_LF`"],
    );
    let d = copy("row");
    let bad: String = trace
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 5 {
                let mut cells: Vec<&str> = l.split(',').collect();
                cells[1] = "oops";
                cells.join(",")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    fs::write(d.join("trace.csv"), bad).unwrap();
    assert_refused(
        &animate("row"),
        &["row/trace.csv:6: column `x`: `oops` is not a number"],
    );
    let d = copy("summary");
    let s = fs::read_to_string(d.join("summary.json")).unwrap();
    fs::write(
        d.join("summary.json"),
        s.replacen("\"hip_offset\"", "\"hip_offsets\"", 1),
    )
    .unwrap();
    assert_refused(
        &animate("summary"),
        &["summary/summary.json: field `scenario.body.hip_offset`"],
    );
    let d = copy("no-trace-rows");
    let header = trace.lines().next().unwrap().to_string() + "\n";
    fs::write(d.join("trace.csv"), header).unwrap();
    assert_refused(&animate("no-trace-rows"), &["no rows after the header"]);
    let out = quadgait(&cwd, &["animate", "good", "--fps", "0", "-o", "old.html"]);
    assert_refused(&out, &["--fps: must be a number > 0"]);
    unchanged();
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_run_that_fell_is_animated_up_to_its_fall_and_the_page_says_so() {
    let cwd = temp("fell");
    // Ten times too little vertical stiffness and damping: the bound sinks (the core's
    // falls.rs), here within a second.
    let falls = "name = \"falls\"\nduration = 20.0\n[control]\nk_y = 500.0\nb_y = 70.0\n[switching]\nenabled = false\n[initial]\ngait = \"gallop\"\n[speed]\nprofile = \"constant\"\nvalue = 9.0\n";
    fs::write(cwd.join("falls.toml"), falls).unwrap();
    let out = quadgait(&cwd, &["run", "falls.toml", "-o", "r", "--animate"]);
    assert_eq!(out.status.code(), Some(3), "a fall exits 3, with its page");
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(cwd.join("r/summary.json")).unwrap()).unwrap();
    let halt = summary["halted"]["time"].as_f64().unwrap();
    assert!(halt < 20.0 && summary["halted"]["fall"] == true);
    let out = quadgait(&cwd, &["animate", "r", "-o", "page.html"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains(&format!("the run stopped early at t = {halt} s (fall")),
        "{}",
        text(&out.stdout)
    );
    let page = fs::read_to_string(cwd.join("page.html")).unwrap();
    assert_eq!(page, fs::read_to_string(cwd.join("r.html")).unwrap());
    let data = page_data(&page);
    assert_eq!(data["halted"]["time"].as_f64(), Some(halt));
    assert!(data["halted"]["reason"]
        .as_str()
        .unwrap()
        .starts_with("fall"));
    let t = data["frames"]["t"].as_array().unwrap();
    assert_eq!(
        t.last().and_then(|v| v.as_f64()),
        Some((halt * 1000.0).round()),
        "the last frame is the fall"
    );
    // The words the page shows (its script writes them from the data).
    assert!(page.contains("This run stopped early at t = "));
    fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn a_trace_of_a_million_rows_is_thinned_to_a_page_within_2_mb() {
    let cwd = temp("million");
    let long = "name = \"long\"\nduration = 1000.0\n[initial]\ngait = \"trot\"\n[speed]\nprofile = \"constant\"\nvalue = 3.0\n[output]\nevery = 1\n";
    assert_eq!(run_scenario(&cwd, "long", long, "long"), Some(0));
    let out = quadgait(&cwd, &["animate", "long"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("of 1000001 trace rows"), "{stdout}");
    let bytes = fs::metadata(cwd.join("long.html")).unwrap().len();
    assert!(bytes < MAX_BYTES, "{bytes} bytes");
    let data = page_data(&fs::read_to_string(cwd.join("long.html")).unwrap());
    let t = data["frames"]["t"].as_array().unwrap();
    assert!(t.len() > 1000 && t.len() <= 8000, "{} frames", t.len());
    assert_eq!(t.first().and_then(|v| v.as_i64()), Some(0));
    assert_eq!(
        t.last().and_then(|v| v.as_i64()),
        Some(1_000_000),
        "the end, in ms"
    );
    // Every stance phase of the 1000 s is in the footfall data (a trot: one per leg per
    // period of 0.7 s), though only the frames were thinned.
    let stance = data["stance"].as_array().unwrap();
    for leg in stance {
        let n = leg.as_array().unwrap().len() / 2;
        assert!((1000.0 / 0.7 - n as f64).abs() < 3.0, "{n} stance phases");
    }
    fs::remove_dir_all(&cwd).unwrap();
}
