//! The one declaration of a parameter and what is made from it.
//!
//! Each parameter is written once, in [`declare_params!`](crate::declare_params!), with its
//! name, symbol, unit, range, default, equation, source and a one-line
//! meaning. From that single entry come the struct field and its doc comment,
//! the `Default` impl, the range check in `validate()`, the serde alias of an
//! old name, the entry in the struct's `FIELDS` table (which the viewer's
//! sliders and the generated reference in `docs/formats.md` read), and the
//! field's get and set by name.

/// A parameter that failed validation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter `{field}` = {value}: {reason}")]
pub struct ParamError {
    /// Dotted path of the field, e.g. `combustion.c_min`.
    pub field: String,
    /// The offending value, formatted.
    pub value: String,
    /// What is wrong, with the allowed range and unit.
    pub reason: String,
}

/// Checks that `value` is finite and inside `[min, max]`; `unit` goes into the message.
pub fn check_range(field: &str, value: f64, min: f64, max: f64, unit: &str) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError {
            field: field.to_string(),
            value: format!("{value}"),
            reason: "must be a finite number".into(),
        });
    }
    // Parameters are f32: compare in f32 so that the documented ends are
    // inclusive (0.1_f32 as f64 = 0.10000000149 must pass `<= 0.1`).
    let (v, lo, hi) = (value as f32, min as f32, max as f32);
    if v < lo || v > hi {
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        let shown = if v as f64 == value { format!("{v}") } else { format!("{value}") };
        return Err(ParamError {
            field: field.to_string(),
            value: shown,
            reason: format!("out of range [{min}, {max}]{unit}"),
        });
    }
    Ok(())
}

/// Checks that an integer is inside `[min, max]`.
pub fn check_count(field: &str, value: u64, min: u64, max: u64) -> Result<(), ParamError> {
    if value < min || value > max {
        return Err(ParamError {
            field: field.to_string(),
            value: value.to_string(),
            reason: format!("out of range [{min}, {max}]"),
        });
    }
    Ok(())
}

/// What kind of value a parameter holds, and so how it is checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number (f32), finite and inside its range.
    Real,
    /// An integer inside its range.
    Count,
    /// Any value of its type (a switch, a choice, a seed).
    Any,
}

/// How the viewer offers a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slider {
    /// Not offered.
    None,
    /// A linear slider over the parameter's range.
    Linear,
    /// A logarithmic slider over the parameter's range.
    Log,
}

/// Everything known about one parameter, from its one declaration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamDecl {
    /// Section of the scene file (`combustion`, `fire`, `rods`, `mesh`, `simulation`).
    pub section: &'static str,
    /// Key in the scene file and field name.
    pub name: &'static str,
    /// Older key still accepted when reading a scene (`None` if none).
    pub alias: Option<&'static str>,
    /// Symbol as in the cited equation (empty if none).
    pub symbol: &'static str,
    /// Unit, ASCII (`kg m^-2 s^-1`, `degC`; empty for unitless).
    pub unit: &'static str,
    /// What is checked.
    pub kind: Kind,
    /// Inclusive range for [`Kind::Real`] and [`Kind::Count`].
    pub range: Option<(f64, f64)>,
    /// The default as written in the declaration.
    pub default: &'static str,
    /// The equation it enters, e.g. `[P17 Eq. 5]` (empty if none).
    pub equation: &'static str,
    /// Where the value or range comes from.
    pub source: &'static str,
    /// What it means, one line.
    pub meaning: &'static str,
    /// How the viewer offers it.
    pub slider: Slider,
}

impl ParamDecl {
    /// The dotted path, e.g. `combustion.c_min`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.section, self.name)
    }

    /// Checks one value of this parameter (the field `section.name`).
    pub fn check(&self, value: f64) -> Result<(), ParamError> {
        match (self.kind, self.range) {
            (Kind::Real, Some((lo, hi))) => check_range(&self.path(), value, lo, hi, self.unit),
            (Kind::Count, Some((lo, hi))) => check_count(&self.path(), value as u64, lo as u64, hi as u64),
            _ => Ok(()),
        }
    }
}

