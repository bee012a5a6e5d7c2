//! Derailment fragility of vehicles on railway bridges under earthquakes (Jin & Liu 2022):
//! the std side that runs the campaign and bakes the tables.
//!
//! The modules follow the data flow, each using only those listed before it
//! (`ARCHITECTURE.md`; the layering is checked by a test):
//!
//! * foundations: [`units`] (constants, number display), [`files`] (the readers' file error),
//!   [`grid`] (uniform-grid lookup), [`real`] (one formula on `f64` and on four lanes),
//!   [`integrate`] (the Zhai explicit integrator), [`plots`] (SVG charts), [`wheel_rail`] (the
//!   frame conventions and the vehicle-contact interface);
//! * ground motion: [`spectra`] (intensity measures of sampled motions), [`records`] (readers
//!   and the built-in suite);
//! * the structure under the train: [`bridge`] (decoupled SDOF or FE viaduct, the deck's
//!   motion), [`track`] (moving rail oscillators, irregularity);
//! * the train: [`contact`] (wheel and rail profiles, nonlinear contact), [`vehicle`] (the
//!   31-DOF car, its simulation and the derailment criteria), [`vbi`] (coupled train-bridge);
//! * statistics and the campaign: [`fragility`] (lognormal fits), [`campaign`] (IDA per
//!   record and frequency, checkpoints, shards, reports, the baked table);
//! * [`products`] (assess, verify, sensitivity, replay, decode) and the [`cli`].

// One declaration per group: the order is the layering (rustfmt sorts within a group).
pub mod units;

pub mod files;

pub mod grid;

pub mod real;

pub mod integrate;

pub mod plots;

pub mod wheel_rail;

pub mod spectra;

pub mod records;

pub mod bridge;

pub mod track;

pub mod contact;

pub mod vehicle;

pub mod vbi;

pub mod fragility;

pub mod campaign;

pub mod products;

pub mod cli;
