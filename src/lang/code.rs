//! The diagnostic codes: one enum, each code with its spelling and what it means.

use std::fmt;

/// The code of a diagnostic (shown as `relay::NAME`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Code {
    /// Syntax error.
    Syntax,
    /// Unknown or malformed unit.
    Unit,
    /// Wrong dimension of a quantity, or mismatched dimensions.
    Dimension,
    /// A number that is not finite, or a division by zero.
    Number,
    /// Arithmetic that overflows.
    Overflow,
    /// A value outside its range.
    Range,
    /// A value over one of relay's limits.
    Limit,
    /// A word that is not one of the choices, or a value of the wrong kind.
    Value,
    /// A string where a quantity belongs.
    Type,
    /// An unknown name.
    UnknownName,
    /// A name defined twice.
    Duplicate,
    /// A required field or clause that is missing.
    Missing,
    /// A field that does not belong, or conflicting fields.
    Field,
    /// A `use` that cannot be followed.
    Import,
    /// A plan that cannot be flown as written.
    Plan,
    /// Traffic that cannot be generated.
    Traffic,
    /// An optimization that cannot run.
    Optimize,
    /// A mission the solver cannot solve.
    Mission,
    /// A throw or catch faster than `limit vrel`.
    VrelLimit,
    /// A payload arc below the Earth's surface.
    BelowSurface,
    /// A station driven below the Earth's surface.
    StationBelowSurface,
    /// A station driven onto an escape orbit.
    StationEscape,
    /// A maintenance restore that did not fit its window, or whose burns are long.
    Maintenance,
    /// A quantity divided by a name spelled like a unit.
    SpacedUnit,
    /// An output that cannot be written.
    Output,
    /// A setting or field that has no effect in this run.
    Ignored,
    /// An `expect` that the solved mission does not meet.
    Expect,
    /// A mission less likely to be caught than its `limit pickup`.
    Pickup,
    /// A catch the throw could not bring within the tolerance (warning).
    CatchMiss,
    /// An old spelling, still read (warning).
    Renamed,
    /// A tether whose events need a spin change over 1 %, or that is lighter than its
    /// material allows (warning).
    Tether,
}

impl Code {
    /// Every code.
    pub const ALL: &'static [Code] = &[
        Code::Syntax,
        Code::Unit,
        Code::Dimension,
        Code::Number,
        Code::Overflow,
        Code::Range,
        Code::Limit,
        Code::Value,
        Code::Type,
        Code::UnknownName,
        Code::Duplicate,
        Code::Missing,
        Code::Field,
        Code::Import,
        Code::Plan,
        Code::Traffic,
        Code::Optimize,
        Code::Mission,
        Code::VrelLimit,
        Code::BelowSurface,
        Code::StationBelowSurface,
        Code::StationEscape,
        Code::Maintenance,
        Code::SpacedUnit,
        Code::Output,
        Code::Ignored,
        Code::Expect,
        Code::Pickup,
        Code::CatchMiss,
        Code::Renamed,
        Code::Tether,
    ];

    /// The code as shown: `relay::NAME`.
    pub fn as_str(self) -> &'static str {
        match self {
            Code::Syntax => "relay::syntax",
            Code::Unit => "relay::unit",
            Code::Dimension => "relay::dimension",
            Code::Number => "relay::number",
            Code::Overflow => "relay::overflow",
            Code::Range => "relay::range",
            Code::Limit => "relay::limit",
            Code::Value => "relay::value",
            Code::Type => "relay::type",
            Code::UnknownName => "relay::unknown_name",
            Code::Duplicate => "relay::duplicate",
            Code::Missing => "relay::missing",
            Code::Field => "relay::field",
            Code::Import => "relay::import",
            Code::Plan => "relay::plan",
            Code::Traffic => "relay::traffic",
            Code::Optimize => "relay::optimize",
            Code::Mission => "relay::mission",
            Code::VrelLimit => "relay::vrel_limit",
            Code::BelowSurface => "relay::below_surface",
            Code::StationBelowSurface => "relay::station_below_surface",
            Code::StationEscape => "relay::station_escape",
            Code::Maintenance => "relay::maintenance",
            Code::SpacedUnit => "relay::spaced_unit",
            Code::Output => "relay::output",
            Code::Ignored => "relay::ignored",
            Code::Expect => "relay::expect",
            Code::Pickup => "relay::pickup",
            Code::CatchMiss => "relay::catch_miss",
            Code::Tether => "relay::tether",
            Code::Renamed => "relay::renamed",
        }
    }

    /// What the code means, for the documentation.
    pub fn meaning(self) -> &'static str {
        match self {
            Code::Syntax => "the text does not parse",
            Code::Unit => "an unknown or malformed unit",
            Code::Dimension => "a quantity of the wrong kind, or + and - of different kinds",
            Code::Number => "a number that is not finite, or a division by zero",
            Code::Overflow => "arithmetic whose result is too large for a number",
            Code::Range => "a value outside its range",
            Code::Limit => "a value over one of relay's limits",
            Code::Value => "a word that is not one of the choices",
            Code::Type => "a string where a quantity belongs",
            Code::UnknownName => "a name that is not defined",
            Code::Duplicate => "a name defined twice",
            Code::Missing => "a required field or clause is missing",
            Code::Field => "a field that does not belong, or fields that conflict",
            Code::Import => "a `use` that cannot be followed",
            Code::Plan => "a plan that cannot be flown as written",
            Code::Traffic => "traffic that cannot be generated",
            Code::Optimize => "an optimization that cannot run",
            Code::Mission => {
                "a mission that cannot be solved (no convergence, impossible transfer)"
            }
            Code::VrelLimit => "a throw or catch faster than `limit vrel` (warning)",
            Code::BelowSurface => "a payload arc below the Earth's surface (warning)",
            Code::StationBelowSurface => "a station driven below the Earth's surface (warning)",
            Code::StationEscape => "a station driven onto an escape orbit (warning)",
            Code::Maintenance => {
                "a restore that did not fit its quiet window, or burns far longer than impulsive (warning)"
            }
            Code::SpacedUnit => "a quantity divided by a name spelled like a unit (warning)",
            Code::Output => "an output that cannot be written",
            Code::Ignored => "a setting or field that has no effect in this run (warning)",
            Code::Expect => "an `expect` the solved mission does not meet, with the value it got",
            Code::Pickup => {
                "a mission less likely to be caught than its `limit pickup` (warning), or a dispersion analysis that could not be made (error)"
            }
            Code::Renamed => {
                "an old spelling of a word, still read: the warning names the new one (warning)"
            }
            Code::Tether => {
                "a tether whose phasing between events needs a spin change over 1 %, or lighter than its material's least mass: it breaks (warning)"
            }
            Code::CatchMiss => {
                "a catch further from its station than the tolerance: a near half-revolution arc to a station out of its plane (warning)"
            }
        }
    }
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::Code;

    #[test]
    fn regress_codes_are_unique_and_documented() {
        let mut seen = std::collections::HashSet::new();
        for c in Code::ALL {
            assert!(seen.insert(c.as_str()), "{} twice", c.as_str());
            assert!(c.as_str().starts_with("relay::"));
            assert!(!c.meaning().is_empty());
        }
        let page = include_str!("../../docs/src/reference/diagnostics.md");
        for c in Code::ALL {
            assert!(
                page.contains(&format!("`{}`", c.as_str())),
                "the book's diagnostic codes do not list {}",
                c.as_str()
            );
        }
    }
}
