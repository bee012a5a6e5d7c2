//! Wheel and rail profiles: analytic CHN60 head and LMA-type wheel, and a reader for digitised
//! two-column profiles, all resampled onto a uniform grid `h(x), h'(x), h''(x)` (SI units, m).
//!
//! * Rail: `z_r(u)`, height of the head surface in the rail's own (uncanted) frame, 0 at the crown
//!   top, negative downwards; `u` lateral from the rail axis. The analytic CHN60 head is the arc chain
//!   of docs/PARAMETERS.md section 3.1 (R300 crown to |u| = 10.08 mm, R80 to 25.33 mm, R13 gauge
//!   corner to 35.39 mm, then a 1:20 flank down to 33 mm depth); it is symmetric.
//! * Wheel: `h(s) = R(s) - r0`, radius above the nominal rolling circle, with `s` the lateral
//!   coordinate along the axle from the nominal rolling circle, **positive towards the flange**.
//!   The analytic LMA-type wheels (docs/PARAMETERS.md section 3.2): 1:15 outer tread for
//!   s < -32.5 mm, 1:40 cone, then a running band [`LmaBand`] of two hollow arcs, a root arc
//!   tangent to the second and to a straight 70° flange face through (37.1 mm, 10 mm) (measured
//!   from the back face at s = 70 mm), a tip arc tangent to the face with its apex at h = 28 mm,
//!   s = 53.6 mm (flange height 28 mm), and a 70° back of flange to s = 70 mm.
//!   - [`WheelProfile::lma`], the default ([`LMA_CONE_BAND`], [`super::Wheel::LmaCone`]): the
//!     cone up to the nominal circle, R500 to 12 mm, R60 to 33 mm (root arc R ~7.3 mm).
//!   - [`WheelProfile::lma_fitted`] ([`LMA_FITTED_BAND`]): the cone to s = -4.27 mm, R449.7
//!     through the nominal circle (slope 0.0345 there) to 10.78 mm, R89.8 to 28.47 mm.
//! * Digitised profiles (two-column text, mm) are smoothed by a local least-squares quadratic over
//!   a ±0.5 mm window at each grid point, which also gives the slope and curvature.
//!
//! **Fit of the running band.** The five numbers of [`LmaBand`] minimise the RMS height
//! difference from the smoothed digitised LMA wheel (the VTCM_simulation `wheel_fade` profile, see
//! docs/PARAMETERS.md section 3.2) at -27 <= s <= 30 mm every 0.25 mm (coordinate descent, then
//! rounded to 0.01 mm and 0.1 mm of radius; test `contact_profiles`): RMS 0.49 um, largest
//! difference on
//! |s| < 30 mm 9.5 um (at -30 mm, where the digitised tread turns into its 1:15 part). The
//! earlier band, a pure 1:40 cone up to the nominal circle then R500 and R60 hollows to 33 mm
//! ([`LMA_CONE_BAND`]), was 0.10 mm RMS and 0.32 mm at worst off the same profile.
//!
//! Against the digitised profiles (tests `contact_profiles`, `contact_geometry`): the analytic
//! CHN60 head is within 0.0045 mm (normal distance) of the digitised rail everywhere on the head;
//! both analytic wheels have flange height 28.000 mm (digitised 28.025) and tread slopes 0.0250 /
//! 0.0667 (0.0250 / 0.0667); flange thickness at 10 mm 32.900 mm default, 33.055 mm fitted (the
//! root arc then reaches above 10 mm), digitised 32.923 mm.
//!
//! **Contact geometry on the canted (1:40 inwards) CHN60 head**, rigid contact (see
//! [`super::conicity`] for the three conicity definitions): the fitted wheel on the analytic
//! head, the digitised pair, and the default (cone band) wheel on the analytic head.
//!
//! | amplitude (mm) | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 |
//! |---|---|---|---|---|---|---|---|---|
//! | fitted, EN 15302 integral | 0.0256 | 0.0271 | 0.0350 | 0.0420 | 0.0482 | 0.0539 | 0.0581 | 0.0941 |
//! | fitted, harmonic linearisation | 0.0256 | 0.0271 | 0.0352 | 0.0422 | 0.0485 | 0.0542 | 0.0583 | 0.1015 |
//! | fitted, Δr/(2y) | 0.0256 | 0.0292 | 0.0393 | 0.0471 | 0.0539 | 0.0604 | 0.0622 | 0.1629 |
//! | digitised pair, EN 15302 integral | 0.0254 | 0.0262 | 0.0333 | 0.0404 | 0.0466 | 0.0523 | 0.0612 | 0.0952 |
//! | default (cone band), EN 15302 integral | 0.0256 | 0.0256 | 0.0256 | 0.0256 | 0.0256 | 0.0257 | 0.0796 | 0.1535 |
//!
//! (A published nominal value for LMA on CHN60 is about 0.04; docs/PARAMETERS.md section 3.4.)
//! Contact-point jumps of the shift-side wheel up to 8.5 mm (0.05 mm steps): fitted 3.5 mm of `s`
//! at y = 7.00 mm (from the R449.7 arc onto the R89.8 hollow); digitised pair 1.2 mm at 6.80 mm;
//! the default jumps 24.7 mm at 6.65 mm, from the tread straight to the flange root. Centred, the
//! contact sits 6.05 mm on the field side of the nominal circle on all three (rolling radius
//! 0.42985 m default, 0.42983 m fitted and digitised).
//!
//! **Near-conformal contact on the fitted wheel.** From about 7 mm of shift its R89.8 hollow
//! nearly conforms to the rail's R80 shoulder (as the real LMA wheel on CHN60 does): at 7.13 mm
//! and 80 um of vertical overlap the overlap spans s = 0 to 24 mm and the gap inside it is
//! flat to 5 um over 11-16 mm. Micrometre features then split it into two minima; one of them
//! is the analytic head's own 6.9 um height step where its R300 and R80 arcs meet (|u| =
//! 10.08 mm, the rounded centres of section 3.1; 2.2 um at the R80/R13 joint, 10.8 um at the
//! R13/flank joint). With each patch the force of its own overlap
//! ([`super::TwoPatch::Independent`]) a second minimum appears with its whole overlap as soon as
//! the gap rises by the 5 um barrier between the two, and the tables (which accept any rise)
//! and the direct search (5 um) disagree: the force at constant overlap steps by 54 % over 1 um
//! of shift at 7.66 mm, tables and direct search differ by 96 % at 7.13 mm (157 kN against
//! 81 kN: two patches of 78 um each against one), and the energy test drifted by 44 J of
//! 108 J. The normal problem itself is not ill-conditioned there: with the default worn-tread
//! law `G` does not depend on the curvatures, and the curvature sums stay well apart
//! (`B = 0.7/m` against `A = 1.16/m` on the hollow, far from the `0.01/m` clamp). What is
//! ill-conditioned is where in the flat overlap the contact point lies. The cure is the
//! [`super::TwoPatch::SharedOverlap`] rule (the common overlap counted once and its force
//! shared) and converged refinement of steep patches in the tables
//! ([`super::FITTED_REFINE_STEPS`]), both part of [`super::Wheel::LmaFitted`]: force steps 2.9 %
//! to 10 mm (direct) and to 8.5 mm (tables), the energy test's full disturbance (8.2 mm of
//! shift) within 0.033 J of 144 J (the cone-band wheel: 0.28 J). The default stays
//! [`super::DEFAULT_WHEEL`] = the cone band until the tables are re-baked with the fitted wheel.
use std::path::Path;

