//! Named vehicle parameter sets (data, not code): `crh380a` (default), `crh380a-v6` and
//! `zhai-passenger`,
//! embedded from `generator/data/vehicles/*.json`, or read from a user's JSON file.
//!
//! Units: kg, kg m², m (heights above the rail top, spans from the body centre line), N/m,
//! N s/m, N m/rad. Stiffnesses and dampers are per element: primary per axle box, secondary
//! per side per bogie, yaw damper per side per bogie, stopper per bogie.

use super::VehicleError;
use std::path::Path;

/// Maximum number of knees of a damper curve (the element loop's fixed-size tables).
pub const MAX_KNEES: usize = 6;

/// Mass and principal inertias of a rigid body (kg, kg m²) and its CG height above the rail
/// top (m; ignored for wheelsets, whose centre is at the contact's nominal radius).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyParams {
    /// Mass (kg).
    pub mass: f64,
    /// Roll inertia J_x (kg m²).
    pub jx: f64,
    /// Pitch (spin for a wheelset) inertia J_y (kg m²).
    pub jy: f64,
    /// Yaw inertia J_z (kg m²).
    pub jz: f64,
    /// CG height above the rail top (m).
    #[serde(default)]
    pub height: f64,
}

/// Geometry of the car (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Geometry {
    /// Half distance between bogie centres l_c (m).
    pub half_bogie_distance: f64,
    /// Half wheelbase l_t (m).
    pub half_wheelbase: f64,
    /// Half lateral span of the primary springs b_p (m).
    pub primary_half_span: f64,
    /// Half lateral span of the secondary (air) springs b_s (m).
    pub secondary_half_span: f64,
    /// Height of the secondary suspension's force point above the rail (m).
    pub secondary_height: f64,
    /// Height of the lateral stopper above the rail (m).
    pub stopper_height: f64,
    /// Half lateral span of the yaw dampers (m).
    pub yaw_damper_half_span: f64,
    /// Height of the yaw dampers above the rail (m).
    pub yaw_damper_height: f64,
}

/// Piecewise-linear damper force-velocity law, odd in the velocity: knees `(v_i, F_i)` with
/// increasing `v_i > 0`, then `slope` (N s/m) beyond the last knee (from the origin if none).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct DamperCurve {
    /// Knees `[v (m/s), F (N)]`, increasing.
    #[serde(default)]
    pub knees: Vec<[f64; 2]>,
    /// Slope after the last knee (N s/m).
    pub slope: f64,
}

impl DamperCurve {
    /// A linear damper `F = c v`.
    pub fn linear(c: f64) -> Self {
        Self {
            knees: Vec::new(),
            slope: c,
        }
    }

    /// Slope at zero velocity (N s/m): the linearised damping.
    pub fn initial_slope(&self) -> f64 {
        match self.knees.first() {
            Some(&[v, f]) => f / v,
            None => self.slope,
        }
    }

    /// True when the law is identically zero.
    pub fn is_zero(&self) -> bool {
        self.knees.is_empty() && self.slope == 0.0
    }
}

/// Primary suspension per axle box.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Primary {
    /// Longitudinal stiffness (N/m).
    pub kx: f64,
    /// Lateral stiffness (N/m).
    pub ky: f64,
    /// Vertical stiffness (N/m).
    pub kz: f64,
    /// Longitudinal damper.
    #[serde(default)]
    pub cx: DamperCurve,
    /// Lateral damper.
    #[serde(default)]
    pub cy: DamperCurve,
    /// Vertical damper.
    #[serde(default)]
    pub cz: DamperCurve,
    /// Vertical damper with a series stiffness (a damper and its rubber end bushes), in
    /// parallel with `cz`, if fitted.
    #[serde(default)]
    pub cz_series: Option<SeriesDamper>,
}

/// Secondary suspension per side per bogie.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Secondary {
    /// Longitudinal stiffness (N/m).
    pub kx: f64,
    /// Lateral stiffness (N/m).
    pub ky: f64,
    /// Vertical stiffness (N/m).
    pub kz: f64,
    /// Lateral damper.
    #[serde(default)]
    pub cy: DamperCurve,
    /// Vertical damper.
    #[serde(default)]
    pub cz: DamperCurve,
    /// Lateral damper with a series stiffness, in parallel with `cy`, if fitted.
    #[serde(default)]
    pub cy_series: Option<SeriesDamper>,
}

