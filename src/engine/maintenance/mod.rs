//! Keeping a network on its design orbits: campaigns of cycles, the maintenance burns in
//! their quiet windows, what restoring a station costs, and finite restores by thrust.

/// Campaigns.
pub mod campaign;
/// A campaign's cycles as they are solved.
pub mod cycles;
mod finite;
mod flight;
/// Maintenance burns of a campaign.
pub mod maintain;
mod repeat;
/// What it costs to put the network back.
pub mod restore;
mod shooting;
/// A tether's spin kept: its restore after the mission and its rephasings.
pub mod spin;
