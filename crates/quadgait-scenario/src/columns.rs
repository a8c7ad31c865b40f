//! The trace's columns: the one table of their names, units, kinds and meanings.
//!
//! Every front end reads it: the header of `trace.csv` ([`trace_columns`]), the attributes
//! of Python's `RunResult` (generated from it by `scripts/gen_columns.py`), the dtypes,
//! index and units of `RunResult.to_pandas()` and the column list of docs/COLUMNS.md. A
//! per-leg column group is one entry and four trace columns, `NAME_LF NAME_RF NAME_LH
//! NAME_RH` (for example `force_x_LF`).
//!
//! Rows: a recorded run's first row is the state it starts from (at time 0 for a fresh
//! start, else at the time the run continues from); then one row every `every` steps, the
//! last step and a halting step, each after its step. State columns ([`Column::of_step`]
//! false) hold the state at `time`. The others belong to the step that ends at `time`: no
//! step ends at a run's first row, so there they hold NaN (`active`, a flag, and
//! `constraints`, bits, hold 0).

use quadgait_core::LEG_NAMES;
use serde::Serialize;

/// What a column's values are. The trace stores every value as an `f64`; a flag is exactly
/// 0 or 1 and an integer column holds whole numbers, which Python turns into `bool` and
/// `int64` arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ColumnKind {
    /// A real number (NaN where the column has no value).
    Float,
    /// A flag: 0 (false) or 1 (true).
    Bool,
    /// A whole number.
    Int,
}

impl ColumnKind {
    /// `"float"`, `"bool"` or `"int"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            ColumnKind::Float => "float",
            ColumnKind::Bool => "bool",
            ColumnKind::Int => "int",
        }
    }
}

/// One column of the trace, or one per-leg group of four.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Column {
    /// The name: the trace column itself, or the group's prefix (`force_x` for
    /// `force_x_LF` ... `force_x_RH`); also the Python `RunResult` attribute.
    pub name: &'static str,
    /// The unit: an SI symbol (`s`, `m`, `rad`, `m/s`, `rad/s`, `N`, `N m`, `J/m`), `1`
    /// for a dimensionless quantity, empty for a flag or an index.
    pub unit: &'static str,
    /// Float, flag or integer.
    pub kind: ColumnKind,
    /// A group of four columns, legs LF, RF, LH, RH.
    pub per_leg: bool,
    /// `true`: a value of the step that ends at `time` (NaN in a run's first row, 0 for a
    /// flag); `false`: the state at `time`.
    pub of_step: bool,
    /// What it is, in a sentence without its unit.
    pub description: &'static str,
}

impl Column {
    const fn new(
        name: &'static str,
        unit: &'static str,
        kind: ColumnKind,
        per_leg: bool,
        of_step: bool,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            unit,
            kind,
            per_leg,
            of_step,
            description,
        }
    }

    /// The trace columns of this entry: its name, or the group's four `NAME_LEG`.
    pub fn trace_names(&self) -> Vec<String> {
        if self.per_leg {
            LEG_NAMES
                .iter()
                .map(|leg| format!("{}_{leg}", self.name))
                .collect()
        } else {
            vec![self.name.to_string()]
        }
    }

    /// Number of trace columns: 4 for a per-leg group, else 1.
    pub const fn width(&self) -> usize {
        if self.per_leg {
            LEG_NAMES.len()
        } else {
            1
        }
    }
}

use ColumnKind::{Bool, Float, Int};