/// A damper in series with a spring (Maxwell element): a yaw damper, or any damper whose end
/// bushes the source gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeriesDamper {
    /// Damper force-velocity law.
    pub damper: DamperCurve,
    /// Series stiffness (N/m).
    pub k_series: f64,
}

/// The yaw damper is a [`SeriesDamper`].
pub type YawDamper = SeriesDamper;

/// Lateral stopper between bogie frame and car body: free gap, then a spring, linear or
/// progressive.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stopper {
    /// Free gap (m).
    pub gap: f64,
    /// Stiffness beyond the gap (N/m), or beyond the last point of `curve`.
    pub k: f64,
    /// Progressive law: points `[deflection beyond the gap (m), force (N)]`, increasing; empty
    /// for a linear stopper.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub curve: Vec<[f64; 2]>,
}

/// A complete vehicle parameter set.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Vehicle {
    /// Set name, e.g. `crh380a`.
    pub name: String,
    /// Source and choices.
    #[serde(default)]
    pub description: String,
    /// Car body.
    pub car: BodyParams,
    /// Bogie frame (each of two).
    pub frame: BodyParams,
    /// Wheelset (each of four).
    pub wheelset: BodyParams,
    /// Geometry.
    pub geometry: Geometry,
    /// Primary suspension per axle box.
    pub primary: Primary,
    /// Secondary suspension per side per bogie.
    pub secondary: Secondary,
    /// Yaw damper per side per bogie, if fitted.
    #[serde(default)]
    pub yaw_damper: Option<YawDamper>,
    /// Lateral stopper per bogie.
    pub stopper: Stopper,
    /// Anti-roll bar stiffness per bogie (N m/rad), 0 if none.
    #[serde(default)]
    pub anti_roll: f64,
}

/// Names of the embedded parameter sets.
pub const SET_NAMES: [&str; 3] = ["crh380a", "crh380a-v6", "zhai-passenger"];

const CRH380A: &str = include_str!("../../data/vehicles/crh380a.json");
const CRH380A_V6: &str = include_str!("../../data/vehicles/crh380a-v6.json");
const ZHAI: &str = include_str!("../../data/vehicles/zhai-passenger.json");

impl Vehicle {
    /// An embedded set by name (`crh380a`, `crh380a-v6`, `zhai-passenger`).
    pub fn from_set(name: &str) -> Result<Self, VehicleError> {
        let text = match name {
            "crh380a" => CRH380A,
            "crh380a-v6" => CRH380A_V6,
            "zhai-passenger" => ZHAI,
            _ => {
                return Err(VehicleError::UnknownSet {
                    name: name.to_string(),
                })
            }
        };
        Self::from_json(text, name)
    }

    /// What a command's `--vehicle` names: a JSON file if the name ends in `.json` or names a
    /// file, else an embedded set ([`Vehicle::from_set`]).
    pub fn load(name_or_path: &str) -> Result<Self, VehicleError> {
        let p = Path::new(name_or_path);
        if p.extension().is_some_and(|e| e == "json") || p.is_file() {
            Self::from_file(p)
        } else {
            Self::from_set(name_or_path)
        }
    }

    /// The default set, `crh380a`.
    pub fn default_set() -> Self {
        Self::from_set("crh380a").expect("embedded set parses")
    }

