//! `--deck-model` and `--rail-height`: which decoupled deck motion drives the track.

use super::CliError;
use crate::bridge::{DeckModel, DEFAULT_RAIL_HEIGHT};
use crate::track::TrackParams;
use clap::Args;

/// The deck model of a decoupled run.
#[derive(Debug, Clone, Args)]
pub struct DeckArgs {
    /// Deck motion under the track: `rail-level` (the girder also rolls with the pier top of
    /// the SDOF's cantilever shape, so the rails above it move more laterally and rise and
    /// fall; the default, which `bridge vbi-check` finds closer to the coupled train-bridge model) or
    /// `girder` (the paper's pure-lateral SDOF).
    #[arg(long, value_enum, default_value_t = DeckModel::RailLevel)]
    pub deck_model: DeckModel,
    /// Rail top above the pier top (m) for `--deck-model rail-level` [default: 1.8].
    #[arg(long)]
    pub rail_height: Option<f64>,
}

impl DeckArgs {
    /// The rail height the options give (none for the girder deck), checked.
    pub fn rail_height(&self) -> Result<Option<f64>, CliError> {
        let bad = |m: String| CliError::Run(crate::campaign::run::RunError::Invalid(m));
        match (self.deck_model, self.rail_height) {
            (DeckModel::Girder, Some(_)) => Err(bad(
                "--rail-height applies only with --deck-model rail-level".into(),
            )),
            (DeckModel::Girder, None) => Ok(None),
            (DeckModel::RailLevel, h) => {
                let h = h.unwrap_or(DEFAULT_RAIL_HEIGHT);
                if h.is_finite() && h >= 0.0 {
                    Ok(Some(h))
                } else {
                    Err(bad(format!(
                        "--rail-height {h} must be finite and not negative"
                    )))
                }
            }
        }
    }

    /// The track of a run with this deck: the default track, with the rail height as its
    /// `H_r` for the rail-level deck.
    pub fn track(&self) -> Result<TrackParams, CliError> {
        Ok(match self.rail_height()? {
            None => TrackParams::default(),
            Some(h_r) => TrackParams {
                h_r,
                ..TrackParams::default()
            },
        })
    }
}