/// The trace columns in order: scalars of the trunk and the controller, the per-leg groups,
/// then the energies. The order of [`trace_columns`] and of every trace row.
pub const COLUMNS: &[Column] = &[
    Column::new(
        "time",
        "s",
        Float,
        false,
        false,
        "Simulated time, steps * dt: the end of the step the row follows, or the start of \
         the run in its first row",
    ),
    Column::new("x", "m", Float, false, false, "Trunk position X, forward"),
    Column::new("y", "m", Float, false, false, "Trunk height Y"),
    Column::new(
        "psi",
        "rad",
        Float,
        false,
        false,
        "Trunk attitude psi, from the downward vertical (pi/2 = level)",
    ),
    Column::new(
        "xdot",
        "m/s",
        Float,
        false,
        false,
        "Forward speed Xdot of the trunk (measured)",
    ),
    Column::new("ydot", "m/s", Float, false, false, "Vertical speed Ydot"),
    Column::new("psidot", "rad/s", Float, false, false, "Pitch rate psidot"),
    Column::new(
        "speed_command",
        "m/s",
        Float,
        false,
        true,
        "Commanded forward speed Xdot_d of the step",
    ),
    Column::new(
        "gait",
        "",
        Int,
        false,
        false,
        "Ladder index of the gait in force (0 = the slowest; RunResult.gait_names names \
         them)",
    ),
    Column::new(
        "beta",
        "1",
        Float,
        false,
        false,
        "Duty factor of the gait in force",
    ),
    Column::new(
        "d1",
        "rad",
        Float,
        false,
        false,
        "Phase-difference target D1 of the CPG (right minus left)",
    ),
    Column::new(
        "d2",
        "rad",
        Float,
        false,
        false,
        "Phase-difference target D2 of the CPG (fore minus ipsilateral hind)",
    ),
    Column::new(
        "phase",
        "rad",
        Float,
        true,
        false,
        "Oscillator phase phi, in [0, 2 pi)",
    ),
    Column::new(
        "theta",
        "rad",
        Float,
        true,
        false,
        "Leg angle theta from the downward vertical, positive with the foot behind the hip",
    ),
    Column::new("length", "m", Float, true, false, "Leg length r"),
    Column::new("contact", "", Bool, true, false, "Foot on the ground"),
    Column::new(
        "active",
        "",
        Bool,
        true,
        true,
        "Leg in stance and producing force during the step (the unilateral active set)",
    ),
    Column::new("tau_hip", "N m", Float, true, true, "Hip torque T_h"),
    Column::new("tau_knee", "N", Float, true, true, "Knee (axial) force T_k"),
    Column::new("tau_ankle", "N m", Float, true, true, "Ankle torque T_a"),
    Column::new(
        "force_x",
        "N",
        Float,
        true,
        true,
        "Horizontal ground reaction F_X on the foot",
    ),
    Column::new(
        "force_y",
        "N",
        Float,
        true,
        true,
        "Vertical ground reaction F_Y on the foot",
    ),
    Column::new(
        "friction",
        "1",
        Float,
        true,
        true,
        "Friction ratio |F_X| / F_Y the leg needs not to slip (0 for a leg producing no \
         vertical force)",
    ),
    Column::new(
        "hip_target",
        "rad",
        Float,
        true,
        true,
        "Hip-angle target theta_d of eqs (20), (21) the step drove the leg toward",
    ),
    Column::new(
        "constraints",
        "",
        Int,
        true,
        true,
        "Under control.distribution = contact_qp, the limits binding on the leg's force \
         in the step, bits: min-vertical 1, friction forward 2, friction backward 4, heel 8, \
         toe 16 (0 under min_norm)",
    ),
    Column::new(
        "energy_model",
        "J/m",
        Float,
        false,
        true,
        "Eq (1) at the speed the switching rule read, in the gait in force",
    ),
    Column::new(
        "amplitude",
        "rad",
        Float,
        false,
        true,
        "Eq (15) amplitude Theta at the speed the switching rule read",
    ),
    Column::new(
        "shortfall_x",
        "N",
        Float,
        false,
        true,
        "Forward force of the PD wrench plus gravity compensation the legs did not produce \
         in the step (what the contact limits or a dropped leg cost)",
    ),
    Column::new(
        "shortfall_y",
        "N",
        Float,
        false,
        true,
        "Vertical force of the PD wrench plus gravity compensation the legs did not produce \
         in the step",
    ),
    Column::new(
        "shortfall_psi",
        "N m",
        Float,
        false,
        true,
        "Pitch moment of the PD wrench the legs did not produce in the step",
    ),
    Column::new(
        "muscle_hip_per_m",
        "J/m",
        Float,
        false,
        false,
        "Measured muscle energy at the hip joint rate theta + psi per distance, since time 0 \
         (NaN before the trunk has moved)",
    ),
    Column::new(
        "muscle_theta_per_m",
        "J/m",
        Float,
        false,
        false,
        "Measured muscle energy at the leg angle rate theta per distance, since time 0 \
         (NaN before the trunk has moved)",
    ),
    Column::new(
        "basal_per_m",
        "J/m",
        Float,
        false,
        false,
        "Measured basal energy (eq 14) per distance, since time 0 (NaN before the trunk \
         has moved)",
    ),
    Column::new(
        "cot",
        "1",
        Float,
        false,
        false,
        "Mechanical cost of transport, work / (m g distance), since time 0 (NaN before the \
         trunk has moved)",
    ),
];

