//! `quadgait sweep` and `quadgait merge` end to end: the CLI's tables equal the library's
//! serial run, shards merge into the same bytes, bad sweep files name the key.

mod common;
use common::{quadgait, temp};

use std::fs;
use std::path::Path;

const SMALL: &str = r#"
name = "small"
[grid]
"switching.ratio" = [1.2, 1.4]
[transition_map]
v_max = 11.0
ramp_time = 25.0
[cost_table]
speeds = [1.0, 3.0, 9.0]
duration = 4.0
measure = 2.0
"#;

#[test]
fn cli_tables_equal_the_serial_library_run_and_shards_merge_to_the_same_bytes() {
    let d = temp("tables");
    fs::write(d.join("small.toml"), SMALL).unwrap();
    let o = quadgait(&d, &["sweep", "small.toml", "-j", "2", "-o", "full"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("walk <-> trot") && stdout.contains("2 grid points"),
        "{stdout}"
    );

    let sweep = quadgait_sweep::Sweep::from_toml_str(SMALL).unwrap();
    let serial = quadgait_sweep::run(&sweep, 1, || {}).unwrap();
    let (mut t, mut c) = (Vec::new(), Vec::new());
    serial.transition_csv(&mut t).unwrap();
    serial.cost_csv(&mut c).unwrap();
    assert_eq!(fs::read(d.join("full/transition_map.csv")).unwrap(), t);
    assert_eq!(fs::read(d.join("full/cost_table.csv")).unwrap(), c);
    for f in ["sweep.json", "gait_map.svg", "energy_speed.svg"] {
        assert!(
            fs::metadata(d.join("full").join(f)).unwrap().len() > 100,
            "{f}"
        );
    }

    for k in 0..3 {
        let o = quadgait(
            &d,
            &[
                "sweep",
                "small.toml",
                "--shard",
                &format!("{k}/3"),
                "-o",
                "parts",
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // A missing shard is an error naming it.
    fs::create_dir_all(d.join("two")).unwrap();
    for k in 0..2 {
        let name = format!("sweep-shard-{k}-of-3.json");
        fs::copy(d.join("parts").join(&name), d.join("two").join(&name)).unwrap();
    }
    let o = quadgait(&d, &["merge", "two", "-o", "bad"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 2/3 is missing"));

    let o = quadgait(&d, &["merge", "parts", "-o", "merged"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["transition_map.csv", "cost_table.csv"] {
        assert_eq!(
            fs::read(d.join("merged").join(f)).unwrap(),
            fs::read(d.join("full").join(f)).unwrap(),
            "{f}"
        );
    }
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_sweep_files_give_one_line_naming_the_key() {
    let d = temp("bad");
    let cases = [
        ("name = \"x\"\n[transition_map]\nv_mx = 1.0\n", "v_mx"),
        (
            "name = \"x\"\n[transition_map]\n[grid]\n\"body.mass\" = [-3.0]\n",
            "body.mass must be > 0, got -3",
        ),
        (
            "name = \"x\"\n[cost_table]\nspeeds = []\n",
            "cost_table.speeds",
        ),
    ];
    for (i, (text, shown)) in cases.iter().enumerate() {
        let f = format!("bad{i}.toml");
        fs::write(d.join(&f), text).unwrap();
        let o = quadgait(&d, &["sweep", &f]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains(shown) && err.starts_with("error: ") && err.lines().count() == 1,
            "{err:?}"
        );
    }
    let o = quadgait(&d, &["sweep", "missing.toml"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read missing.toml"));
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn batch_shards_merge_into_one_folder_with_an_index() {
    let d = temp("batch");
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let scen = scen.to_str().unwrap();
    for k in 0..2 {
        let o = quadgait(
            &d,
            &[
                "batch",
                scen,
                "--shard",
                &format!("{k}/2"),
                "-j",
                "1",
                "-o",
                &format!("shard{k}"),
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = quadgait(&d, &["merge", "shard0", "shard1", "-o", "all"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n = fs::read_dir(scen)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "toml")
        })
        .count();
    let index = fs::read_to_string(d.join("all/index.csv")).unwrap();
    assert_eq!(index.lines().count(), n + 1, "{index}");
    assert!(
        index.lines().any(|l| l.starts_with("steady-walk,10")),
        "{index}"
    );
    for line in index.lines().skip(1) {
        let name = line.split(',').next().unwrap();
        assert!(
            d.join("all").join(name).join("trace.csv").is_file(),
            "{name}"
        );
    }
    fs::remove_dir_all(&d).unwrap();
}
