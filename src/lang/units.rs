//! Physical dimensions and units: parsing unit text, converting to km, s, kg, rad.

use std::fmt;

/// Exponents of length, time, mass and angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dim {
    /// Length exponent.
    pub l: i8,
    /// Time exponent.
    pub t: i8,
    /// Mass exponent.
    pub m: i8,
    /// Angle exponent.
    pub a: i8,
}

impl Dim {
    /// No dimension (plain numbers, ratios).
    pub const NONE: Dim = Dim {
        l: 0,
        t: 0,
        m: 0,
        a: 0,
    };
    /// Length.
    pub const LENGTH: Dim = Dim {
        l: 1,
        t: 0,
        m: 0,
        a: 0,
    };
    /// Time.
    pub const TIME: Dim = Dim {
        l: 0,
        t: 1,
        m: 0,
        a: 0,
    };
    /// Mass.
    pub const MASS: Dim = Dim {
        l: 0,
        t: 0,
        m: 1,
        a: 0,
    };
    /// Angle.
    pub const ANGLE: Dim = Dim {
        l: 0,
        t: 0,
        m: 0,
        a: 1,
    };
    /// Speed.
    pub const SPEED: Dim = Dim {
        l: 1,
        t: -1,
        m: 0,
        a: 0,
    };
    /// Force.
    pub const FORCE: Dim = Dim {
        l: 1,
        t: -2,
        m: 1,
        a: 0,
    };
    /// Gravitational parameter.
    pub const MU: Dim = Dim {
        l: 3,
        t: -2,
        m: 0,
        a: 0,
    };
    /// Density (kg/m^3).
    pub const DENSITY: Dim = Dim {
        l: -3,
        t: 0,
        m: 1,
        a: 0,
    };
    /// Power (W).
    pub const POWER: Dim = Dim {
        l: 2,
        t: -3,
        m: 1,
        a: 0,
    };
    /// Thrust per power (uN/W): an electrodynamic tether's efficiency.
    pub const THRUST_PER_POWER: Dim = Dim {
        l: -1,
        t: 1,
        m: 0,
        a: 0,
    };
    /// Pressure or strength (Pa): force per area.
    pub const PRESSURE: Dim = Dim {
        l: -1,
        t: -2,
        m: 1,
        a: 0,
    };
    /// Acceleration (km/s^2; `g`, the standard gravity).
    pub const ACCEL: Dim = Dim {
        l: 1,
        t: -2,
        m: 0,
        a: 0,
    };
    /// Ballistic coefficient, area per mass (m^2/kg).
    pub const BALLISTIC: Dim = Dim {
        l: 2,
        t: 0,
        m: -1,
        a: 0,
    };

    /// Product of dimensions.
    pub fn times(self, o: Dim) -> Dim {
        Dim {
            l: self.l + o.l,
            t: self.t + o.t,
            m: self.m + o.m,
            a: self.a + o.a,
        }
    }

    /// Quotient of dimensions.
    pub fn per(self, o: Dim) -> Dim {
        Dim {
            l: self.l - o.l,
            t: self.t - o.t,
            m: self.m - o.m,
            a: self.a - o.a,
        }
    }

    fn pow(self, p: i8) -> Dim {
        Dim {
            l: self.l * p,
            t: self.t * p,
            m: self.m * p,
            a: self.a * p,
        }
    }

    /// A human name and an example of an accepted unit.
    pub fn describe(self) -> (&'static str, &'static str) {
        match self {
            Dim::NONE => ("a plain number", "12"),
            Dim::LENGTH => ("a length", "km, m or mm"),
            Dim::TIME => ("a time", "s, min, h or day"),
            Dim::MASS => ("a mass", "kg or t"),
            Dim::ANGLE => ("an angle", "deg or rad"),
            Dim::SPEED => ("a speed", "km/s or m/s"),
            Dim::MU => ("a gravitational parameter", "km^3/s^2"),
            Dim::FORCE => ("a force", "N or mN"),
            Dim::DENSITY => ("a density", "kg/m^3"),
            Dim::BALLISTIC => ("a ballistic coefficient", "m^2/kg"),
            Dim::PRESSURE => ("a strength", "MPa or GPa"),
            Dim::POWER => ("a power", "W or kW"),
            Dim::THRUST_PER_POWER => ("a thrust per power", "uN/W"),
            Dim::ACCEL => ("an acceleration", "g or m/s^2"),
            _ if self == Dim::ANGLE.per(Dim::TIME) => ("a spin rate", "rad/s or deg/s"),
            _ => ("a quantity", "km, s, kg, deg"),
        }
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (name, _) = self.describe();
        if name != "a quantity" {
            return f.write_str(name);
        }
        // Any other combination is shown in base units, such as `km^3/s`.
        let part = |sym: &str, p: i8| match p.abs() {
            1 => sym.to_string(),
            n => format!("{sym}^{n}"),
        };
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (sym, p) in [
            ("km", self.l),
            ("kg", self.m),
            ("rad", self.a),
            ("s", self.t),
        ] {
            if p > 0 {
                num.push(part(sym, p));
            } else if p < 0 {
                den.push(part(sym, p));
            }
        }
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join(" ")
        };
        if den.is_empty() {
            write!(f, "{num}")
        } else {
            write!(f, "{num}/{}", den.join(" "))
        }
    }
}