    /// A set from a user's JSON file (same schema as the embedded ones).
    pub fn from_file(path: &Path) -> Result<Self, VehicleError> {
        let text = std::fs::read_to_string(path).map_err(|source| VehicleError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Parses and validates JSON text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<Self, VehicleError> {
        let v: Vehicle = serde_json::from_str(text).map_err(|source| VehicleError::Parse {
            origin: origin.to_string(),
            source,
        })?;
        v.validate()?;
        Ok(v)
    }

    /// Checks positivity of masses, inertias and main stiffnesses, and damper knees.
    pub fn validate(&self) -> Result<(), VehicleError> {
        let bad = |field: &'static str, reason: &'static str| {
            Err(VehicleError::Invalid { field, reason })
        };
        for (b, f) in [
            (&self.car, "car"),
            (&self.frame, "frame"),
            (&self.wheelset, "wheelset"),
        ] {
            if !(b.mass > 0.0 && b.jx > 0.0 && b.jy > 0.0 && b.jz > 0.0) {
                return bad(f, "mass and inertias must be positive");
            }
        }
        if !(self.primary.kz > 0.0 && self.secondary.kz > 0.0) {
            return bad("kz", "vertical stiffnesses must be positive");
        }
        if !(self.stopper.gap >= 0.0 && self.stopper.k >= 0.0) {
            return bad("stopper", "gap and stiffness must be non-negative");
        }
        if !(self.anti_roll >= 0.0 && self.anti_roll.is_finite()) {
            return bad("anti_roll", "must be finite and non-negative");
        }
        let stop_curve = DamperCurve {
            knees: self.stopper.curve.clone(),
            slope: self.stopper.k,
        };
        let series = [
            ("yaw_damper", &self.yaw_damper),
            ("primary.cz_series", &self.primary.cz_series),
            ("secondary.cy_series", &self.secondary.cy_series),
        ];
        for (field, d) in series {
            if let Some(d) = d {
                if !(d.k_series > 0.0 && d.k_series.is_finite() && d.damper.slope > 0.0) {
                    return bad(field, "series stiffness and final slope must be positive");
                }
            }
        }
        let curves = [
            &self.primary.cx,
            &self.primary.cy,
            &self.primary.cz,
            &self.secondary.cy,
            &self.secondary.cz,
            &stop_curve,
        ];
        for c in curves.into_iter().chain(
            series
                .iter()
                .filter_map(|(_, d)| d.as_ref().map(|d| &d.damper)),
        ) {
            if c.knees.len() > MAX_KNEES {
                return bad("damper", "too many knees");
            }
            let mut last = [0.0, 0.0];
            for k in &c.knees {
                if !(k[0] > last[0] && k[1] >= last[1]) {
                    return bad("damper", "knees must increase");
                }
                last = *k;
            }
            if !(c.slope >= 0.0 && c.slope.is_finite()) {
                return bad("damper", "slope must be finite and non-negative");
            }
        }
        Ok(())
    }

    /// The same vehicle with every damper removed (yaw dampers dropped).
    pub fn without_dampers(mut self) -> Self {
        let z = DamperCurve::linear(0.0);
        self.primary.cx = z.clone();
        self.primary.cy = z.clone();
        self.primary.cz = z.clone();
        self.secondary.cy = z.clone();
        self.secondary.cz = z;
        self.primary.cz_series = None;
        self.secondary.cy_series = None;
        self.yaw_damper = None;
        self
    }

    /// The same vehicle linearised about closed lateral stoppers: no free gap, so the stopper's
    /// stiffness (its initial slope, for a progressive stop) acts both ways.
    pub fn with_stopper_closed(mut self) -> Self {
        self.stopper.gap = 0.0;
        self
    }

    /// Total mass of car body, two frames and four wheelsets (kg).
    pub fn total_mass(&self) -> f64 {
        self.car.mass + 2.0 * self.frame.mass + 4.0 * self.wheelset.mass
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_sets_parse_and_weigh_as_documented() {
        let a = Vehicle::from_set("crh380a").unwrap();
        // docs/PARAMETERS.md section 1.4: (43 862.5 + 2 2 400 + 4 1 850) 9.81 / 8 = 68.7 kN.
        assert!((a.total_mass() * 9.81 / 8.0 - 68.7e3).abs() < 0.05e3);
        let c = Vehicle::from_set("zhai-passenger").unwrap();
        assert_eq!(c.anti_roll, 2.5e6);
        assert!(matches!(
            Vehicle::from_set("nope"),
            Err(VehicleError::UnknownSet { .. })
        ));
    }

    #[test]
    fn bad_json_is_a_parse_error() {
        assert!(matches!(
            Vehicle::from_json("{", "x"),
            Err(VehicleError::Parse { .. })
        ));
    }
}
