//! `generator bridge modes`: natural modes of the finite-element viaduct.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::{emit, CliError};
use crate::bridge::fem::{modes, FemBridge, FemConfig, FemError, Mode, ModeClass};
use crate::bridge::BridgeProperties;
use crate::vbi::VbiError;

/// Geometry and meshing of the viaduct (defaults: the paper's 60 spans of Table 1).
#[derive(Debug, Clone, Copy, Args)]
pub struct FemArgs {
    /// Number of 32 m spans.
    #[arg(long, default_value_t = 60)]
    pub spans: usize,
    /// Pier height (m); about 20 m gives the 2.9 Hz bridge.
    #[arg(long, default_value_t = 20.0)]
    pub pier_height: f64,
    /// Girder beam elements per span.
    #[arg(long, default_value_t = 8)]
    pub elements_per_span: usize,
    /// Beam elements per pier.
    #[arg(long, default_value_t = 4)]
    pub pier_elements: usize,
    /// Bridge damping ratio (Rayleigh).
    #[arg(
        long = "bridge-zeta",
        value_name = "BRIDGE_ZETA",
        alias = "zeta",
        default_value_t = 0.05
    )]
    pub zeta: f64,
}

impl FemArgs {
    /// The configuration (Table 1 sections).
    pub fn config(&self) -> FemConfig {
        let mut c = FemConfig::table1(self.pier_height).with_spans(self.spans);
        c.elements_per_span = self.elements_per_span;
        c.pier_elements = self.pier_elements;
        c.zeta = self.zeta;
        c
    }

    /// The assembled bridge.
    pub fn build(&self) -> Result<FemBridge, CliError> {
        FemBridge::new(&self.config()).map_err(|e| CliError::Vbi(VbiError::Bridge(e)))
    }
}

/// Arguments of `generator bridge modes`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  generator bridge modes --pier-height 20 --count 4\n  \
generator bridge modes --spans 5 --count 10 --csv modes.csv\n\n\
Out-of-plane (lateral, torsion) and in-plane (longitudinal, vertical) modes are computed \
separately (the viaduct is symmetric about its centre-line plane). The lowest out-of-plane mode \
is the lowest lateral mode; it is compared with the decoupled SDOF estimate."
)]
pub struct BridgeModesArgs {
    /// The viaduct.
    #[command(flatten)]
    pub fem: FemArgs,
    /// Modes per class.
    #[arg(
        long = "count",
        value_name = "COUNT",
        alias = "modes",
        default_value_t = 4
    )]
    pub modes: usize,
    /// Also write the modes as CSV here (`-`: standard output).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
}

fn fem(e: FemError) -> CliError {
    CliError::Vbi(VbiError::Bridge(e))
}

/// Runs the modal analysis and prints the table.
pub fn run(a: BridgeModesArgs) -> Result<(), CliError> {
    let b = a.fem.build()?;
    let t0 = std::time::Instant::now();
    let oop = modes::modes(&b, a.modes, ModeClass::OutOfPlane).map_err(fem)?;
    let inp = modes::modes(&b, a.modes, ModeClass::InPlane).map_err(fem)?;
    let wall = t0.elapsed().as_secs_f64();
    let sdof = BridgeProperties::table1()
        .equivalent(a.fem.pier_height)
        .sdof
        .freq_hz;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "viaduct: {} spans x {} m, pier {} m, {} equations, half-bandwidth {}, modes in {:.2} s",
        a.fem.spans,
        b.config.span_length,
        a.fem.pier_height,
        b.n_dofs(),
        b.bandwidth(),
        wall
    );
    let _ = writeln!(
        out,
        "class         mode  freq_Hz   mass_x   mass_y   mass_z"
    );
    let mut csv =
        String::from("class,mode,freq_hz,mass_fraction_x,mass_fraction_y,mass_fraction_z\n");
    for (name, list) in [("out-of-plane", &oop), ("in-plane", &inp)] {
        for (i, m) in list.iter().enumerate() {
            let f = m.mass_fraction;
            let _ = writeln!(
                out,
                "{name:<13} {:>4}  {:>7.4}  {:>7.4}  {:>7.4}  {:>7.4}",
                i + 1,
                m.freq_hz,
                f[0],
                f[1],
                f[2]
            );
            let _ = writeln!(
                csv,
                "{name},{},{:.6},{:.6},{:.6},{:.6}",
                i + 1,
                m.freq_hz,
                f[0],
                f[1],
                f[2]
            );
        }
    }
    let lat: Option<&Mode> = oop.first();
    if let Some(m) = lat {
        let _ = writeln!(
            out,
            "lowest lateral frequency: {:.4} Hz (decoupled SDOF estimate {:.4} Hz, {:+.2} %)",
            m.freq_hz,
            sdof,
            100.0 * (m.freq_hz / sdof - 1.0)
        );
        let _ = writeln!(
            out,
            "first vertical bending of a span (formula): {:.4} Hz",
            b.span_vertical_frequency()
        );
    }
    if let Some(p) = &a.csv {
        emit(Some(p), &csv)?;
    }
    emit(None, &out)
}