use super::ContactError;
use crate::grid::index_of;

/// A function `h(x)` sampled on a uniform grid with its first two derivatives (m, -, 1/m).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledProfile {
    /// First abscissa (m).
    pub x0: f64,
    /// Grid spacing (m).
    pub dx: f64,
    /// `1/dx` (1/m).
    pub inv_dx: f64,
    /// Values `h` (m).
    pub h: Vec<f64>,
    /// Slopes `dh/dx`.
    pub d1: Vec<f64>,
    /// Second derivatives `d²h/dx²` (1/m).
    pub d2: Vec<f64>,
}

impl SampledProfile {
    /// A profile on the grid `x0 + i dx` up to `x1`, without samples yet, and the number of
    /// grid points.
    fn empty_grid(x0: f64, x1: f64, dx: f64) -> (SampledProfile, usize) {
        let n = ((x1 - x0) / dx).floor() as usize + 1;
        let p = SampledProfile {
            x0,
            dx,
            inv_dx: 1.0 / dx,
            h: Vec::with_capacity(n),
            d1: Vec::with_capacity(n),
            d2: Vec::with_capacity(n),
        };
        (p, n)
    }

    /// Samples a closed-form profile `f(x) -> (h, h', h'')` on `[x0, x1]` with spacing `dx`.
    pub fn from_fn(x0: f64, x1: f64, dx: f64, f: impl Fn(f64) -> (f64, f64, f64)) -> Self {
        let (mut p, n) = SampledProfile::empty_grid(x0, x1, dx);
        for i in 0..n {
            let (h, d1, d2) = f(x0 + i as f64 * dx);
            p.h.push(h);
            p.d1.push(d1);
            p.d2.push(d2);
        }
        p
    }

