//! A run written to its folder as it goes: the trace and the event log reach the disk in
//! blocks while the run continues (the trace is formatted on a second thread while the next
//! block is simulated), so memory stays bounded whatever the duration and no row cap
//! applies. The bytes are those [`crate::RunOutput::write_to`] writes for the same
//! scenario. The run can be stopped between blocks (an interrupt): the staging folder is
//! then removed and the target left as it was.

use crate::error::ScenarioError;
use crate::folder::RunFolder;
use crate::plan::Plan;
use crate::record::{EventRecord, Recorder, Trace};
use crate::run::Summary;
use crate::write::{write_event_rows, write_summary_files, EVENTS_FILE, EVENT_COLUMNS, TRACE_FILE};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::thread::JoinHandle;

/// Trace rows per block handed to the writer thread (about 2 MiB of values, 5 MiB of text).
pub const BLOCK_ROWS: usize = 4096;
/// Most steps simulated between two looks at the stop flag and the progress (about 10 ms
/// of wall time).
pub const BLOCK_STEPS: u64 = 1 << 15;
/// Blocks queued for the writer before the run waits for it: with the block being filled
/// and the one being written, at most four blocks are in memory.
const QUEUED_BLOCKS: usize = 2;

/// What a caller watches and steers while a run streams (`Watch::default()`: nothing).
#[derive(Default)]
pub struct Watch<'a> {
    /// Asked between blocks; `true` stops the run with [`ScenarioError::Interrupted`].
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// Called between blocks with the steps taken and the steps planned.
    pub progress: Option<&'a mut dyn FnMut(u64, u64)>,
}

/// A run written by [`run_to_folder`].
#[derive(Clone, Debug)]
pub struct Written {
    /// Its scalar results and scenario (as in `summary.json`).
    pub summary: Summary,
    /// The files, in their final folder.
    pub files: Vec<PathBuf>,
}

/// Runs `plan` into `folder` (prepared before, so an unwritable or locked target failed at
/// once), streaming `trace.csv` and `events.csv`, then writing `summary.json` and
/// `scenario.toml` (the files the scenario's `[output]` asks for), and puts the folder in
/// place whole. On an error or a stop the target is left as it was.
pub fn run_to_folder(
    plan: &Plan,
    folder: RunFolder,
    mut watch: Watch<'_>,
) -> Result<Written, ScenarioError> {
    let (scenario, model) = (plan.scenario(), plan.model());
    let out = &scenario.output;
    let dir = folder.staging().to_path_buf();
    let mut data = *plan.initial_state();
    let planned = plan.steps();
    let mut rec = Recorder::new(model, &data, planned, out.trace.then_some(out.every));
    let mut trace = if out.trace {
        Some(TraceStream::create(&dir.join(TRACE_FILE))?)
    } else {
        None
    };
    // The first row, the start (also for a run of no steps).
    if let Some(t) = &mut trace {
        t.send(rec.take_trace())?;
    }
    let mut events = if out.events {
        Some(EventStream::create(&dir.join(EVENTS_FILE))?)
    } else {
        None
    };
    let block = BLOCK_STEPS.min((BLOCK_ROWS as u64).saturating_mul(out.every));
    let mut taken = 0;
    while taken < planned && !rec.halted() {
        if watch.stop.is_some_and(|stop| stop()) {
            return Err(ScenarioError::Interrupted {
                time: data.time,
                steps: taken,
                planned,
            });
        }
        let n = (planned - taken).min(block);
        quadgait_core::run(
            model,
            &mut data,
            n,
            |t| Ok::<f64, core::convert::Infallible>(scenario.speed.at(t)),
            |d, r| rec.record(model, d, r),
        )
        .map_err(|e| ScenarioError::Step {
            time: data.time,
            source: e.into(),
        })?;
        taken = rec.steps_taken(&data);
        let rows = rec.take_trace();
        if let Some(t) = &mut trace {
            t.send(rows)?;
        }
        let logged = rec.take_events();
        if let Some(e) = &mut events {
            e.write(&scenario.gaits, &logged)?;
        }
        if let Some(p) = &mut watch.progress {
            p(taken, planned);
        }
    }
    let mut files = Vec::new();
    if let Some(t) = trace {
        files.push(t.finish()?);
    }
    if let Some(e) = events {
        files.push(e.finish()?);
    }
    let summary = Summary {
        name: scenario.name.clone(),
        run: rec.finish(model, &data).summary,
        scenario: scenario.clone(),
    };
    files.extend(write_summary_files(&dir, &summary)?);
    let target = folder.commit()?;
    let files = files
        .iter()
        .filter_map(|p| p.file_name().map(|n| target.join(n)))
        .collect();
    Ok(Written { summary, files })
}