/// Declares a parameter struct: fields with their doc comments, serde,
/// `Default`, `validate()`, the `FIELDS` table and get/set by name.
///
/// ```ignore
/// declare_params! {
///     /// Struct doc.
///     pub struct CombustionParams in "combustion", then cross_checks {
///         /// Longer notes (calibration, departures).
///         kappa: f32 = 0.6 => real(0.5, 1.0), unit "" {
///             symbol: "κ", eq: "[P17 Eq. 5]", source: "[P17 Table 2]",
///             slider: Linear, meaning: "char contraction factor",
///         }
///     }
/// }
/// ```
/// `real(lo, hi)` checks a finite f32 in `[lo, hi]`, `count(lo, hi)` an
/// integer, `any` nothing. `alias: "old"` (before `slider`) accepts an older
/// key. `then f` calls `self.f()` after the field checks, for checks that
/// join fields.
#[macro_export]
macro_rules! declare_params {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident in $section:literal $(, then $cross:ident)? {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident : $ty:ty = $default:expr => $kind:ident $(($lo:expr, $hi:expr))?, unit $unit:literal {
                    symbol: $symbol:literal, eq: $eq:literal, source: $source:literal,
                    $(alias: $alias:literal,)?
                    slider: $slider:ident, meaning: $meaning:literal $(,)?
                }
            )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $(
                #[doc = $crate::declare_params!(@doc $meaning, $eq, $unit, $default, $kind $(($lo, $hi))?)]
                #[doc = ""]
                $(#[doc = $fdoc])*
                $(#[serde(alias = $alias)])?
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default,)* }
            }
        }

        impl $name {
            /// Every field's declaration, in field order.
            pub const FIELDS: &'static [$crate::params::ParamDecl] = &[
                $($crate::params::ParamDecl {
                    section: $section,
                    name: stringify!($field),
                    alias: $crate::declare_params!(@alias $($alias)?),
                    symbol: $symbol,
                    unit: $unit,
                    kind: $crate::declare_params!(@kind $kind),
                    range: $crate::declare_params!(@range $($lo, $hi)?),
                    default: stringify!($default),
                    equation: $eq,
                    source: $source,
                    meaning: $meaning,
                    slider: $crate::params::Slider::$slider,
                },)*
            ];

            /// Checks every field; the error names the field as `section.name`.
            pub fn validate(&self) -> Result<(), $crate::params::ParamError> {
                let mut i = 0;
                $(
                    $crate::declare_params!(@check Self::FIELDS[i], self.$field, $kind);
                    i += 1;
                )*
                let _ = i;
                $(self.$cross()?;)?
                Ok(())
            }

            /// The value of the real or integer field `name`, if there is one.
            pub fn get(&self, name: &str) -> Option<f64> {
                $(if name == stringify!($field) {
                    return $crate::declare_params!(@get self.$field, $kind);
                })*
                None
            }

            /// Sets the real field `name` (unchecked: call `validate`). False
            /// if there is no such real field.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                $(if name == stringify!($field) {
                    $crate::declare_params!(@set self.$field, value, $kind);
                })*
                false
            }

            /// The current key for `key`, which may be an older alias.
            pub fn canonical_key(key: &str) -> &str {
                Self::FIELDS.iter().find(|d| d.alias == Some(key)).map_or(key, |d| d.name)
            }
        }
    };

    (@doc $meaning:literal, $eq:literal, $unit:literal, $default:expr, real($lo:expr, $hi:expr)) => {
        concat!($meaning, $crate::declare_params!(@sp $eq), ". Range [", stringify!($lo), ", ", stringify!($hi), "]",
            $crate::declare_params!(@sp $unit), ", default ", stringify!($default), ".")
    };
    (@doc $meaning:literal, $eq:literal, $unit:literal, $default:expr, count($lo:expr, $hi:expr)) => {
        concat!($meaning, $crate::declare_params!(@sp $eq), ". Range [", stringify!($lo), ", ", stringify!($hi),
            "], default ", stringify!($default), ".")
    };
    (@doc $meaning:literal, $eq:literal, $unit:literal, $default:expr, any) => {
        concat!($meaning, $crate::declare_params!(@sp $eq), ". Default ", stringify!($default), ".")
    };
    (@sp "") => { "" };
    (@sp $text:literal) => { concat!(" ", $text) };
    (@alias) => { None };
    (@alias $alias:literal) => { Some($alias) };
    (@kind real) => { $crate::params::Kind::Real };
    (@kind count) => { $crate::params::Kind::Count };
    (@kind any) => { $crate::params::Kind::Any };
    (@range) => { None };
    (@range $lo:expr, $hi:expr) => { Some(($lo as f64, $hi as f64)) };
    (@check $decl:expr, $v:expr, real) => { $decl.check($v as f64)? };
    (@check $decl:expr, $v:expr, count) => { $decl.check($v as f64)? };
    (@check $decl:expr, $v:expr, any) => {};
    (@get $v:expr, real) => { Some($v as f64) };
    (@get $v:expr, count) => { Some($v as f64) };
    (@get $v:expr, any) => { None };
    (@set $v:expr, $value:expr, real) => {{
        $v = $value as f32;
        return true;
    }};
    (@set $v:expr, $value:expr, count) => {{
        return false;
    }};
    (@set $v:expr, $value:expr, any) => {{
        return false;
    }};
}
