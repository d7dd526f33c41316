//! Keeping a network on its design orbits: campaigns of cycles, the maintenance burns in
//! their quiet windows, what restoring a station costs, and finite restores by thrust.

pub mod campaign;
pub mod cycles;
mod finite;
mod flight;
pub mod maintain;
pub mod restore;
mod shooting;
