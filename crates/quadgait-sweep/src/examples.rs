//! The example sweeps of the repository's `sweeps/` folder (a link to this crate's own
//! `sweeps/`, so that the crate packages whole), embedded at build time so that every
//! front end can name them: `quadgait sweep default-map`, `qg.sweep("default-map")`.

use crate::definition::Sweep;
use crate::error::SweepError;

/// `(name, file text)` of each example sweep, `sweeps/NAME.toml`, by name.
pub const EXAMPLE_SWEEPS: [(&str, &str); 3] = [
    ("animals", include_str!("../sweeps/animals.toml")),
    ("default-map", include_str!("../sweeps/default-map.toml")),
    (
        "ratio-and-mass",
        include_str!("../sweeps/ratio-and-mass.toml"),
    ),
];

/// The example sweep called `name` (its file `sweeps/NAME.toml`), parsed and validated;
/// `None` if there is none of that name.
pub fn example_sweep(name: &str) -> Option<Result<Sweep, SweepError>> {
    EXAMPLE_SWEEPS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| {
            Sweep::from_toml_str(text)
                .map_err(|e| e.in_file(std::path::Path::new(&format!("sweeps/{n}.toml"))))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_of_sweeps_is_listed_once_under_its_own_name() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps");
        let mut on_disk: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        on_disk.sort();
        let listed: Vec<&str> = EXAMPLE_SWEEPS.iter().map(|(n, _)| *n).collect();
        assert_eq!(on_disk, listed);
        for (name, text) in EXAMPLE_SWEEPS {
            let file = std::fs::read_to_string(format!("{dir}/{name}.toml")).unwrap();
            assert_eq!(file, text);
            let s = example_sweep(name).unwrap().unwrap();
            assert_eq!(s.name, name, "a sweep's name is its file name");
        }
        assert!(example_sweep("no-such-sweep").is_none());
    }
}
