//! `quadgait merge`: joins the outputs of shards (`batch --shard K/N`, `sweep --shard K/N`)
//! into one folder.
//!
//! - Sweep shards (`sweep-shard-K-of-N.json` files, in the folders given or given
//!   directly): assembled into the sweep's tables and plots, exactly as an unsharded run.
//! - Batch shards (folders written by `batch --shard K/N`, each with its
//!   `batch-shard-K-of-N.json`): checked to be every shard of one batch, then every
//!   scenario folder they list is copied into the output (a name present twice with
//!   different contents is an error), and `index.csv` lists one row per scenario from its
//!   summary.

use crate::batch::{manifest_file, ShardManifest};
use crate::CliError;
use crate::ExitCode;
use quadgait_scenario::write::{create_dir, write_atomic};
use quadgait_sweep::ShardResults;
use std::io::Write;
use std::path::{Path, PathBuf};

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

fn is_manifest_file(p: &Path) -> bool {
    p.is_file()
        && p.file_name().is_some_and(|n| {
            let n = n.to_string_lossy();
            n.starts_with("batch-shard-") && n.ends_with(".json")
        })
}

/// The shard manifests in `dirs`, each with its folder, checked to be one whole batch:
/// the same file list and shard count, every shard from 0 to N-1 once (the same shard
/// found twice, identical, counts once).
fn batch_shards(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, ShardManifest)>, CliError> {
    let mut found: Vec<(PathBuf, ShardManifest)> = Vec::new();
    for dir in dirs {
        let files: Vec<PathBuf> = sorted_entries(dir)?
            .into_iter()
            .filter(|p| is_manifest_file(p))
            .collect();
        if files.is_empty() {
            return Err(CliError::Msg(format!(
                "{}: no batch-shard-K-of-N.json: merge joins the folders of `quadgait batch --shard K/N` runs, and a shard writes it when it finishes",
                dir.display()
            )));
        }
        for f in files {
            let m: ShardManifest = serde_json::from_slice(&read(&f)?)
                .map_err(|e| CliError::Msg(format!("{}: {e}", f.display())))?;
            let first = found.first().map(|(_, m)| m);
            if let Some(first) = first {
                if first.count != m.count || first.files != m.files {
                    return Err(CliError::Msg(format!(
                        "{}: shard {}/{} belongs to another batch (other scenario files or shard count than {})",
                        f.display(),
                        m.index,
                        m.count,
                        manifest_file(first.index, first.count)
                    )));
                }
            }
            match found.iter().find(|(_, o)| o.index == m.index) {
                Some((_, o)) if *o == m => {}
                Some(_) => {
                    return Err(CliError::Msg(format!(
                        "{}: shard {}/{} is given twice with different results",
                        f.display(),
                        m.index,
                        m.count
                    )))
                }
                None => found.push((dir.clone(), m)),
            }
        }
    }
    let count = found.first().map_or(0, |(_, m)| m.count);
    if let Some(k) = (0..count).find(|k| !found.iter().any(|(_, m)| m.index == *k)) {
        return Err(CliError::Msg(format!(
            "batch shard {k}/{count} is missing (no {} in the folders given): run it with `quadgait batch ... --shard {k}/{count}`, then merge again",
            manifest_file(k, count)
        )));
    }
    found.sort_by_key(|(_, m)| m.index);
    Ok(found)
}

fn merge_batch(
    dirs: &[PathBuf],
    output: &Path,
    out: &mut impl Write,
) -> Result<ExitCode, CliError> {
    let shards = batch_shards(dirs)?;
    create_dir(output)?;
    let mut rows: Vec<(String, String)> = Vec::new();
    for (dir, m) in &shards {
        for name in &m.scenarios {
            let scen = dir.join(name);
            let summary = scen.join("summary.json");
            if !summary.is_file() {
                return Err(CliError::Msg(format!(
                    "scenario {name} of batch shard {}/{} is missing from {}",
                    m.index,
                    m.count,
                    dir.display()
                )));
            }
            let target = output.join(name);
            if rows.iter().any(|(n, _)| n == name) {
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
            rows.push((name.clone(), line));
        }
    }
    let failed: Vec<&String> = shards.iter().flat_map(|(_, m)| &m.failed).collect();
    for f in &failed {
        let _ = writeln!(std::io::stderr(), "warning: failed in its shard: {f}");
    }
    if rows.is_empty() {
        return Err(CliError::Msg(
            "the shards list no finished scenario: nothing to merge".into(),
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
        "merged {} scenario{} of {} shard{} into {} ({}){}",
        rows.len(),
        if rows.len() == 1 { "" } else { "s" },
        shards.len(),
        if shards.len() == 1 { "" } else { "s" },
        output.display(),
        index.display(),
        if failed.is_empty() {
            String::new()
        } else {
            format!("; {} scenario(s) had failed in their shards", failed.len())
        }
    )?;
    Ok(ExitCode::SUCCESS)
}
