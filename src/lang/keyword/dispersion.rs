//! The words of a dispersion: where a correction burn aims.

use super::{Keyword, keyword};
use crate::engine::uncertainty::Aim;

keyword!(Aim, "aim",
    Aim::Plan => "plan", "re-aim at the planned catch point at the planned time (the default)";
    Aim::Station => "station", "re-aim at where the tracked catcher will be at the planned catch time: its estimated state flown through the events planned at it before then";
);
