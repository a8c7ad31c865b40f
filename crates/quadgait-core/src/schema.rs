//! The parameter schema described to every face: each field of each section of
//! [`crate::Params`] with its name, its type and its doc comment (which states the unit,
//! the accepted range and the default).
//!
//! The sections are declared once, through the [`section!`](crate::section) macro, which
//! writes the struct, its `Default` and its [`Section::FIELDS`] from one list: the doc
//! comment written above a field in Rust is the text the Python package shows as that
//! attribute's docstring and the stubs carry, so a new field needs no edit in any binding.

/// What a field holds, as a face outside Rust must check and show it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldType {
    /// A real number (`f64`).
    Float,
    /// A real number or nothing (`Option<f64>`; absent means the documented default).
    OptionalFloat,
    /// `true` or `false`.
    Bool,
    /// One real number per leg, in the order LF, RF, LH, RH (`[f64; 4]`).
    PerLeg,
    /// One of the listed names (a unit-only enum, serialized in lowercase).
    Choice(&'static [&'static str]),
    /// A short text (a gait name, at most [`crate::gait::MAX_GAIT_NAME`] bytes).
    Text,
    /// A whole section: the Rust name of its struct (`"Body"`).
    Section(&'static str),
    /// The gait ladder: a list of gaits (name and duty factor), slowest first.
    Ladder,
}

/// The [`FieldType`] of a Rust type used in a section.
pub trait SchemaType {
    /// How the field is described outside Rust.
    const TYPE: FieldType;
}

impl SchemaType for f64 {
    const TYPE: FieldType = FieldType::Float;
}

impl SchemaType for Option<f64> {
    const TYPE: FieldType = FieldType::OptionalFloat;
}

impl SchemaType for bool {
    const TYPE: FieldType = FieldType::Bool;
}

impl SchemaType for [f64; crate::NUM_LEGS] {
    const TYPE: FieldType = FieldType::PerLeg;
}

impl SchemaType for crate::gait::GaitName {
    const TYPE: FieldType = FieldType::Text;
}

impl SchemaType for crate::gait::GaitLadder {
    const TYPE: FieldType = FieldType::Ladder;
}

/// One field of a section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// Its key in TOML, in Python and in the Rust struct (`mass`).
    pub name: &'static str,
    /// Its type.
    pub ty: FieldType,
    /// Its Rust doc comment, one source line per line, each with its leading space.
    pub doc: &'static str,
}

impl Field {
    /// The lines of the doc comment, trimmed.
    pub fn doc_lines(&self) -> impl Iterator<Item = &'static str> {
        self.doc.lines().map(str::trim)
    }
}

/// A section of the parameters (`[body]`, `[control]`, ...).
pub trait Section {
    /// The name of its Rust struct, also its Python class (`Body`).
    const NAME: &'static str;
    /// Its key in TOML and in Python (`body`).
    const KEY: &'static str;
    /// Its doc comment.
    const DOC: &'static str;
    /// Its fields, in declaration order.
    const FIELDS: &'static [Field];
}

/// Collects the `#[doc = "..."]` attributes of a list of attributes into one string, one
/// line each; other attributes are skipped.
#[doc(hidden)]
#[macro_export]
macro_rules! __docs {
    ($(#[$($attr:tt)*])*) => { concat!($($crate::__docs!(@one $($attr)*)),*) };
    (@one doc = $doc:literal) => { concat!($doc, "\n") };
    (@one $($other:tt)*) => { "" };
}

/// Declares a parameter section: the struct (with the attributes given), its `Default`
/// from the `= value` after each field, and its [`Section`] description, from one list.
/// A record without defaults (a gait: both fields required) leaves out every `= value`.
///
/// ```ignore
/// section! {
///     /// The trunk.
///     #[derive(Clone, Copy, Debug, PartialEq)]
///     pub struct Body: "body" {
///         /// Trunk mass m, kg. Default 500.
///         pub mass: f64 = 500.0,
///     }
/// }
/// ```
#[macro_export]
macro_rules! section {
    (
        $(#[$($sattr:tt)*])*
        pub struct $name:ident : $key:literal {
            $(
                $(#[$($fattr:tt)*])*
                pub $field:ident : $ty:ty = $default:expr,
            )*
        }
    ) => {
        $crate::section! {
            $(#[$($sattr)*])*
            pub struct $name : $key {
                $(
                    $(#[$($fattr)*])*
                    pub $field : $ty,
                )*
            }
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default,)* }
            }
        }
    };
    (
        $(#[$($sattr:tt)*])*
        pub struct $name:ident : $key:literal {
            $(
                $(#[$($fattr:tt)*])*
                pub $field:ident : $ty:ty,
            )*
        }
    ) => {
        $(#[$($sattr)*])*
        pub struct $name {
            $(
                $(#[$($fattr)*])*
                pub $field: $ty,
            )*
        }

        impl $crate::schema::SchemaType for $name {
            const TYPE: $crate::schema::FieldType =
                $crate::schema::FieldType::Section(stringify!($name));
        }

        impl $crate::schema::Section for $name {
            const NAME: &'static str = stringify!($name);
            const KEY: &'static str = $key;
            const DOC: &'static str = $crate::__docs!($(#[$($sattr)*])*);
            const FIELDS: &'static [$crate::schema::Field] = &[
                $(
                    $crate::schema::Field {
                        name: stringify!($field),
                        ty: <$ty as $crate::schema::SchemaType>::TYPE,
                        doc: $crate::__docs!($(#[$($fattr)*])*),
                    },
                )*
            ];
        }
    };
}
