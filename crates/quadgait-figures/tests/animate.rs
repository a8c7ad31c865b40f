//! The animation's geometry against the model's invariants, and its page against what
//! the issue asks of it (one offline file, within 2 MB, one frame per 1/fps s).
//!
//! The truths: a stance foot is pinned where it touched down (docs/MODEL.md section 2:
//! "a stance foot is pinned to the ground at the point where it touched down"), which the
//! core reports independently as each touch-down event's `foot_x`; the hip is on the trunk
//! axis at its offset; the trace's own rows and times.

use quadgait_core::{Event, NUM_LEGS};
use quadgait_figures::animate::{self, Frame};
use quadgait_figures::run_folder::{self, Keep};
use std::fs;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

fn temp(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "quadgait-animate-test-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped walk -> trot step, traced every step, written as a run folder; its events.
fn walk_to_trot(dir: &std::path::Path) -> Vec<quadgait_scenario::EventRecord> {
    let mut s = quadgait_scenario::shipped("walk-to-trot").unwrap().unwrap();
    s.output.every = 1;
    let out = quadgait_scenario::run(&s).unwrap();
    out.write_to(dir).unwrap();
    out.events
}

fn all_frames(dir: &std::path::Path) -> Vec<Frame> {
    let run = run_folder::read(
        dir,
        &Keep {
            spacing: 0.0,
            windows: Vec::new(),
        },
    )
    .unwrap();
    animate::frames(&run)
}

#[test]
fn stance_feet_stay_on_the_ground_where_they_touched_down() {
    let d = temp("stance");
    let events = walk_to_trot(&d);
    let frames = all_frames(&d);
    assert_eq!(
        frames.len(),
        8001,
        "every row of an 8 s run traced every step"
    );
    let mut checked = [0usize; NUM_LEGS];
    for leg in 0..NUM_LEGS {
        // Each touch-down and the lift-off after it, from the core's events.
        let mut down: Option<(f64, f64)> = None;
        let mut spans = Vec::new();
        for e in &events {
            match e.event {
                Event::TouchDown { leg: l, foot_x } if l as usize == leg => {
                    down = Some((e.time, foot_x))
                }
                Event::LiftOff { leg: l } if l as usize == leg => {
                    if let Some((t, x)) = down.take() {
                        spans.push((t, e.time, x));
                    }
                }
                _ => {}
            }
        }
        assert!(spans.len() >= 4, "leg {leg}: {} stance phases", spans.len());
        for (t0, t1, x) in spans {
            for f in frames
                .iter()
                .filter(|f| f.time >= t0 && f.time < t1 - 1e-12)
            {
                let p = f.pose.feet[leg];
                assert!(
                    (p.0 - x).abs() < 1e-9,
                    "leg {leg} at t = {}: foot x {} drifted from its touch-down {x}",
                    f.time,
                    p.0
                );
                assert!(
                    p.1.abs() < 1e-9,
                    "leg {leg} at t = {}: foot y = {}",
                    f.time,
                    p.1
                );
                assert!(
                    f.contact[leg],
                    "leg {leg} at t = {}: drawn in swing",
                    f.time
                );
                checked[leg] += 1;
            }
        }
    }
    assert!(checked.iter().all(|&n| n > 1000), "{checked:?}");
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn hips_sit_on_the_trunk_axis_and_legs_have_their_traced_length() {
    let d = temp("hips");
    walk_to_trot(&d);
    let run = run_folder::read(
        &d,
        &Keep {
            spacing: 0.05,
            windows: Vec::new(),
        },
    )
    .unwrap();
    let frames = animate::frames(&run);
    let c = &run.columns;
    let l = [0.6, 0.6, -0.6, -0.6]; // the default hip offsets (MODEL.md section 10)
    for (k, f) in frames.iter().enumerate() {
        let psi = run.value(k, c.psi);
        let (x, y) = (run.value(k, c.x), run.value(k, c.y));
        for leg in 0..NUM_LEGS {
            let h = f.pose.hips[leg];
            // Along the trunk axis e = (sin psi, -cos psi), l_i from the centre of mass.
            let along = (h.0 - x) * psi.sin() - (h.1 - y) * psi.cos();
            let across = (h.0 - x) * psi.cos() + (h.1 - y) * psi.sin();
            assert!((along - l[leg]).abs() < 1e-12 && across.abs() < 1e-12);
            let p = f.pose.feet[leg];
            let r = ((h.0 - p.0).powi(2) + (h.1 - p.1).powi(2)).sqrt();
            assert!((r - run.value(k, c.length[leg])).abs() < 1e-12);
            // theta positive: the foot behind the hip.
            let theta = run.value(k, c.theta[leg]);
            assert_eq!(p.0 < h.0, theta > 0.0, "leg {leg} at row {k}");
        }
    }
    fs::remove_dir_all(&d).unwrap();
}

/// The JSON data island of a page.
fn page_data(html: &str) -> serde_json::Value {
    let start = html.find("id=\"qg-data\">").unwrap() + "id=\"qg-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

#[test]
fn the_page_of_the_default_ramp_is_offline_within_2_mb_at_50_frames_per_second() {
    let d = temp("ramp");
    let s = quadgait_scenario::Scenario::default_ramp();
    let out = quadgait_scenario::run(&s).unwrap();
    out.write_to(&d).unwrap();
    let a = animate::render(&d, animate::DEFAULT_FPS).unwrap();
    assert!(a.html.len() < 2_000_000, "{} bytes", a.html.len());
    // Nothing fetched: no external script, style, image or link.
    for bad in [
        "src=",
        "<link rel=\"stylesheet\"",
        "@import",
        "url(http",
        "https://",
    ] {
        assert!(!a.html.contains(bad), "the page refers to `{bad}`");
    }
    let data = page_data(&a.html);
    let t = data["frames"]["t"].as_array().unwrap();
    let rows = data["frames"]["row"].as_array().unwrap();
    // 74 s at 50 frames per second of model time, the start and the end included.
    assert_eq!(t.len(), 74 * 50 + 1);
    assert_eq!(a.frames, t.len());
    assert_eq!(a.trace_rows, out.trace.len() as u64);
    let every = s.output.every as f64 * s.dt;
    for (k, (t, r)) in t.iter().zip(rows).enumerate() {
        let (t, r) = (t.as_i64().unwrap(), r.as_u64().unwrap());
        assert_eq!(t, 20 * k as i64, "frame {k} at {t} ms");
        // The frame is that trace row: the row's time is the frame's.
        let row_time = out.trace.row(r as usize).unwrap()[0];
        assert!((row_time * 1000.0 - t as f64).abs() < 1e-6, "row {r}");
        assert!((row_time / every - r as f64).abs() < 1e-6);
    }
    for key in ["ends", "hip", "foot", "force"] {
        let n = if key == "ends" { 4 } else { 8 };
        assert_eq!(data["frames"][key].as_array().unwrap().len(), n * t.len());
    }
    assert_eq!(data["switches"].as_array().unwrap().len(), 4);
    assert!(data["halted"].is_null());
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_long_run_gets_fewer_frames_per_second_never_more_than_the_cap() {
    let k = animate::keep_for(1000.0, 50.0);
    assert!(1000.0 / k.spacing <= animate::MAX_FRAMES as f64 - 1.0);
    let k = animate::keep_for(74.0, 50.0);
    assert!((k.spacing - 0.02).abs() < 1e-15);
}
