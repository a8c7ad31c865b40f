//! `quadgait merge`: joins the outputs of shards (`batch --shard K/N`, `sweep --shard K/N`)
//! into one folder.
//!
//! - Sweep shards (`sweep-shard-K-of-N.json` files, in the folders given or given
//!   directly): assembled into the sweep's tables and plots, exactly as an unsharded run.
//! - Batch shards (folders of `<scenario>/summary.json`): every scenario folder is copied
//!   into the output (a name present twice with different contents is an error), and
//!   `index.csv` lists one row per scenario from its summary.

use crate::CliError;
use quadgait_scenario::write::{create_dir, write_atomic};
use quadgait_sweep::ShardResults;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn read(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|e| CliError::Msg(format!("cannot read {}: {e}", path.display())))
}

fn is_shard_file(p: &Path) -> bool {
    p.is_file()
        && p.file_name().is_some_and(|n| {
            let n = n.to_string_lossy();
            n.starts_with("sweep-shard-") && n.ends_with(".json")
        })
}

fn sorted_entries(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let rd = std::fs::read_dir(dir)
        .map_err(|e| CliError::Msg(format!("cannot read folder {}: {e}", dir.display())))?;
    let mut v: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
    v.sort();
    Ok(v)
}

pub(crate) fn cmd_merge(
    inputs: &[PathBuf],
    output: &Path,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    let mut shard_files = Vec::new();
    let mut batch_dirs = Vec::new();
    for input in inputs {
        if is_shard_file(input) {
            shard_files.push(input.clone());
        } else if input.is_dir() {
            let inside: Vec<PathBuf> = sorted_entries(input)?
                .into_iter()
                .filter(|p| is_shard_file(p))
                .collect();
            if inside.is_empty() {
                batch_dirs.push(input.clone());
            } else {
                shard_files.extend(inside);
            }
        } else {
            return Err(CliError::Msg(format!(
                "{}: not a shard file or folder",
                input.display()
            )));
        }
    }
    match (shard_files.is_empty(), batch_dirs.is_empty()) {
        (false, true) => merge_sweep(&shard_files, output, out),
        (true, false) => merge_batch(&batch_dirs, output, out),
        (false, false) => Err(CliError::Msg(
            "cannot merge sweep shards and batch folders together".into(),
        )),
        (true, true) => Err(CliError::Msg("nothing to merge".into())),
    }
}

fn merge_sweep(
    files: &[PathBuf],
    output: &Path,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    let mut shards = Vec::new();
    for f in files {
        let text = String::from_utf8_lossy(&read(f)?).into_owned();
        shards.push(
            ShardResults::from_json_str(&text)
                .map_err(|e| CliError::Msg(format!("{}: {e}", f.display())))?,
        );
    }
    let n = shards.len();
    let result = ShardResults::merge(shards)?;
    create_dir(output)?;
    let written = crate::sweep::write_sweep(&result, output)?;
    let tasks = result.sweep.tasks().len();
    crate::sweep::print_summary(out, &result, tasks, 0.0, 0)?;
    writeln!(
        out,
        "merged {n} shard{} into {}",
        if n == 1 { "" } else { "s" },
        output.display()
    )?;
    for w in written {
        writeln!(out, "  {}", w.display())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Columns of `index.csv`, each a path into `summary.json`.
const INDEX: [(&str, &[&str]); 12] = [
    ("name", &["name"]),
    ("duration", &["duration"]),
    ("falls", &["falls"]),
    ("final_gait", &["final_gait"]),
    ("mean_speed", &["mean_speed"]),
    ("mean_speed_last_quarter", &["mean_speed_last_quarter"]),
    ("distance", &["distance"]),
    ("model_per_m", &["energy", "model_per_m"]),
    ("muscle_hip_per_m", &["energy", "muscle_hip_per_m"]),
    ("measured_per_m", &["energy", "measured_per_m"]),
    ("basal_per_m", &["energy", "basal_per_m"]),
    ("cost_of_transport", &["energy", "cost_of_transport"]),
];

fn cell(v: &serde_json::Value, path: &[&str]) -> String {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    match x {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Null => String::new(),
        other => other.to_string(),
    }
}

fn merge_batch(
    dirs: &[PathBuf],
    output: &Path,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    create_dir(output)?;
    let mut rows: Vec<(String, String)> = Vec::new();
    for dir in dirs {
        for scen in sorted_entries(dir)? {
            let summary = scen.join("summary.json");
            if !summary.is_file() {
                continue;
            }
            let name = scen
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let target = output.join(&name);
            if rows.iter().any(|(n, _)| *n == name) {
                // The same scenario twice: fine only if every file is identical.
                for f in sorted_entries(&scen)? {
                    let other = target.join(f.file_name().unwrap_or_default());
                    if f.is_file() && read(&f)? != read(&other)? {
                        return Err(CliError::Msg(format!(
                            "scenario {name} is in two shards with different results ({})",
                            f.display()
                        )));
                    }
                }
                continue;
            }
            if target != scen {
                create_dir(&target)?;
                for f in sorted_entries(&scen)? {
                    if f.is_file()
                        && !f
                            .file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
                    {
                        let bytes = read(&f)?;
                        write_atomic(&target.join(f.file_name().unwrap_or_default()), |w| {
                            w.write_all(&bytes)
                        })?;
                    }
                }
            }
            let json: serde_json::Value = serde_json::from_slice(&read(&summary)?)
                .map_err(|e| CliError::Msg(format!("{}: {e}", summary.display())))?;
            let line = INDEX
                .iter()
                .map(|(_, p)| cell(&json, p))
                .collect::<Vec<_>>()
                .join(",");
            rows.push((name, line));
        }
    }
    if rows.is_empty() {
        return Err(CliError::Msg(
            "no scenario folder (with summary.json) found to merge".into(),
        ));
    }
    rows.sort();
    let index = output.join("index.csv");
    write_atomic(&index, |w| {
        writeln!(
            w,
            "{}",
            INDEX.iter().map(|(h, _)| *h).collect::<Vec<_>>().join(",")
        )?;
        for (_, r) in &rows {
            writeln!(w, "{r}")?;
        }
        Ok(())
    })?;
    writeln!(
        out,
        "merged {} scenario{} into {} ({})",
        rows.len(),
        if rows.len() == 1 { "" } else { "s" },
        output.display(),
        index.display()
    )?;
    Ok(ExitCode::SUCCESS)
}