/// The unit words relay knows, with their factor to km, s, kg or rad.
pub const UNITS: &[(&str, f64, Dim)] = &[
    ("mm", 1e-6, Dim::LENGTH),
    ("m", 1e-3, Dim::LENGTH),
    ("km", 1.0, Dim::LENGTH),
    ("ms", 1e-3, Dim::TIME),
    ("s", 1.0, Dim::TIME),
    ("min", 60.0, Dim::TIME),
    ("h", 3600.0, Dim::TIME),
    ("day", 86400.0, Dim::TIME),
    ("deg", std::f64::consts::PI / 180.0, Dim::ANGLE),
    ("rad", 1.0, Dim::ANGLE),
    ("mrad", 1e-3, Dim::ANGLE),
    ("urad", 1e-6, Dim::ANGLE),
    ("kg", 1.0, Dim::MASS),
    ("t", 1000.0, Dim::MASS),
    // 1 N = 1 kg m/s^2 = 1e-3 kg km/s^2.
    ("N", 1e-3, Dim::FORCE),
    ("mN", 1e-6, Dim::FORCE),
    ("uN", 1e-9, Dim::FORCE),
    // 1 W = 1 kg m^2/s^3 = 1e-6 kg km^2/s^3.
    ("W", 1e-6, Dim::POWER),
    ("kW", 1e-3, Dim::POWER),
    // 1 Pa = 1 kg/(m s^2) = 1e3 kg/(km s^2).
    ("Pa", 1e3, Dim::PRESSURE),
    ("kPa", 1e6, Dim::PRESSURE),
    ("MPa", 1e9, Dim::PRESSURE),
    ("GPa", 1e12, Dim::PRESSURE),
    // The standard gravity, 9.80665 m/s^2 (a tether tip's acceleration).
    ("g", 9.80665e-3, Dim::ACCEL),
];

fn atom(text: &str) -> Result<(f64, Dim), String> {
    let (name, power) = match text.split_once('^') {
        Some((n, p)) => (
            n,
            p.parse::<i8>()
                .map_err(|_| format!("bad exponent in `{text}`"))?,
        ),
        None => (text, 1),
    };
    let (_, f, d) = UNITS
        .iter()
        .find(|(n, _, _)| *n == name)
        .ok_or_else(|| format!("unknown unit `{name}`"))?;
    Ok((f.powi(power as i32), d.pow(power)))
}

/// Parses a unit such as `km`, `km/s`, `km^3/s^2` or `%` into (factor, dimension).
pub fn parse_unit(text: &str) -> Result<(f64, Dim), String> {
    if text == "%" {
        return Ok((0.01, Dim::NONE));
    }
    match text.split_once('/') {
        Some((num, den)) => {
            let (fa, da) = atom(num)?;
            let (fb, db) = atom(den)?;
            Ok((fa / fb, da.per(db)))
        }
        None => atom(text),
    }
}

/// What a unit is, for hovers and completion: `km: kilometre, a length (1000 m)`.
pub fn unit_help(unit: &str) -> Option<String> {
    let (name, what) = match unit {
        "mm" => ("millimetre", "a length, 1e-3 m"),
        "m" => ("metre", "a length"),
        "km" => ("kilometre", "a length, 1000 m"),
        "ms" => ("millisecond", "a time, 1e-3 s"),
        "s" => ("second", "a time"),
        "min" => ("minute", "a time, 60 s"),
        "h" => ("hour", "a time, 3600 s"),
        "day" => ("day", "a time, 86400 s"),
        "deg" => ("degree", "an angle, pi/180 rad"),
        "rad" => ("radian", "an angle"),
        "mrad" => (
            "milliradian",
            "an angle, 1e-3 rad (a burn's pointing error)",
        ),
        "urad" => ("microradian", "an angle, 1e-6 rad"),
        "kg" => ("kilogram", "a mass"),
        "t" => ("tonne", "a mass, 1000 kg"),
        "N" => ("newton", "a force, 1 kg m/s^2"),
        "mN" => ("millinewton", "a force, 1e-3 N"),
        "uN" => ("micronewton", "a force, 1e-6 N"),
        "W" => ("watt", "a power, 1 kg m^2/s^3"),
        "kW" => ("kilowatt", "a power, 1000 W"),
        "Pa" => ("pascal", "a strength, 1 N/m^2"),
        "kPa" => ("kilopascal", "a strength, 1000 Pa"),
        "MPa" => ("megapascal", "a strength, 1e6 Pa"),
        "GPa" => ("gigapascal", "a strength, 1e9 Pa"),
        "g" => ("standard gravity", "an acceleration, 9.80665 m/s^2"),
        "m/s^2" => ("metre per second squared", "an acceleration"),
        "rad/s" => ("radian per second", "a spin rate"),
        "uN/W" => (
            "micronewton per watt",
            "an electrodynamic tether's thrust per power",
        ),
        "mm/s" => ("millimetre per second", "a speed, 1e-3 m/s"),
        "m/s" => ("metre per second", "a speed"),
        "km/s" => ("kilometre per second", "a speed, 1000 m/s"),
        "km^3/s^2" => (
            "cubic kilometre per second squared",
            "a gravitational parameter",
        ),
        "%" => ("percent", "a share, 0.01"),
        "kg/m^3" => ("kilogram per cubic metre", "a density"),
        "m^2/kg" => (
            "square metre per kilogram",
            "a ballistic coefficient (Cd A / m)",
        ),
        _ => return None,
    };
    Some(format!("{unit}: {name}, {what}"))
}

/// All unit spellings, for completion and help.
pub fn unit_names() -> Vec<&'static str> {
    let mut v: Vec<&str> = UNITS.iter().map(|u| u.0).collect();
    v.extend([
        "mm/s", "m/s", "km/s", "km^3/s^2", "kg/m^3", "m^2/kg", "uN/W", "%",
    ]);
    v
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_unit_has_its_help() {
        for u in super::unit_names() {
            assert!(super::unit_help(u).is_some(), "{u}");
        }
    }
}