    /// Last abscissa (m).
    pub fn x1(&self) -> f64 {
        self.x0 + (self.h.len() - 1) as f64 * self.dx
    }

    /// Abscissa of sample `i` (m).
    #[inline]
    pub fn x(&self, i: usize) -> f64 {
        self.x0 + i as f64 * self.dx
    }

    /// Linear interpolation of `(h, h', h'')` at `x`; `None` outside the grid.
    #[inline]
    pub fn eval(&self, x: f64) -> Option<(f64, f64, f64)> {
        let f = (x - self.x0) * self.inv_dx;
        if !(f >= 0.0) {
            return None;
        }
        let i = index_of(f);
        if i + 1 >= self.h.len() {
            if i + 1 == self.h.len() && f <= i as f64 {
                return Some((self.h[i], self.d1[i], self.d2[i]));
            }
            return None;
        }
        let w = f - i as f64;
        let l = |v: &[f64]| v[i] + w * (v[i + 1] - v[i]);
        Some((l(&self.h), l(&self.d1), l(&self.d2)))
    }

    /// Linear interpolation of the slope `h'` only, 0 outside the grid.
    #[inline]
    pub fn slope_or_zero(&self, x: f64) -> f64 {
        let f = (x - self.x0) * self.inv_dx;
        if !(f >= 0.0) {
            return 0.0;
        }
        let i = index_of(f);
        if i + 1 >= self.d1.len() {
            return 0.0;
        }
        let w = f - i as f64;
        self.d1[i] + w * (self.d1[i + 1] - self.d1[i])
    }

    /// Linear interpolation of `h` only, `below` outside the grid.
    #[inline]
    pub fn value_or(&self, x: f64, below: f64) -> f64 {
        let f = (x - self.x0) * self.inv_dx;
        if !(f >= 0.0) {
            return below;
        }
        let i = index_of(f);
        if i + 1 >= self.h.len() {
            return below;
        }
        let w = f - i as f64;
        self.h[i] + w * (self.h[i + 1] - self.h[i])
    }

    /// Smooths scattered points `(x, h)` (sorted or not, m) by a local least-squares quadratic of
    /// half-width `half_window` at each grid point of spacing `dx`, the grid spanning the data
    /// inset by `half_window`.
    pub fn from_points(
        points: &[(f64, f64)],
        dx: f64,
        half_window: f64,
    ) -> Result<Self, ContactError> {
        let mut pts: Vec<(f64, f64)> = points.to_vec();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        if pts.len() < 10 {
            return Err(ContactError::ProfileTooShort { points: pts.len() });
        }
        let x0 = pts[0].0 + half_window;
        let x1 = pts[pts.len() - 1].0 - half_window;
        if !(x1 > x0) {
            return Err(ContactError::ProfileTooShort { points: pts.len() });
        }
        let (mut out, n) = SampledProfile::empty_grid(x0, x1, dx);
        let mut lo = 0usize;
        for i in 0..n {
            let xc = x0 + i as f64 * dx;
            while lo < pts.len() && pts[lo].0 < xc - half_window {
                lo += 1;
            }
            // Normal equations of h = c0 + c1 d + c2 d² with d = (x - xc)/half_window.
            let mut s = [0.0f64; 5];
            let mut t = [0.0f64; 3];
            let mut j = lo;
            while j < pts.len() && pts[j].0 <= xc + half_window {
                let d = (pts[j].0 - xc) / half_window;
                let mut dp = 1.0;
                for k in 0..5 {
                    s[k] += dp;
                    if k < 3 {
                        t[k] += dp * pts[j].1;
                    }
                    dp *= d;
                }
                j += 1;
            }
            if s[0] < 5.0 {
                return Err(ContactError::ProfileGap { at: xc });
            }
            let c = solve3(
                [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]],
                t,
            )
            .ok_or(ContactError::ProfileGap { at: xc })?;
            out.h.push(c[0]);
            out.d1.push(c[1] / half_window);
            out.d2.push(2.0 * c[2] / (half_window * half_window));
        }
        Ok(out)
    }
}