fn write_err(path: &Path, source: io::Error) -> ScenarioError {
    ScenarioError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// `trace.csv` being written: blocks of rows go through a bounded queue to a thread that
/// formats and writes them.
struct TraceStream {
    path: PathBuf,
    queue: Option<SyncSender<Trace>>,
    writer: Option<JoinHandle<io::Result<()>>>,
}

impl TraceStream {
    fn create(path: &Path) -> Result<Self, ScenarioError> {
        let file = File::create(path).map_err(|e| write_err(path, e))?;
        let (queue, blocks) = sync_channel::<Trace>(QUEUED_BLOCKS);
        let writer = std::thread::Builder::new()
            .name("trace-writer".into())
            .spawn(move || {
                let mut w = BufWriter::with_capacity(1 << 20, file);
                Trace::write_csv_header(&mut w)?;
                for block in blocks {
                    block.write_csv_rows(&mut w)?;
                }
                w.into_inner().map_err(|e| e.into_error())?.sync_all()
            })
            .map_err(|e| write_err(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            queue: Some(queue),
            writer: Some(writer),
        })
    }

    /// Queues `rows` (waits while the queue is full). If the writer has stopped on an
    /// error, returns that error.
    fn send(&mut self, rows: Trace) -> Result<(), ScenarioError> {
        if rows.is_empty() {
            return Ok(());
        }
        let sent = self.queue.as_ref().is_some_and(|q| q.send(rows).is_ok());
        if sent {
            Ok(())
        } else {
            Err(self.join().err().unwrap_or_else(|| {
                write_err(&self.path, io::Error::other("the trace writer stopped"))
            }))
        }
    }

    /// Closes the queue and waits for the writer: its error, if it had one.
    fn join(&mut self) -> Result<(), ScenarioError> {
        self.queue = None;
        match self.writer.take().map(JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(e))) => Err(write_err(&self.path, e)),
            Some(Err(_)) => Err(write_err(
                &self.path,
                io::Error::other("the trace writer failed"),
            )),
        }
    }

    /// Writes what is queued, syncs the file and returns its path.
    fn finish(mut self) -> Result<PathBuf, ScenarioError> {
        self.join()?;
        Ok(self.path.clone())
    }
}

impl Drop for TraceStream {
    /// Stops the writer before the staging folder is removed.
    fn drop(&mut self) {
        let _ = self.join();
    }
}

/// `events.csv` being written, one block of events at a time.
struct EventStream {
    path: PathBuf,
    w: BufWriter<File>,
}

impl EventStream {
    fn create(path: &Path) -> Result<Self, ScenarioError> {
        let file = File::create(path).map_err(|e| write_err(path, e))?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        writeln!(w, "{EVENT_COLUMNS}").map_err(|e| write_err(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            w,
        })
    }

    fn write(
        &mut self,
        gaits: &quadgait_core::GaitLadder,
        events: &[EventRecord],
    ) -> Result<(), ScenarioError> {
        write_event_rows(&mut self.w, gaits, events).map_err(|e| write_err(&self.path, e))
    }

