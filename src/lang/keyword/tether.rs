//! The words of a tether: its spin's sense and the phases of its swing.

use super::{Keyword, keyword};

/// Which way a tether spins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// With the orbit.
    Prograde,
    /// Against it.
    Retrograde,
}

keyword!(Sense, "spin sense",
    Sense::Prograde => "prograde", "the tether spins with the orbit (the default): the tip moves forward at the top of its swing";
    Sense::Retrograde => "retrograde", "the tether spins against the orbit: the tip moves backward at the top of its swing";
);

/// Where on its swing a tether's tip is at a catch or toss.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwingPhase {
    /// Straight up from the centre of mass.
    Top,
    /// Straight down.
    Bottom,
}

keyword!(SwingPhase, "phase",
    SwingPhase::Top => "top", "the tip straight up from the centre of mass (a toss's default): a prograde tip moves forward there, adding its speed";
    SwingPhase::Bottom => "bottom", "the tip straight down (a catch's default): a prograde tip moves backward there, meeting a slower, lower payload";
);