/// Solves a 3x3 linear system by Cramer's rule.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = a;
        for r in 0..3 {
            m[r][k] = b[r];
        }
        *xk = det(m) / d;
    }
    Some(x)
}

/// Reads a digitised two-column profile (whitespace separated, millimetres, `#` comments
/// allowed) into points in metres.
pub fn read_two_column(path: &Path) -> Result<Vec<(f64, f64)>, ContactError> {
    let text = std::fs::read_to_string(path).map_err(|e| ContactError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_two_column(&text)
}

/// Parses two-column text (mm) into points in metres.
pub fn parse_two_column(text: &str) -> Result<Vec<(f64, f64)>, ContactError> {
    let mut pts = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut it = line.split(|c: char| c.is_whitespace() || c == ',');
        let mut next = || it.by_ref().find(|w| !w.is_empty());
        let (a, b) = (next(), next());
        let parse = |w: Option<&str>| w.and_then(|w| w.parse::<f64>().ok());
        match (parse(a), parse(b)) {
            (Some(x), Some(y)) if x.is_finite() && y.is_finite() => pts.push((x * 1e-3, y * 1e-3)),
            _ => return Err(ContactError::ProfileParse { line: k + 1 }),
        }
    }
    Ok(pts)
}

/// A rail head profile `z_r(u)` in the rail's uncanted frame (m): 0 at the crown top.
#[derive(Debug, Clone, PartialEq)]
pub struct RailProfile {
    /// Samples of `z_r(u)`, `u` from the rail axis (m).
    pub samples: SampledProfile,
}

/// A wheel profile `h(s) = R(s) - r0` (m), `s` from the nominal rolling circle, positive towards
/// the flange.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelProfile {
    /// Samples of `h(s)`.
    pub samples: SampledProfile,
}

/// Grid spacing of the rail profile (m).
pub const RAIL_DX: f64 = 2.5e-5;
/// Grid spacing of the wheel profile (m): the contact search resolution before refinement.
pub const WHEEL_DX: f64 = 1.0e-4;

/// One arc or line of a piecewise profile, in millimetres.
#[derive(Debug, Clone, Copy)]
enum Seg {
    /// Straight line through `(x0, h0)` with slope `k`.
    Line { x0: f64, h0: f64, k: f64 },
    /// Circular arc, centre `(cx, ch)`, radius `r`; `upper` = the upper half (concave down).
    Arc {
        cx: f64,
        ch: f64,
        r: f64,
        upper: bool,
    },
}

impl Seg {
    /// `(h, h', h'')` in mm, -, 1/mm.
    fn eval(self, x: f64) -> (f64, f64, f64) {
        match self {
            Seg::Line { x0, h0, k } => (h0 + k * (x - x0), k, 0.0),
            Seg::Arc { cx, ch, r, upper } => {
                let dx = x - cx;
                let q = (r * r - dx * dx).max(1e-12).sqrt();
                if upper {
                    (ch + q, -dx / q, -r * r / (q * q * q))
                } else {
                    (ch - q, dx / q, r * r / (q * q * q))
                }
            }
        }
    }
}

/// Piecewise profile: segments with their right-end abscissa (mm).
fn eval_piecewise(segs: &[(f64, Seg)], x_mm: f64) -> (f64, f64, f64) {
    for &(end, seg) in segs {
        if x_mm <= end {
            return seg.eval(x_mm);
        }
    }
    segs[segs.len() - 1].1.eval(x_mm)
}

/// Converts a mm-based `(h, h', h'')` to metres.
fn to_si((h, d1, d2): (f64, f64, f64)) -> (f64, f64, f64) {
    (h * 1e-3, d1, d2 * 1e3)
}

