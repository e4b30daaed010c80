//! polydem: a polydisperse Eulerian–Lagrangian (CFD-DEM) research engine built around
//! multi-grid neighbor search.
//!
//! The engine is organised as explicit state plus stages (see `docs/ARCHITECTURE.md`):
//! a validated [`scene::Scene`] builds a [`sim::Simulation`], whose `step` runs the
//! neighbor, contact and integration stages, each timed.

pub mod accuracy;
pub mod atomic_file;
pub mod bench;
pub mod bucket;
pub mod calibrate;
pub mod checkpoint;
pub mod chunks;
pub mod codec;
pub mod config;
pub mod contact;
pub mod controller;
pub mod csv;
pub mod domain;
pub mod error;
pub mod gas;
pub mod guard;
pub mod hash;
pub mod integrate;
pub mod io;
pub mod material;
pub mod neighbor;
pub mod particles;
pub mod prescribed;
pub mod probe;
pub mod progress;
pub mod replicates;
pub mod run;
pub mod scene;
pub mod sim;
pub mod stats;
pub mod team;
pub mod timers;
pub mod timestep;
pub mod wall;

pub use glam::DVec3;