/// Entries of [`COLUMNS`] before the first per-leg group.
pub const LEADING: usize = leading(COLUMNS);
/// Per-leg groups of [`COLUMNS`], consecutive after the leading scalars.
pub const LEG_GROUPS: usize = leg_groups(COLUMNS);
/// Entries of [`COLUMNS`] after the last per-leg group.
pub const TRAILING: usize = COLUMNS.len() - LEADING - LEG_GROUPS;

/// Number of trace columns: [`COLUMNS`] with each per-leg group counted four times.
pub const TRACE_COLUMNS: usize = width(COLUMNS);

const fn leading(c: &[Column]) -> usize {
    let mut i = 0;
    while i < c.len() && !c[i].per_leg {
        i += 1;
    }
    i
}

const fn leg_groups(c: &[Column]) -> usize {
    let mut i = leading(c);
    while i < c.len() && c[i].per_leg {
        i += 1;
    }
    // The trace rows are built as [scalars][per-leg groups][scalars]: no group after the
    // trailing scalars.
    let mut j = i;
    while j < c.len() {
        assert!(!c[j].per_leg, "per-leg groups must be consecutive");
        j += 1;
    }
    i - leading(c)
}

const fn width(c: &[Column]) -> usize {
    let mut i = 0;
    let mut n = 0;
    while i < c.len() {
        n += c[i].width();
        i += 1;
    }
    n
}

/// Names of the trace columns, in order: each entry of [`COLUMNS`], a per-leg group
/// expanded to `NAME_LF NAME_RF NAME_LH NAME_RH`. The header of `trace.csv`.
pub fn trace_columns() -> Vec<String> {
    COLUMNS.iter().flat_map(Column::trace_names).collect()
}

/// The unit of each trace column, in the order of [`trace_columns`].
pub fn trace_units() -> Vec<&'static str> {
    COLUMNS
        .iter()
        .flat_map(|c| std::iter::repeat_n(c.unit, c.width()))
        .collect()
}

/// The entry of [`COLUMNS`] a trace column belongs to (`force_x_LF` to `force_x`), if
/// any.
pub fn column_of(trace_name: &str) -> Option<&'static Column> {
    COLUMNS.iter().find(|c| {
        if c.per_leg {
            trace_name
                .strip_prefix(c.name)
                .and_then(|rest| rest.strip_prefix('_'))
                .is_some_and(|leg| LEG_NAMES.contains(&leg))
        } else {
            trace_name == c.name
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_expands_to_the_trace_header() {
        let c = trace_columns();
        assert_eq!(c.len(), TRACE_COLUMNS);
        assert_eq!(TRACE_COLUMNS, 73);
        assert_eq!((LEADING, LEG_GROUPS, TRAILING), (12, 13, 9));
        assert_eq!(&c[..3], &["time", "x", "y"]);
        assert_eq!(
            &c[12..16],
            &["phase_LF", "phase_RF", "phase_LH", "phase_RH"]
        );
        assert_eq!(c[TRACE_COLUMNS - 1], "cot");
        let mut u = c.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), c.len(), "duplicate column names");
        // Every trace column maps back to its entry, and its unit is the entry's.
        let units = trace_units();
        for (name, unit) in c.iter().zip(&units) {
            let col = column_of(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(col.unit, *unit, "{name}");
            assert!(col.trace_names().contains(name));
        }
        assert_eq!(column_of("force_x_XX"), None);
        assert_eq!(column_of("force_x"), None, "a group is not a column");
        assert_eq!(column_of("nope"), None);
    }

    #[test]
    fn names_are_one_scheme_and_every_entry_says_what_it_is() {
        for c in COLUMNS {
            assert!(
                !c.name.is_empty()
                    && c.name
                        .bytes()
                        .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_'),
                "{} is not snake_case",
                c.name
            );
            assert!(
                c.description.len() > 8 && !c.description.ends_with('.'),
                "{}",
                c.name
            );
            // Flags and indices have no unit; every float has one (1 if dimensionless).
            assert_eq!(c.unit.is_empty(), c.kind != ColumnKind::Float, "{}", c.name);
        }
        let kinds: Vec<_> = COLUMNS
            .iter()
            .filter(|c| c.kind != ColumnKind::Float)
            .map(|c| (c.name, c.kind.as_str()))
            .collect();
        assert_eq!(
            kinds,
            [
                ("gait", "int"),
                ("contact", "bool"),
                ("active", "bool"),
                ("constraints", "int")
            ]
        );
        assert_eq!(
            serde_json::to_value(COLUMNS[0]).unwrap()["kind"],
            serde_json::json!("float")
        );
    }
}