impl RailProfile {
    /// The analytic CHN60 head (docs/PARAMETERS.md section 3.1), symmetric, `|u| <= 36.23 mm`.
    pub fn chn60() -> Self {
        let segs = [
            (
                10.08,
                Seg::Arc {
                    cx: 0.0,
                    ch: -300.0,
                    r: 300.0,
                    upper: true,
                },
            ),
            (
                25.33,
                Seg::Arc {
                    cx: 7.36,
                    ch: -80.13,
                    r: 80.0,
                    upper: true,
                },
            ),
            (
                35.39,
                Seg::Arc {
                    cx: 22.41,
                    ch: -14.84,
                    r: 13.0,
                    upper: true,
                },
            ),
            (
                f64::INFINITY,
                Seg::Line {
                    x0: 0.0,
                    h0: 693.67,
                    k: -20.0,
                },
            ),
        ];
        let half = (693.67 + 33.0) / 20.0; // flank down to 33 mm depth: 36.33 mm
        let f = |u: f64| {
            let (h, d1, d2) = eval_piecewise(&segs, (u * 1e3).abs());
            to_si((h, d1 * u.signum(), d2))
        };
        let n = (2.0 * half * 1e-3 / RAIL_DX).floor();
        let x0 = -0.5 * n * RAIL_DX;
        RailProfile {
            samples: SampledProfile::from_fn(x0, -x0 + 1e-12, RAIL_DX, f),
        }
    }

    /// A rail from digitised points `(u, z)` (m), smoothed (see the module doc).
    pub fn from_points(points: &[(f64, f64)]) -> Result<Self, ContactError> {
        Ok(RailProfile {
            samples: SampledProfile::from_points(points, RAIL_DX, 5e-4)?,
        })
    }
}

/// Geometry constants of the analytic LMA-type wheel (mm).
pub mod lma {
    /// Flange height above the nominal rolling circle (mm).
    pub const FLANGE_HEIGHT: f64 = 28.0;
    /// Lateral position of the flange tip (mm, towards the flange).
    pub const TIP_S: f64 = 53.6;
    /// Flange face angle (deg).
    pub const FLANGE_ANGLE_DEG: f64 = 70.0;
    /// Back face position (mm).
    pub const BACK_S: f64 = 70.0;
    /// Flange thickness at 10 mm above the rolling circle, from the back face (mm).
    pub const THICKNESS_10: f64 = 32.9;
    /// Start of the 1:15 outer tread (mm, negative = field side).
    pub const OUTER_START: f64 = -32.5;
}

/// The running band of the analytic LMA-type wheel (mm, `s` towards the flange): a 1:40 cone on
/// the field side, two hollow arcs (concave up, each tangent to the piece before it, the first
/// through the nominal rolling circle `s = 0, h = 0`), then the root arc into the flange face.
/// [`LMA_CONE_BAND`] is the default wheel's, [`LMA_FITTED_BAND`] the fit to the digitised LMA
/// wheel (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmaBand {
    /// Where the first hollow arc leaves the 1:40 cone (mm, negative = field side).
    pub cone_end: f64,
    /// Radius of the first hollow arc (mm).
    pub r1: f64,
    /// End of the first hollow arc (mm).
    pub r1_end: f64,
    /// Radius of the second hollow arc (mm).
    pub r2: f64,
    /// End of the second hollow arc, where the root arc starts (mm).
    pub r2_end: f64,
}

/// The running band fitted to the digitised LMA wheel (see the module doc).
pub const LMA_FITTED_BAND: LmaBand = LmaBand {
    cone_end: -4.27,
    r1: 449.7,
    r1_end: 10.78,
    r2: 89.8,
    r2_end: 28.47,
};

/// The band of the default analytic wheel: a pure 1:40 cone up to the nominal circle, R500 to
/// 12 mm, R60 to 33 mm (equivalent conicity 0.026 at every amplitude up to 6 mm and a
/// tread-to-root contact jump at 6.65 mm on the CHN60 head; see the module doc).
pub const LMA_CONE_BAND: LmaBand = LmaBand {
    cone_end: 0.0,
    r1: 500.0,
    r1_end: 12.0,
    r2: 60.0,
    r2_end: 33.0,
};