    fn finish(self) -> Result<PathBuf, ScenarioError> {
        let file = self
            .w
            .into_inner()
            .map_err(|e| write_err(&self.path, e.into_error()))?;
        file.sync_all().map_err(|e| write_err(&self.path, e))?;
        Ok(self.path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{SpeedPoint, SpeedProfile};
    use crate::Scenario;
    use std::fs;

    fn temp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("quadgait-stream-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    /// Walk to trot over 9 s, a row every `every` steps.
    fn walk_to_trot(every: u64) -> Plan {
        let mut s = Scenario::new(
            "w2t",
            9.0,
            SpeedProfile::Steps {
                initial: 1.0,
                steps: vec![SpeedPoint {
                    time: 2.0,
                    speed: 3.0,
                }],
            },
        );
        s.initial.gait = Some("walk".into());
        s.output.every = every;
        Plan::new(s).unwrap()
    }

    fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (
                    e.file_name().to_string_lossy().into_owned(),
                    fs::read(e.path()).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_streamed_run_writes_the_bytes_of_the_run_written_at_once() {
        let d = temp("bytes");
        // every = 1: 9000 rows, blocks of BLOCK_ROWS steps, the last one short; every = 7:
        // rows off the block grid and a last row off the every grid. A fall (no vertical
        // feedback in the bound) halts inside a block.
        let mut fall = walk_to_trot(3).scenario().clone();
        fall.initial.gait = Some("gallop".into());
        fall.speed = SpeedProfile::Constant { value: 9.0 };
        fall.control.k_y = 1e-9;
        fall.control.b_y = 1e-9;
        fall.switching.enabled = false;
        let mut quiet = walk_to_trot(5).scenario().clone();
        quiet.output.trace = false;
        quiet.output.scenario = false;
        for (k, plan) in [
            walk_to_trot(1),
            walk_to_trot(7),
            Plan::new(fall).unwrap(),
            Plan::new(quiet).unwrap(),
        ]
        .iter()
        .enumerate()
        {
            let whole = d.join(format!("whole{k}"));
            crate::run_plan(plan).unwrap().write_to(&whole).unwrap();
            let streamed = d.join(format!("streamed{k}"));
            let folder = RunFolder::begin(&streamed).unwrap();
            let mut calls = Vec::new();
            let mut progress = |taken, planned| calls.push((taken, planned));
            let w = run_to_folder(
                plan,
                folder,
                Watch {
                    stop: None,
                    progress: Some(&mut progress),
                },
            )
            .unwrap();
            assert_eq!(files(&whole), files(&streamed), "plan {k}");
            assert_eq!(w.files.len(), files(&streamed).len());
            // Progress rises to the steps taken, a block at a time.
            assert!(calls.windows(2).all(|p| p[0].0 < p[1].0), "{calls:?}");
            let last = *calls.last().unwrap();
            assert_eq!(last, (w.summary.run.steps, plan.steps()));
            assert!(calls.len() as u64 > plan.steps() / BLOCK_STEPS);
        }
        let trace = |k: usize| fs::read_to_string(d.join(format!("streamed{k}/trace.csv")));
        // The header, the start and the 9000 steps.
        assert_eq!(trace(0).unwrap().lines().count(), 9002);
        assert!(trace(3).is_err(), "output.trace = false writes no trace");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_stopped_run_leaves_the_folder_as_it_was() {
        let d = temp("stop");
        let target = d.join("run");
        let plan = walk_to_trot(1);
        crate::run_plan(&plan).unwrap().write_to(&target).unwrap();
        let before = files(&target);
        let asked = std::sync::atomic::AtomicU32::new(0);
        let stop = || asked.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= 1;
        let e = run_to_folder(
            &plan,
            RunFolder::begin(&target).unwrap(),
            Watch {
                stop: Some(&stop),
                progress: None,
            },
        )
        .unwrap_err();
        match e {
            ScenarioError::Interrupted { steps, planned, .. } => {
                assert_eq!((steps, planned), (BLOCK_ROWS as u64, 9000))
            }
            other => panic!("{other}"),
        }
        assert!(e_message_is_one_line(&e));
        assert_eq!(files(&target), before);
        // Nothing beside it: no staging folder, no lock.
        let names: Vec<String> = fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["run"]);
        fs::remove_dir_all(&d).unwrap();
    }

    fn e_message_is_one_line(e: &ScenarioError) -> bool {
        let m = e.to_string();
        m.contains("interrupted at t = 4.096 s, after 4096 of 9000 steps") && !m.contains('\n')
    }
}
