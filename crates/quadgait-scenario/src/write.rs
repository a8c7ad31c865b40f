//! Output files, written atomically: each goes to a temporary file in the same folder,
//! is flushed to disk, then renamed over the final name, so an interrupted run never
//! leaves a half file under the final name.

use crate::error::ScenarioError;
use crate::record::EventRecord;
use crate::run::{RunOutput, Summary};
use quadgait_core::{Event, HaltReason};
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Names of the files [`RunOutput::write_to`] can write.
pub const TRACE_FILE: &str = "trace.csv";
/// The event log.
pub const EVENTS_FILE: &str = "events.csv";
/// The summary.
pub const SUMMARY_FILE: &str = "summary.json";
/// The scenario, to repeat the run.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// Header of `events.csv`.
pub const EVENT_COLUMNS: &str = "time,event,leg,foot_x,from,to,speed,energy,amplitude,reason";

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `path` atomically: `fill` writes into a buffered temporary file next to it
/// (`.NAME.tmp-PID-N`), which is synced and renamed over `path`. On any error the
/// temporary file is removed and `path` is left as it was.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), ScenarioError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()));
    let err = |source| ScenarioError::Write {
        path: path.to_path_buf(),
        source,
    };
    let result = (|| {
        let file = File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// Removes temporary files that a killed earlier run left in `dir` (`.NAME.tmp-PID-N`
/// whose process no longer exists). Only where `/proc` tells which processes live (Linux);
/// elsewhere they stay, harmless, under names no reader looks at.
/// Every command that writes into a folder calls it first.
pub fn remove_stale_temp_files(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        let Some(rest) = name.strip_prefix('.') else {
            continue;
        };
        let Some((_, tail)) = rest.split_once(".tmp-") else {
            continue;
        };
        let Some(pid) = tail.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Whether process `pid` still runs (Linux `/proc`; where there is no `/proc`, every
/// process counts as running, so nothing is ever removed as stale).
pub(crate) fn process_alive(pid: u32) -> bool {
    let proc_dir = Path::new("/proc");
    !proc_dir.join("self").exists() || proc_dir.join(pid.to_string()).exists()
}

/// Creates `dir` and its parents; the error names the folder.
pub fn create_dir(dir: &Path) -> Result<(), ScenarioError> {
    fs::create_dir_all(dir).map_err(|source| ScenarioError::Write {
        path: dir.to_path_buf(),
        source,
    })
}

impl RunOutput {
    /// Writes the files the scenario's `[output]` asks for into `dir` (created if needed):
    /// `trace.csv`, `events.csv`, `summary.json`, `scenario.toml`, each atomically.
    pub fn write_to(&self, dir: &Path) -> Result<(), ScenarioError> {
        self.write_files(dir).map(|_| ())
    }

    /// As [`RunOutput::write_to`], returning the paths written. The folder is replaced
    /// whole ([`crate::folder::RunFolder`]): a reader finds this run's files, the previous
    /// run's, or none, never a mix.
    pub fn write_files(&self, dir: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
        let folder = crate::folder::RunFolder::begin(dir)?;
        self.write_into(folder)
    }

    /// Writes the files into a folder prepared before the run ([`crate::folder::RunFolder::begin`],
    /// which fails at once on an unwritable or locked target) and puts it in place.
    /// Returns the paths of the files in their final folder.
    pub fn write_into(
        &self,
        folder: crate::folder::RunFolder,
    ) -> Result<Vec<PathBuf>, ScenarioError> {
        let files = self.write_plain(folder.staging())?;
        let target = folder.commit()?;
        Ok(files
            .iter()
            .filter_map(|p| p.file_name().map(|n| target.join(n)))
            .collect())
    }

    /// Writes the files into `dir` as they are (each file atomically).
    fn write_plain(&self, dir: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
        create_dir(dir)?;
        remove_stale_temp_files(dir);
        let out = &self.summary.scenario.output;
        let mut written = Vec::new();
        if out.trace {
            let p = dir.join(TRACE_FILE);
            write_atomic(&p, |w| self.trace.write_csv(w))?;
            written.push(p);
        }
        if out.events {
            let p = dir.join(EVENTS_FILE);
            write_atomic(&p, |w| self.write_events_csv(w))?;
            written.push(p);
        }
        written.extend(write_summary_files(dir, &self.summary)?);
        Ok(written)
    }

    /// Writes the event log as CSV (header [`EVENT_COLUMNS`]): `event` is `touch_down`,
    /// `lift_off`, `switch` or `halt`; `leg` a leg name; `from`/`to` gait names; `speed`
    /// m/s, `energy` J/m and `amplitude` rad of a switch; `reason` a halt's code. Cells that
    /// do not apply are empty.
    pub fn write_events_csv(&self, w: &mut impl Write) -> io::Result<()> {
        writeln!(w, "{EVENT_COLUMNS}")?;
        write_event_rows(w, &self.summary.scenario.gaits, &self.events)
    }
}

/// Writes `summary.json` and `scenario.toml` into `dir` (each atomically) when the
/// scenario's `[output]` asks for them; returns their paths.
pub fn write_summary_files(dir: &Path, summary: &Summary) -> Result<Vec<PathBuf>, ScenarioError> {
    let out = &summary.scenario.output;
    let mut written = Vec::new();
    if out.summary {
        let p = dir.join(SUMMARY_FILE);
        write_atomic(&p, |w| {
            serde_json::to_writer_pretty(&mut *w, summary)?;
            w.write_all(b"\n")
        })?;
        written.push(p);
    }
    if out.scenario {
        let p = dir.join(SCENARIO_FILE);
        let text = format!(
            "# The scenario of this run, as read; `quadgait run {SCENARIO_FILE}` repeats it.\n{}",
            summary.scenario.to_toml_string()
        );
        write_atomic(&p, |w| w.write_all(text.as_bytes()))?;
        written.push(p);
    }
    Ok(written)
}

/// Writes `events` as lines of `events.csv` without the header ([`RunOutput::write_events_csv`]
/// has the columns), gait names from `gaits`: a log written block by block has the bytes
/// of one written at once.
pub fn write_event_rows(
    w: &mut impl Write,
    gaits: &quadgait_core::GaitLadder,
    events: &[EventRecord],
) -> io::Result<()> {
    let gaits = gaits.gaits();
    let gname = |i: quadgait_core::GaitIndex| gaits.get(i.index()).map_or("?", |g| g.name.as_str());
    let leg = quadgait_core::leg_name;
    for EventRecord { time, event, .. } in events {
        match event {
            Event::TouchDown { leg: l, foot_x } => {
                writeln!(w, "{time},touch_down,{},{foot_x},,,,,,", leg(*l))?
            }
            Event::LiftOff { leg: l } => writeln!(w, "{time},lift_off,{},,,,,,,", leg(*l))?,
            Event::Switch(s) => writeln!(
                w,
                "{time},switch,,,{},{},{},{},{},",
                gname(s.from),
                gname(s.to),
                s.speed,
                s.energy,
                s.amplitude
            )?,
            Event::Halt(h) => {
                let (l, code) = match h {
                    HaltReason::TrunkOnGround => ("", "trunk_on_ground"),
                    HaltReason::HipOnGround(i) => (leg(*i), "hip_on_ground"),
                    HaltReason::LegHorizontal(i) => (leg(*i), "leg_horizontal"),
                    HaltReason::NonFinite => ("", "non_finite"),
                    HaltReason::Slip { leg: i, .. } => (leg(*i), "slip"),
                    _ => ("", "other"),
                };
                writeln!(w, "{time},halt,{l},,,,,,,{code}")?
            }
            _ => writeln!(w, "{time},other,,,,,,,,")?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "quadgait-scenario-{tag}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_no_temp() {
        let d = temp_dir("atomic");
        let p = d.join("x.csv");
        write_atomic(&p, |w| w.write_all(b"old\n")).unwrap();
        let e = write_atomic(&p, |w| {
            w.write_all(b"half a fi")?;
            Err(io::Error::other("interrupted"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("x.csv"), "{e}");
        assert_eq!(fs::read_to_string(&p).unwrap(), "old\n");
        assert_eq!(listing(&d), vec!["x.csv".to_string()]);
        write_atomic(&p, |w| w.write_all(b"new\n")).unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "new\n");
        assert_eq!(listing(&d), vec!["x.csv".to_string()]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_unwritable_folder_is_named() {
        let d = temp_dir("unwritable");
        let file = d.join("plain-file");
        fs::write(&file, b"x").unwrap();
        let e = create_dir(&file.join("sub")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("cannot write ") && msg.contains("plain-file"),
            "{msg}"
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_temp_files_of_dead_writers_only_are_removed() {
        // (A run folder is replaced whole; this is the cleanup of folders written file by
        // file, as a sweep's.)
        // A finished child's PID is free (until reused, which a test this short will not
        // see); our own PID is alive.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        // Another process, alive while we write.
        let mut other = std::process::Command::new("sleep")
            .arg("30")
            .spawn()
            .unwrap();
        let d = temp_dir("stale");
        let stale = format!(".trace.csv.tmp-{dead}-0");
        let live = format!(".trace.csv.tmp-{}-7", std::process::id());
        let other_live = format!(".events.csv.tmp-{}-0", other.id());
        fs::write(d.join(&stale), b"half").unwrap();
        fs::write(d.join(&live), b"being written").unwrap();
        fs::write(d.join(&other_live), b"another run's").unwrap();
        fs::write(d.join(".hidden-notes"), b"not ours").unwrap();
        remove_stale_temp_files(&d);
        let names = listing(&d);
        assert!(!names.contains(&stale), "{names:?}");
        assert!(
            names.contains(&live) && names.contains(&".hidden-notes".to_string()),
            "{names:?}"
        );
        let _ = other.kill();
        let _ = other.wait();
        assert!(
            names.contains(&other_live),
            "another live run's file was removed: {names:?}"
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn events_csv_writes_each_kind_of_event_in_its_columns() {
        use quadgait_core::{Event, GaitSwitch, HaltReason};
        let s = crate::Scenario::new("t", 0.01, crate::SpeedProfile::Constant { value: 1.0 });
        let mut out = crate::run(&s).unwrap();
        let rec = |time: f64, event: Event| crate::EventRecord {
            time,
            step: 0,
            speed_command: 1.0,
            event,
        };
        out.events = vec![
            rec(
                0.5,
                Event::TouchDown {
                    leg: 1,
                    foot_x: 0.25,
                },
            ),
            rec(0.75, Event::LiftOff { leg: 2 }),
            rec(
                1.0,
                Event::Switch(GaitSwitch {
                    from: quadgait_core::GaitIndex::new(0).unwrap(),
                    to: quadgait_core::GaitIndex::new(1).unwrap(),
                    speed: 1.5,
                    energy: 1200.5,
                    amplitude: 0.125,
                }),
            ),
            rec(2.0, Event::Halt(HaltReason::TrunkOnGround)),
            rec(2.0, Event::Halt(HaltReason::HipOnGround(3))),
            rec(2.0, Event::Halt(HaltReason::LegHorizontal(0))),
            rec(2.0, Event::Halt(HaltReason::NonFinite)),
            rec(
                2.0,
                Event::Halt(HaltReason::Slip {
                    leg: 1,
                    ratio: 0.75,
                }),
            ),
        ];
        let mut csv = Vec::new();
        out.write_events_csv(&mut csv).unwrap();
        let want = "time,event,leg,foot_x,from,to,speed,energy,amplitude,reason\n\
                    0.5,touch_down,RF,0.25,,,,,,\n\
                    0.75,lift_off,LH,,,,,,,\n\
                    1,switch,,,walk,trot,1.5,1200.5,0.125,\n\
                    2,halt,,,,,,,,trunk_on_ground\n\
                    2,halt,RH,,,,,,,hip_on_ground\n\
                    2,halt,LF,,,,,,,leg_horizontal\n\
                    2,halt,,,,,,,,non_finite\n\
                    2,halt,RF,,,,,,,slip\n";
        assert_eq!(String::from_utf8(csv).unwrap(), want);
    }

    #[test]
    fn write_to_writes_the_files_the_output_section_asks_for() {
        let mut s = crate::Scenario::new("t", 0.01, crate::SpeedProfile::Constant { value: 1.0 });
        let d = temp_dir("files");
        crate::run(&s).unwrap().write_to(&d.join("all")).unwrap();
        assert_eq!(
            listing(&d.join("all")),
            ["events.csv", "scenario.toml", "summary.json", "trace.csv"]
        );
        s.output.trace = false;
        s.output.scenario = false;
        crate::run(&s).unwrap().write_to(&d.join("some")).unwrap();
        assert_eq!(listing(&d.join("some")), ["events.csv", "summary.json"]);
        let text = fs::read_to_string(d.join("all/scenario.toml")).unwrap();
        assert!(text.starts_with("# The scenario of this run"), "{text}");
        assert_eq!(crate::Scenario::from_toml_str(&text).unwrap().name, "t");
        fs::remove_dir_all(&d).unwrap();
    }
}