impl LmaBand {
    /// The profile's segments with their right-end abscissae (mm); `None` if the pieces do not
    /// join (an arc too small for its span, or no root arc tangent to both the hollow and the
    /// flange face).
    fn segments(&self) -> Option<Vec<(f64, Seg)>> {
        use lma::*;
        let k0: f64 = 1.0 / 40.0;
        let th0 = k0.atan();
        let (sa, r1) = (self.cone_end, self.r1);
        // first hollow arc tangent to the cone at sa and through (0, 0)
        let c1x = sa - r1 * th0.sin();
        let q = r1 * r1 - c1x * c1x;
        if !(q > 0.0 && sa <= 0.0 && self.r1_end > 0.0 && self.r2_end > self.r1_end) {
            return None;
        }
        // (a cone up to the nominal circle: the centre height exactly as r1 cos th0, ha = 0)
        let (c1h, ha) = if sa == 0.0 {
            (r1 * th0.cos(), 0.0)
        } else {
            (q.sqrt(), q.sqrt() - r1 * th0.cos())
        };
        let a1 = Seg::Arc {
            cx: c1x,
            ch: c1h,
            r: r1,
            upper: false,
        };
        let (q1h, _, _) = a1.eval(self.r1_end);
        let sin1 = (self.r1_end - c1x) / r1;
        if !(sin1.abs() < 0.9) {
            return None;
        }
        let th1 = sin1.asin();
        let (cbx, cbh) = (self.r1_end - self.r2 * th1.sin(), q1h + self.r2 * th1.cos());
        if !(self.r2_end - cbx < 0.9 * self.r2) {
            return None;
        }
        let a2 = Seg::Arc {
            cx: cbx,
            ch: cbh,
            r: self.r2,
            upper: false,
        };
        let (p1h, _, _) = a2.eval(self.r2_end);
        let p1 = (self.r2_end, p1h);
        let n1 = ((cbx - p1.0) / self.r2, (cbh - p1.1) / self.r2);
        // flange face line through (BACK_S - THICKNESS_10, 10)
        let fa = FLANGE_ANGLE_DEG.to_radians();
        let l0 = (BACK_S - THICKNESS_10, 10.0);
        let nl = (-fa.sin(), fa.cos());
        let d0 = (p1.0 - l0.0) * nl.0 + (p1.1 - l0.1) * nl.1;
        let r2 = d0 / (1.0 - (n1.0 * nl.0 + n1.1 * nl.1));
        if !(r2 > 0.5 && r2 < self.r2) {
            return None;
        }
        let c2 = (p1.0 + r2 * n1.0, p1.1 + r2 * n1.1);
        let p2 = (c2.0 - r2 * nl.0, c2.1 - r2 * nl.1);
        // tip arc tangent to the face, apex (TIP_S, FLANGE_HEIGHT)
        let rt = ((TIP_S - l0.0) * nl.0 + (FLANGE_HEIGHT - l0.1) * nl.1) / (nl.1 - 1.0);
        let ct = (TIP_S, FLANGE_HEIGHT - rt);
        let p3 = (ct.0 + rt * nl.0, ct.1 + rt * nl.1);
        let p4 = (ct.0 + rt * fa.sin(), ct.1 + rt * fa.cos());
        if !(p2.0 > p1.0 && p3.0 > p2.0) {
            return None;
        }
        Some(vec![
            (
                OUTER_START,
                Seg::Line {
                    x0: OUTER_START,
                    h0: ha + (OUTER_START - sa) * k0,
                    k: 1.0 / 15.0,
                },
            ),
            (
                sa,
                Seg::Line {
                    x0: sa,
                    h0: ha,
                    k: k0,
                },
            ),
            (self.r1_end, a1),
            (self.r2_end, a2),
            (
                p2.0,
                Seg::Arc {
                    cx: c2.0,
                    ch: c2.1,
                    r: r2,
                    upper: false,
                },
            ),
            (
                p3.0,
                Seg::Line {
                    x0: l0.0,
                    h0: l0.1,
                    k: fa.tan(),
                },
            ),
            (
                p4.0,
                Seg::Arc {
                    cx: ct.0,
                    ch: ct.1,
                    r: rt,
                    upper: true,
                },
            ),
            (
                f64::INFINITY,
                Seg::Line {
                    x0: p4.0,
                    h0: p4.1,
                    k: -fa.tan(),
                },
            ),
        ])
    }

