//! Derailment fragility of vehicles on railway bridges under earthquakes (Jin & Liu 2022):
//! the std side that runs the campaign and bakes the tables.
//!
//! Data flow: [`records`] (ground motions) -> [`bridge`] (decoupled SDOF, absolute deck motion)
//! -> [`track`] (moving rail oscillators) + [`vehicle`] (31-DOF car) + [`contact`] (nonlinear
//! wheel-rail contact) integrated by [`integrate`] (Zhai) -> [`spectra`] (intensity measures).

pub mod assess;
pub mod bake;
pub mod bridge;
pub mod campaign;
pub mod campaign_plots;
pub mod checkpoint;
pub mod cli;
pub mod config;
pub mod contact;
pub mod criteria;
pub mod decode;
pub mod fragility;
pub mod ida;
pub mod integrate;
pub mod irregularity;
pub mod motion;
pub mod plots;
/// What the evaluator delivers to its users (the SeedLink gateway).
pub mod products;
pub mod records;
pub mod replay;
pub mod report;
pub mod runner;
pub mod sensitivity;
pub mod spectra;
pub mod stats;
pub mod track;
pub mod vbi;
pub mod vehicle;
pub mod verify;
pub mod wheel_rail;
