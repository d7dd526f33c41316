//! The meaning of every field of every block, for hover, completion and help.

/// What a field of a block means, by the block's keyword (`thruster` for the thruster
/// block inside `set thruster` or a station's `thruster:`).
pub fn field_help(block: &str, field: &str) -> Option<&'static str> {
    FIELD_HELP
        .iter()
        .find(|(b, f, _)| *b == block && *f == field)
        .map(|(_, _, h)| *h)
}

/// Every block field with its meaning.
pub const FIELD_HELP: &[(&str, &str, &str)] = &[
    ("station", "a", "semi-major axis (a length)"),
    ("station", "e", "eccentricity (default 0)"),
    ("station", "i", "inclination (an angle, default 0)"),
    (
        "station",
        "raan",
        "right ascension of the ascending node (an angle)",
    ),
    ("station", "argp", "argument of periapsis (an angle)"),
    ("station", "nu", "true anomaly at t = 0 (an angle)"),
    (
        "station",
        "u",
        "argument of latitude at t = 0 (an angle): argp + nu",
    ),
    (
        "station",
        "mass",
        "the station's own mass, without payloads",
    ),
    (
        "station",
        "thruster",
        "this station's restore thruster { kind, isp, thrust, power, efficiency, propellant, duty }",
    ),
    (
        "station",
        "catch",
        "this station's catch envelope { radius, speed }",
    ),
    (
        "station",
        "dispersion",
        "the errors of this station's throws { throw, release }",
    ),
    (
        "station",
        "navigation",
        "what this station knows of its state { position, velocity }",
    ),
    (
        "station",
        "ballistic",
        "Cd A / m of the station alone, for drag (m^2/kg)",
    ),
    (
        "station",
        "tether",
        "a rotating tether that catches and tosses at its tip { length, mass, centroid, grapple, spin | tip_speed, sense, g_limit, material, catch }",
    ),
    (
        "tether",
        "length",
        "root to tip (a length, below 10,000 km)",
    ),
    ("tether", "mass", "the tether's own mass"),
    (
        "tether",
        "centroid",
        "its mass's centroid from the root (a length within the length; L/2 if uniform)",
    ),
    ("tether", "grapple", "the grapple's mass at the tip"),
    (
        "tether",
        "spin",
        "the spin rate before any event (rad/s or deg/s)",
    ),
    (
        "tether",
        "tip_speed",
        "the tip's speed about the centre of mass before any event, for `spin` (a speed)",
    ),
    (
        "tether",
        "sense",
        "prograde (with the orbit, the default) | retrograde",
    ),
    (
        "tether",
        "g_limit",
        "the largest tip acceleration allowed (in g)",
    ),
    (
        "tether",
        "spin_power",
        "the power of the motor that restores its spin and rephases it between events (W or kW)",
    ),
    (
        "tether",
        "material",
        "what it is made of { strength, density, safety }: its least mass",
    ),
    (
        "tether",
        "catch",
        "the grapple's catch envelope { radius, speed } (default `set catch`'s, or 10 m and 0.5 m/s)",
    ),
    (
        "network",
        "spacing",
        "how the stations are spaced: radius | energy | dv",
    ),
    ("network", "first", "the first station's semi-major axis"),
    (
        "network",
        "last",
        "the last station's semi-major axis (radius and energy spacing)",
    ),
    ("network", "count", "how many stations: NAME1 .. NAMEcount"),
    (
        "network",
        "dv",
        "the departure delta-v between neighbours (dv spacing)",
    ),
    ("network", "mass", "each station's mass"),
    (
        "network",
        "ballistic",
        "each station's Cd A / m, for drag (m^2/kg; one, or a list)",
    ),
    (
        "network",
        "u",
        "each station's argument of latitude at t = 0",
    ),
    ("network", "i", "each station's inclination"),
    (
        "network",
        "raan",
        "each station's right ascension of the ascending node",
    ),
    (
        "network",
        "thruster",
        "the stations' restore thruster { kind, isp, thrust, power, efficiency, propellant, duty }",
    ),
    ("payload", "mass", "the payload's mass"),
    ("payload", "at", "the station the payload is on at t = 0"),
    (
        "payload",
        "navigation",
        "what this payload knows of its state { position, velocity }",
    ),
    (
        "payload",
        "orbit",
        "its own orbit at t = 0, free until a tether catches it { a, e, i, raan, argp, nu }",
    ),
    ("orbit", "a", "semi-major axis (a length)"),
    ("orbit", "e", "eccentricity (default 0)"),
    ("orbit", "i", "inclination (an angle, default 0)"),
    (
        "orbit",
        "raan",
        "right ascension of the ascending node (an angle)",
    ),
    ("orbit", "argp", "argument of periapsis (an angle)"),
    ("orbit", "nu", "true anomaly at t = 0 (an angle)"),
    (
        "orbit",
        "u",
        "argument of latitude at t = 0 (an angle): argp + nu",
    ),
    (
        "payload",
        "ballistic",
        "Cd A / m of the payload, for drag (m^2/kg)",
    ),
    ("traffic", "raise", "payloads raised per cycle"),
    ("traffic", "descend", "payloads lowered per cycle"),
    ("traffic", "mass", "each payload's mass"),
    ("traffic", "from", "the lowest station of the route"),
    ("traffic", "to", "the highest station of the route"),
    (
        "traffic",
        "via",
        "the stations between, when not every one is a hop",
    ),
    ("traffic", "up", "the stations a raised payload visits"),
    ("traffic", "down", "the stations a lowered payload visits"),
    ("traffic", "every", "the time between cycles: a campaign"),
    ("traffic", "cycles", "how many cycles the campaign runs"),
    (
        "traffic",
        "vrel",
        "each throw's speed relative to its station (its tof is solved)",
    ),
    ("optimize", "method", "the global search: de | ga | cmaes"),
    (
        "optimize",
        "population",
        "the population of each generation",
    ),
    ("optimize", "generations", "the generation budget"),
    (
        "optimize",
        "stall",
        "generations without improvement before stopping",
    ),
    (
        "optimize",
        "margin",
        "how far each free time may move, as a share of it",
    ),
    ("optimize", "tof_range", "the range a free tof may take"),
    (
        "optimize",
        "seed",
        "the random seed: the same seed, the same result",
    ),
    ("optimize", "evaluations", "the evaluation budget"),
    ("optimize", "free", "which times the search may move"),
    (
        "optimize",
        "refine",
        "a local Gauss-Newton refinement after the search (true | false)",
    ),
    ("optimize", "max_time", "the longest mission time allowed"),
    (
        "optimize",
        "vary",
        "the stations whose orbits a network design may move",
    ),
    ("optimize", "range", "how far a varied station's a may move"),
    (
        "optimize",
        "masses",
        "the stations whose masses a network design may change",
    ),
    ("optimize", "mass_range", "how far a varied mass may move"),
    ("optimize", "objective", "what a network design minimizes"),
    (
        "maintain",
        "when",
        "when to restore: never | every_cycle | deviation",
    ),
    (
        "maintain",
        "threshold",
        "the deviation of a, rp or ra that triggers a restore",
    ),
    ("maintain", "stations", "the stations maintained"),
    (
        "maintain",
        "burns",
        "how restores are flown: impulsive | finite (thrust arcs)",
    ),
    (
        "thruster",
        "kind",
        "electric (isp, thrust) | electrodynamic (power, efficiency)",
    ),
    ("thruster", "isp", "specific impulse (a time)"),
    ("thruster", "thrust", "thrust (a force: N or mN)"),
    (
        "thruster",
        "propellant",
        "the tank: restores past it are refused",
    ),
    (
        "thruster",
        "power",
        "an electrodynamic tether's electric power (W or kW)",
    ),
    (
        "thruster",
        "efficiency",
        "an electrodynamic tether's thrust per power (uN/W; 33.5 uN/W is typical)",
    ),
    (
        "thruster",
        "duty",
        "the share of each orbit it thrusts, centred on the apse (default 33 %, at most 50 %)",
    ),
    (
        "snapshot",
        "rtol",
        "the relative tolerance of the snapshot's numbers (default 1e-9)",
    ),
    (
        "snapshot",
        "atol",
        "the absolute tolerance, in each quantity's own units (default 0)",
    ),
    (
        "dispersion",
        "throw",
        "1-sigma velocity error of a throw per R, S, W axis (a speed, or a list of three)",
    ),
    (
        "dispersion",
        "release",
        "1-sigma release-timing error of a throw (a time)",
    ),
    (
        "dispersion",
        "spin",
        "1-sigma spin error of a tether at a toss: a ratio of the spin (`1e-5`, `0.001 %`) or a rate (`2e-7 rad/s`)",
    ),
    (
        "dispersion",
        "phase",
        "1-sigma error of a tether arm's phase at a toss (an angle)",
    ),
    (
        "dispersion",
        "arm",
        "1-sigma error of a tether arm's length at a toss (a length)",
    ),
    (
        "catch",
        "radius",
        "how far from the station a payload may be caught (a length)",
    ),
    (
        "catch",
        "speed",
        "how far from the planned relative velocity it may be (a speed)",
    ),
    (
        "correct",
        "at",
        "when each payload burns, as shares of its flight (50 %, or a list)",
    ),
    (
        "correct",
        "before",
        "burns this long before each catch (a time, or a list)",
    ),
    (
        "correct",
        "aim",
        "where the burns aim: plan (the planned catch point) or station (the tracked catcher)",
    ),
    (
        "correct",
        "error",
        "1-sigma execution error of each burn: a speed per axis, or { magnitude, fixed, pointing }",
    ),
    (
        "error",
        "magnitude",
        "1-sigma error of a burn's size, a share of it (0.1 %)",
    ),
    (
        "error",
        "fixed",
        "1-sigma error per axis whatever the burn (a speed)",
    ),
    (
        "error",
        "pointing",
        "1-sigma error of a burn's direction, both ways across it (an angle: 1 mrad)",
    ),
    (
        "corrections",
        "pickup",
        "the mission's pickup to reach with the corrections (a share: 99 %)",
    ),
    (
        "corrections",
        "burns",
        "the most burns a flight may have (1 to 4, default 2)",
    ),
    (
        "navigation",
        "position",
        "1-sigma knowledge of a body's position per R, S, W axis (a length)",
    ),
    (
        "navigation",
        "velocity",
        "1-sigma knowledge of its velocity per R, S, W axis (a speed)",
    ),
    ("zonal", "j3", "J3 (EGM2008: -2.53241051856772e-6)"),
    ("zonal", "j4", "J4 (EGM2008: -1.61989759991697e-6)"),
    ("zonal", "j5", "J5 (EGM2008: -2.27753590730836e-7)"),
    ("zonal", "j6", "J6 (EGM2008: 5.40666576283813e-7)"),
    ("zonal", "j7", "J7 (EGM2008: -3.52360905258917e-7)"),
    ("zonal", "j8", "J8 (EGM2008: -2.04798088590990e-7)"),
    ("drag", "rho0", "the density at h0 (kg/m^3)"),
    ("drag", "h0", "the layer's reference height (a length)"),
    (
        "drag",
        "scale",
        "the scale height H: rho0 exp(-(h - h0) / H)",
    ),
    (
        "material",
        "strength",
        "the tether material's ultimate tensile strength (MPa or GPa)",
    ),
    ("material", "density", "its density (kg/m^3)"),
    (
        "material",
        "safety",
        "the safety factor on its strength (at least 1; default 2)",
    ),
];

/// The blocks with fields, in order.
pub const BLOCKS: &[&str] = &[
    "station",
    "network",
    "payload",
    "traffic",
    "optimize",
    "maintain",
    "thruster",
    "snapshot",
    "dispersion",
    "catch",
    "correct",
    "error",
    "navigation",
    "corrections",
    "zonal",
    "drag",
    "material",
    "tether",
    "orbit",
];

/// The fields of block `block`, in order.
pub fn block_fields(block: &str) -> Vec<&'static str> {
    FIELD_HELP
        .iter()
        .filter(|(b, _, _)| *b == block)
        .map(|(_, f, _)| *f)
        .collect()
}