    /// `h(s)` (mm) at `s_mm`; `None` if the pieces do not join.
    pub fn height_mm(&self, s_mm: f64) -> Option<f64> {
        Some(eval_piecewise(&self.segments()?, s_mm).0)
    }
}

impl WheelProfile {
    /// The default analytic LMA-type wheel, running band [`LMA_CONE_BAND`] (see the module
    /// doc), `s` from -70 mm to +70 mm.
    pub fn lma() -> Self {
        Self::lma_with(&LMA_CONE_BAND).expect("the cone band joins")
    }

    /// The analytic LMA-type wheel with the running band fitted to the digitised LMA wheel,
    /// [`LMA_FITTED_BAND`] (its contact settings: [`super::Wheel::LmaFitted`]).
    pub fn lma_fitted() -> Self {
        Self::lma_with(&LMA_FITTED_BAND).expect("the fitted band joins")
    }

    /// The analytic LMA-type wheel with running band `band`; `None` if its pieces do not join.
    pub fn lma_with(band: &LmaBand) -> Option<Self> {
        let segs = band.segments()?;
        let f = |s: f64| to_si(eval_piecewise(&segs, s * 1e3));
        Some(WheelProfile {
            samples: SampledProfile::from_fn(-0.070, 0.070 + 1e-12, WHEEL_DX, f),
        })
    }

    /// A wheel from digitised points in the two-column file convention of the VTCM_simulation profiles
    /// (column 1 = lateral coordinate, negative towards the flange; column 2 = `r0 - R`), metres.
    /// Converted to `s = -col1`, `h = -col2`.
    pub fn from_file_points(points: &[(f64, f64)]) -> Result<Self, ContactError> {
        let conv: Vec<(f64, f64)> = points.iter().map(|&(a, b)| (-a, -b)).collect();
        Ok(WheelProfile {
            samples: SampledProfile::from_points(&conv, WHEEL_DX, 5e-4)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chn60_is_continuous_and_has_the_gauge_point_at_16mm() {
        let r = RailProfile::chn60();
        let s = &r.samples;
        for i in 1..s.h.len() {
            assert!((s.h[i] - s.h[i - 1]).abs() < 25.0 * RAIL_DX);
        }
        // 1:20 flank: z = 693.67 - 20|y| mm gives |y| = 35.4835 mm at 16 mm depth
        let (z, _, _) = s.eval(-0.0354835).unwrap();
        assert!((z + 0.016).abs() < 2e-5, "{z}");
        assert!(s.eval(0.0).unwrap().0.abs() < 1e-9);
    }

    #[test]
    fn lma_has_28mm_flange_and_1_40_cone() {
        let w = WheelProfile::lma();
        let s = &w.samples;
        let hmax = s.h.iter().cloned().fold(f64::MIN, f64::max);
        assert!((hmax - 0.028).abs() < 1e-6, "{hmax}");
        let (_, k, _) = s.eval(-0.015).unwrap();
        assert!((k - 0.025).abs() < 1e-9);
        let (_, k, _) = s.eval(-0.05).unwrap();
        assert!((k - 1.0 / 15.0).abs() < 1e-9);
        // continuity
        for i in 1..s.h.len() {
            assert!((s.h[i] - s.h[i - 1]).abs() < 3.0 * WHEEL_DX, "jump at {i}");
        }
    }

    #[test]
    fn quadratic_fit_recovers_a_parabola() {
        let pts: Vec<(f64, f64)> = (0..2000)
            .map(|i| {
                let x = -0.02 + i as f64 * 2e-5;
                (x, 3.0 * x * x + 0.1 * x)
            })
            .collect();
        let p = SampledProfile::from_points(&pts, 1e-4, 5e-4).unwrap();
        let (h, d1, d2) = p.eval(0.01).unwrap();
        assert!((h - (3e-4 + 1e-3)).abs() < 1e-9);
        assert!((d1 - 0.16).abs() < 1e-6);
        assert!((d2 - 6.0).abs() < 1e-4);
    }
}
