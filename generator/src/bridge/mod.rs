//! The decoupled bridge: equivalent lateral SDOF and absolute deck motion.
//!
//! [`sdof`] holds the decoupled method of the Japanese railway code (docs/METHOD.md section 2); a
//! full finite-element viaduct ([`fem`], docs/METHOD.md section 9) sits beside it.

pub mod deck;
pub mod fem;
pub mod sdof;

pub use sdof::{
    deck_motion, deck_motion_of, deck_motion_with_baseline, ims16, pier_top_slope,
    relative_response, table1_deck_motion, BridgeProperties, DeckModel, Equivalent, Ims16, Sdof,
    SdofError, DEFAULT_RAIL_HEIGHT, MAX_BRIDGE_FREQ_HZ,
};
