//! Animal presets: parameter files of `presets/` (horse, pony, dog, chipmunk; the
//! repository's `presets/` is a link to this crate's), embedded at build time. Each is a TOML file with the sections of [`quadgait_core::Params`] whose
//! every value is the animal's mass and leg length (Herr, Huang & McMahon 2002, Table 1)
//! or the dynamic-similarity rule applied to them (docs/MODEL.md section 10, "Animal
//! presets"); `horse` is the defaults.
//!
//! A scenario names one with a top-level `preset = "dog"`, the CLI with `--preset dog`,
//! Python with `Params.preset("dog")`, a sweep with a top-level `preset = "dog"` or a grid key
//! `"preset"`. Keys written next to a preset go on top of it ([`merge_tables`]: section
//! by section, explicit keys win; arrays such as `hip_offset` and `[[gaits]]` are
//! replaced whole).

use crate::error::ScenarioError;
use crate::load;
use quadgait_core::Params;

/// The preset that equals [`Params::default`].
pub const DEFAULT_PRESET: &str = "horse";

/// `(name, TOML text)` of every preset, the file `presets/NAME.toml`; the default first.
pub const PRESETS: [(&str, &str); 4] = [
    ("horse", include_str!("../presets/horse.toml")),
    ("pony", include_str!("../presets/pony.toml")),
    ("dog", include_str!("../presets/dog.toml")),
    ("chipmunk", include_str!("../presets/chipmunk.toml")),
];

/// The preset names in alphabetical order (as error messages list them).
pub fn preset_names() -> Vec<&'static str> {
    let mut names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
    names.sort_unstable();
    names
}

/// The error for a name that is not a preset: `unknown preset "cat"; known: chipmunk, dog,
/// horse, pony`, about the key `preset`.
pub fn unknown_preset(name: &str) -> ScenarioError {
    ScenarioError::invalid(
        "preset",
        format!(
            "unknown preset \"{}\"; known: {}",
            name.escape_default(),
            preset_names().join(", ")
        ),
    )
}

/// The TOML text of preset `name`.
pub fn preset_text(name: &str) -> Result<&'static str, ScenarioError> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| unknown_preset(name))
}

/// Preset `name` as a TOML table of the [`Params`] sections.
pub fn preset_table(name: &str) -> Result<toml::Table, ScenarioError> {
    let text = preset_text(name)?;
    toml::from_str(text).map_err(|e| {
        // An embedded file that does not parse is a bug; the test suite parses them all.
        ScenarioError::invalid(
            "preset",
            format!(
                "presets/{name}.toml: {}",
                crate::error::one_line(e.message())
            ),
        )
    })
}

/// Preset `name` as validated parameters.
pub fn preset_params(name: &str) -> Result<Params, ScenarioError> {
    let text = preset_text(name)?;
    let p: Params = load::from_toml_str(text)
        .map_err(|e| ScenarioError::Syntax(e).in_file(format!("presets/{name}.toml")))?;
    p.validate()
        .map_err(|e| crate::scenario::param_error(e).in_file(format!("presets/{name}.toml")))?;
    Ok(p)
}

/// Deep merge: every key of `over` goes on top of `base`. Tables merge key by key
/// (recursively); any other value, arrays included (`hip_offset`, `[[gaits]]`), replaces
/// the one in `base` whole.
pub fn merge_tables(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// [`merge_tables`] for JSON documents (JSON scenarios and sweeps).
pub fn merge_json(base: &mut serde_json::Value, over: serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot @ serde_json::Value::Object(_)) if v.is_object() => {
                        merge_json(slot, v)
                    }
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// `table` on top of preset `name`: the preset's sections with every key of `table`
/// applied over them (see [`merge_tables`]).
pub fn with_preset(name: &str, table: toml::Table) -> Result<toml::Table, ScenarioError> {
    let mut base = preset_table(name)?;
    merge_tables(&mut base, table);
    Ok(base)
}

/// `value` (a JSON object) on top of preset `name`.
pub fn with_preset_json(
    name: &str,
    value: serde_json::Value,
) -> Result<serde_json::Value, ScenarioError> {
    let mut base = serde_json::to_value(preset_table(name)?)
        .map_err(|e| ScenarioError::invalid("preset", e.to_string()))?;
    merge_json(&mut base, value);
    Ok(base)
}

/// The factor by which a preset's speeds scale against the horse's under dynamic
/// similarity: `sqrt(Y_d / 1.2 m)` (the same Froude number `v^2 / (g Y_d)`).
pub fn speed_scale(params: &Params) -> f64 {
    (params.control.height / Params::default().control.height).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_is_deep_for_tables_and_whole_for_arrays() {
        let mut base: toml::Table =
            toml::from_str("a = 1\n[s]\nx = 1\ny = [1, 2]\n[[g]]\nn = 1\n[[g]]\nn = 2\n").unwrap();
        let over: toml::Table = toml::from_str("[s]\ny = [3]\n[[g]]\nn = 9\n").unwrap();
        merge_tables(&mut base, over);
        let want: toml::Table =
            toml::from_str("a = 1\n[s]\nx = 1\ny = [3]\n[[g]]\nn = 9\n").unwrap();
        assert_eq!(base, want);

        let mut b = serde_json::json!({"a": 1, "s": {"x": 1, "y": [1, 2]}});
        merge_json(&mut b, serde_json::json!({"s": {"y": [3]}, "t": {"z": 1}}));
        assert_eq!(
            b,
            serde_json::json!({"a": 1, "s": {"x": 1, "y": [3]}, "t": {"z": 1}})
        );
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones() {
        let e = preset_params("cat").unwrap_err();
        assert_eq!(e.key(), Some("preset"));
        assert_eq!(
            e.to_string(),
            "unknown preset \"cat\"; known: chipmunk, dog, horse, pony"
        );
        assert_eq!(PRESETS[0].0, DEFAULT_PRESET);
    }
}
