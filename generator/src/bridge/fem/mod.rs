//! Finite-element model of a viaduct of simply supported box-girder spans on equal piers
//! (docs/METHOD.md section 9, docs/PARAMETERS.md section 8.3).
//!
//! # Model
//! * Global frame of [`crate::wheel_rail`]: `x` along the bridge (direction of travel), `y`
//!   lateral (+ left), `z` up. Pier bases at `z = -h`, pier tops and girder axes at `z = 0`.
//! * `spans` spans of length `L` on `spans + 1` equal piers at `x = p L` (the end supports are
//!   piers too, so every support is the same; the lowest lateral mode is set by the interior
//!   ones, each carrying one span as in the SDOF method).
//! * 3-D two-node Euler-Bernoulli beams, 6 DOF per node `[u_x, u_y, u_z, θ_x, θ_y, θ_z]`:
//!   axial `EA/L`, torsion `GJ/L`, bending in both planes (cubic Hermite), consistent mass
//!   (`ρA L/420 [156 22L 54 −13L ...]` for bending, `ρA L/6 [2 1; 1 2]` axial, `ρ(I_y + I_z) L/6
//!   [2 1; 1 2]` torsional). No shear deformation, no rotary inertia of bending.
//! * Girder: `elements_per_span` elements per span, section of Table 1 (A = 10.82 m²,
//!   ρ = 2 948 kg/m³, I vertical 9.78 m⁴, I lateral 68.48 m⁴), E = 33 GPa (the pier's; Table 1
//!   gives no girder modulus **(assumption)**), torsion constant J = 24.6 m⁴ (thin-walled box
//!   estimate `4 A_m² t / s` with median line 6.5 m x 2.8 m, wall 0.35 m **(assumption)**).
//! * Pier: `pier_elements` elements, A = 16.76 m², ρ = 2 702 kg/m³, I lateral (out-of-plane)
//!   34.64 m⁴, I longitudinal 17.3 m⁴, J = 4 I_1 I_2/(I_1 + I_2) = 46.1 m⁴ (solid elliptical
//!   section formula) **(assumption)**, fixed base.
//! * Bearings (documented simple connection, by shared degrees of freedom): each girder end shares
//!   `u_y`, `u_z`, `θ_x` with its pier top (lateral and vertical support, twin bearings carry
//!   torsion); the span's first end also shares `u_x` (fixed bearing), the last end slides
//!   longitudinally (movable bearing); bending rotations `θ_y`, `θ_z` of the girder ends are
//!   free (pinned). The girder axis sits at the pier top (no bearing eccentricity, the SDOF
//!   idealisation); rails are `H_r` above the girder axis (eq. 5 in [`crate::track::rail_base`]).
//! * The structure is symmetric about the `x-z` plane, so the out-of-plane DOFs (`u_y`, `θ_x`,
//!   `θ_z`) and the in-plane ones (`u_x`, `u_z`, `θ_y`) decouple exactly; [`modes`] uses that.
//! * Equations numbered along the bridge (pier, span, pier, ...) so that `K` and `M` are banded
//!   (half-bandwidth about `6 (elements_per_span + pier_elements + 1)`), stored in [`Band`].
//!
//! # Deck motion under a wheel
//! At `x` in girder element `(a, b)`, `ξ = s/l_e`: lateral `Y_b` and vertical `Z_b` by the
//! Hermite functions `N_1 = 1 − 3ξ² + 2ξ³`, `N_2 = l_e(ξ − 2ξ² + ξ³)`, `N_3 = 3ξ² − 2ξ³`,
//! `N_4 = l_e(ξ³ − ξ²)` on `(u_y, θ_z)` and `(u_z, −θ_y)`, roll `θ_b` linear in `θ_x`
//! ([`FemBridge::deck_pose`]). A force `(F_y, F_z, M_x)` at `x` gives the transposed nodal loads
//! ([`FemBridge::add_deck_load`]), so the work is consistent.
//!
//! # Measured (`generator bridge modes`)
//! 60 spans, 8 elements per span, 4 per pier, h = 20 m: 4 284 equations, half-bandwidth 32;
//! lowest lateral mode 2.869 Hz (lateral effective mass 66 %), decoupled SDOF estimate 2.899 Hz
//! (−1.0 %); lowest in-plane modes 2.091 Hz (60 near-equal longitudinal pier modes, in-plane
//! inertia 17.3 m⁴); first vertical span bending 4.879 Hz by formula. 9 spans (4 + 2 elements):
//! 2.904 Hz. The FE value differs from the SDOF's because its consistent pier mass participates
//! with 33/140 instead of 0.3 (up), the girder bends laterally between piers and its torsional
//! inertia follows the pier-top rotation through the twin bearings (down).

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

mod band;
pub mod modes;
pub mod newmark;

pub use band::{Band, Cholesky, NotPositiveDefinite};
pub use modes::{Mode, ModeClass};
pub use newmark::Newmark;

use crate::bridge::deck::DeckPose;

/// Errors of the finite-element bridge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FemError {
    /// A configuration value out of range.
    #[error("bridge model parameter `{name}` = {value} is out of range ({reason})")]
    Parameter {
        /// Parameter.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Why.
        reason: &'static str,
    },
    /// A matrix that should be positive definite is not (a mechanism or bad data).
    #[error("{matrix} matrix not positive definite at equation {row} (pivot {pivot})")]
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
        /// Equation.
        row: usize,
        /// Pivot value.
        pivot: f64,
    },
    /// The eigensolver did not converge.
    #[error("subspace iteration not converged after {iterations} iterations (change {change})")]
    NoConvergence {
        /// Iterations.
        iterations: usize,
        /// Last relative change of the eigenvalues.
        change: f64,
    },
}

/// Beam cross-section and material (SI units). Local axes: `x` along the member, bending
/// "about y" moves the axis along local `z`, "about z" along local `y`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Section {
    /// Area (m²).
    pub area: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Young's modulus (Pa).
    pub e: f64,
    /// Shear modulus (Pa).
    pub g: f64,
    /// Second moment about local y (m⁴).
    pub iy: f64,
    /// Second moment about local z (m⁴).
    pub iz: f64,
    /// Torsion constant (m⁴).
    pub j: f64,
}

impl Section {
    /// Table 1 girder: local y = global y (lateral), so `iz` = 68.48 m⁴ (lateral), `iy` =
    /// 9.78 m⁴ (vertical); E = 33 GPa, ν = 0.2, J = 24.6 m⁴ (see module docs).
    pub fn table1_girder() -> Self {
        Self {
            area: 10.82,
            density: 2948.0,
            e: 33e9,
            g: 33e9 / 2.4,
            iy: 9.78,
            iz: 68.48,
            j: 24.6,
        }
    }

    /// Table 1 pier: local x = global z, local y = global y, local z = −global x; so `iz` =
    /// 34.64 m⁴ (transverse bending), `iy` = 17.3 m⁴ (longitudinal); E = 33 GPa, ν = 0.2,
    /// J = 4·34.64·17.3/(34.64 + 17.3) m⁴.
    pub fn table1_pier() -> Self {
        let (a, b) = (34.64, 17.3);
        Self {
            area: 16.76,
            density: 2702.0,
            e: 33e9,
            g: 33e9 / 2.4,
            iy: b,
            iz: a,
            j: 4.0 * a * b / (a + b),
        }
    }

    /// Mass per metre ρA (kg/m).
    pub fn mass_per_m(&self) -> f64 {
        self.density * self.area
    }
}

/// Configuration of the viaduct model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FemConfig {
    /// Number of spans (60 in the paper's check).
    pub spans: usize,
    /// Span length L (m).
    pub span_length: f64,
    /// Girder elements per span.
    pub elements_per_span: usize,
    /// Pier height h, base to top (m).
    pub pier_height: f64,
    /// Elements per pier.
    pub pier_elements: usize,
    /// Girder section.
    pub girder: Section,
    /// Pier section.
    pub pier: Section,
    /// Rayleigh damping ratio at the two damping frequencies.
    pub zeta: f64,
}

impl FemConfig {
    /// The paper's viaduct: 60 spans of 32 m, 8 girder elements per span, 20 m piers in 4
    /// elements, Table 1 sections, 5 % damping.
    pub fn table1(pier_height: f64) -> Self {
        Self {
            spans: 60,
            span_length: 32.0,
            elements_per_span: 8,
            pier_height,
            pier_elements: 4,
            girder: Section::table1_girder(),
            pier: Section::table1_pier(),
            zeta: 0.05,
        }
    }

    /// The same with `spans` spans.
    pub fn with_spans(mut self, spans: usize) -> Self {
        self.spans = spans;
        self
    }

    fn validate(&self) -> Result<(), FemError> {
        let pos = |name: &'static str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(FemError::Parameter {
                    name,
                    value: v,
                    reason: "must be positive and finite",
                })
            }
        };
        pos("span_length", self.span_length)?;
        pos("pier_height", self.pier_height)?;
        for s in [self.girder, self.pier] {
            pos("area", s.area)?;
            pos("density", s.density)?;
            pos("e", s.e)?;
            pos("g", s.g)?;
            pos("iy", s.iy)?;
            pos("iz", s.iz)?;
            pos("j", s.j)?;
        }
        for (name, n) in [
            ("spans", self.spans),
            ("elements_per_span", self.elements_per_span),
            ("pier_elements", self.pier_elements),
        ] {
            if n == 0 || n > 10_000 {
                return Err(FemError::Parameter {
                    name,
                    value: n as f64,
                    reason: "must be 1..=10000",
                });
            }
        }
        if !(0.0..1.0).contains(&self.zeta) {
            return Err(FemError::Parameter {
                name: "zeta",
                value: self.zeta,
                reason: "must be in [0, 1)",
            });
        }
        Ok(())
    }
}

/// Equation number of each of a node's 6 DOFs (`None`: fixed).
type NodeEq = [Option<usize>; 6];

/// One beam element: node equations, length, section, direction cosines (rows: local axes).
#[derive(Debug, Clone, Copy)]
struct Element {
    eq: [NodeEq; 2],
    length: f64,
    section: Section,
    rot: [[f64; 3]; 3],
}

/// The assembled viaduct: banded `K`, `M`, equation layout and the girder's elements.
#[derive(Debug, Clone)]
pub struct FemBridge {
    /// Configuration it was built from.
    pub config: FemConfig,
    n: usize,
    k: Band,
    m: Band,
    /// Global direction (0..6) of each equation.
    dir: Vec<u8>,
    /// Girder elements, span-major, in order of x.
    girder: Vec<Element>,
    /// Lateral equation of each pier top.
    pier_top_y: Vec<usize>,
    /// Vertical equation of every free pier node, and whether it is a top.
    pier_z: Vec<(usize, bool)>,
}

const GIRDER_ROT: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// Pier local axes in global coordinates: x' = Z, y' = Y, z' = −X.
const PIER_ROT: [[f64; 3]; 3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]];

/// Local 12x12 stiffness and consistent mass of a straight beam element.
fn local_matrices(s: &Section, l: f64) -> ([[f64; 12]; 12], [[f64; 12]; 12]) {
    let mut k = [[0.0; 12]; 12];
    let mut m = [[0.0; 12]; 12];
    let ml = s.mass_per_m() * l;
    // Axial and torsion: 2-node linear.
    let two = |mat: &mut [[f64; 12]; 12], i: usize, j: usize, v: f64, off: f64| {
        mat[i][i] += v;
        mat[j][j] += v;
        mat[i][j] += off;
        mat[j][i] += off;
    };
    let ea = s.e * s.area / l;
    two(&mut k, 0, 6, ea, -ea);
    let gj = s.g * s.j / l;
    two(&mut k, 3, 9, gj, -gj);
    two(&mut m, 0, 6, ml / 3.0, ml / 6.0);
    let jm = s.density * (s.iy + s.iz) * l;
    two(&mut m, 3, 9, jm / 3.0, jm / 6.0);
    // Bending on generalised DOFs (v, v') with v' the slope.
    let kb = |ei: f64| {
        let c = ei / (l * l * l);
        [
            [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
            [6.0 * l * c, 4.0 * l * l * c, -6.0 * l * c, 2.0 * l * l * c],
            [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
            [6.0 * l * c, 2.0 * l * l * c, -6.0 * l * c, 4.0 * l * l * c],
        ]
    };
    let c = ml / 420.0;
    let mb = [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [
            22.0 * l * c,
            4.0 * l * l * c,
            13.0 * l * c,
            -3.0 * l * l * c,
        ],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [
            -13.0 * l * c,
            -3.0 * l * l * c,
            -22.0 * l * c,
            4.0 * l * l * c,
        ],
    ];
    // Plane x-y: (u_y, θ_z), θ_z = +v'. Plane x-z: (u_z, θ_y), θ_y = −w'.
    for (idx, sg, ei) in [
        ([1usize, 5, 7, 11], 1.0, s.e * s.iz),
        ([2usize, 4, 8, 10], -1.0, s.e * s.iy),
    ] {
        let sign = [1.0, sg, 1.0, sg];
        let kk = kb(ei);
        for a in 0..4 {
            for b in 0..4 {
                k[idx[a]][idx[b]] += sign[a] * sign[b] * kk[a][b];
                m[idx[a]][idx[b]] += sign[a] * sign[b] * mb[a][b];
            }
        }
    }
    (k, m)
}

/// `Tᵀ A T` with `T` = blockdiag(R, R, R, R).
fn to_global(a: &[[f64; 12]; 12], r: &[[f64; 3]; 3]) -> [[f64; 12]; 12] {
    let mut t = [[0.0; 12]; 12];
    for b in 0..4 {
        for i in 0..3 {
            for j in 0..3 {
                t[3 * b + i][3 * b + j] = r[i][j];
            }
        }
    }
    let mut at = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            at[i][j] = (0..12).map(|k| a[i][k] * t[k][j]).sum();
        }
    }
    let mut g = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            g[i][j] = (0..12).map(|k| t[k][i] * at[k][j]).sum();
        }
    }
    g
}

impl FemBridge {
    /// Builds and assembles the viaduct of `cfg`.
    pub fn new(cfg: &FemConfig) -> Result<FemBridge, FemError> {
        cfg.validate()?;
        let mut next = 0usize;
        let mut dir = Vec::new();
        let mut fresh = |d: usize, dir: &mut Vec<u8>| {
            let e = next;
            next += 1;
            dir.push(d as u8);
            Some(e)
        };
        let np = cfg.pier_elements;
        let ne = cfg.elements_per_span;
        let mut elements = Vec::new();
        let mut girder = Vec::new();
        let mut pier_tops: Vec<NodeEq> = Vec::new();
        let mut pier_top_y = Vec::new();
        let mut pier_z = Vec::new();
        let build_pier = |dir: &mut Vec<u8>,
                          elements: &mut Vec<Element>,
                          pier_z: &mut Vec<(usize, bool)>,
                          fresh: &mut dyn FnMut(usize, &mut Vec<u8>) -> Option<usize>|
         -> NodeEq {
            let mut prev: NodeEq = [None; 6];
            for i in 0..np {
                let mut node: NodeEq = [None; 6];
                for (d, slot) in node.iter_mut().enumerate() {
                    *slot = fresh(d, dir);
                }
                elements.push(Element {
                    eq: [prev, node],
                    length: cfg.pier_height / np as f64,
                    section: cfg.pier,
                    rot: PIER_ROT,
                });
                pier_z.push((node[2].expect("free"), i + 1 == np));
                prev = node;
            }
            prev
        };
        let top = build_pier(&mut dir, &mut elements, &mut pier_z, &mut fresh);
        pier_tops.push(top);
        let le = cfg.span_length / ne as f64;
        for _span in 0..cfg.spans {
            let left = pier_tops[pier_tops.len() - 1];
            // Girder start: shares x, y, z, θx with the pier top (fixed bearing).
            let mut start: NodeEq = [left[0], left[1], left[2], left[3], None, None];
            start[4] = fresh(4, &mut dir);
            start[5] = fresh(5, &mut dir);
            let mut nodes = vec![start];
            for _ in 1..ne {
                let mut node: NodeEq = [None; 6];
                for (d, slot) in node.iter_mut().enumerate() {
                    *slot = fresh(d, &mut dir);
                }
                nodes.push(node);
            }
            let right = build_pier(&mut dir, &mut elements, &mut pier_z, &mut fresh);
            pier_tops.push(right);
            // Girder end: shares y, z, θx (movable bearing); own x, θy, θz.
            let mut end: NodeEq = [None, right[1], right[2], right[3], None, None];
            end[0] = fresh(0, &mut dir);
            end[4] = fresh(4, &mut dir);
            end[5] = fresh(5, &mut dir);
            nodes.push(end);
            for w in nodes.windows(2) {
                let el = Element {
                    eq: [w[0], w[1]],
                    length: le,
                    section: cfg.girder,
                    rot: GIRDER_ROT,
                };
                elements.push(el);
                girder.push(el);
            }
        }
        for t in &pier_tops {
            pier_top_y.push(t[1].expect("pier top is free"));
        }
        let n = next;
        let mut bw = 0;
        for el in &elements {
            let eqs: Vec<usize> = el.eq.iter().flatten().flatten().copied().collect();
            let lo = eqs.iter().min().copied().unwrap_or(0);
            let hi = eqs.iter().max().copied().unwrap_or(0);
            bw = bw.max(hi - lo);
        }
        let mut k = Band::zeros(n, bw);
        let mut m = Band::zeros(n, bw);
        for el in &elements {
            let (kl, ml) = local_matrices(&el.section, el.length);
            let kg = to_global(&kl, &el.rot);
            let mg = to_global(&ml, &el.rot);
            let eq = |i: usize| el.eq[i / 6][i % 6];
            for i in 0..12 {
                let Some(a) = eq(i) else { continue };
                for j in 0..12 {
                    let Some(b) = eq(j) else { continue };
                    if b <= a {
                        k.add(a, b, kg[i][j]);
                        m.add(a, b, mg[i][j]);
                    }
                }
            }
        }
        Ok(FemBridge {
            config: *cfg,
            n,
            k,
            m,
            dir,
            girder,
            pier_top_y,
            pier_z,
        })
    }

    /// Number of equations (free DOFs).
    pub fn n_dofs(&self) -> usize {
        self.n
    }

    /// Half-bandwidth of `K` and `M`.
    pub fn bandwidth(&self) -> usize {
        self.k.bandwidth()
    }

    /// Stiffness matrix (N/m, N m/rad).
    pub fn stiffness(&self) -> &Band {
        &self.k
    }

    /// Consistent mass matrix (kg, kg m²).
    pub fn mass(&self) -> &Band {
        &self.m
    }

    /// Global direction of equation `i`: 0..3 translations x, y, z; 3..6 rotations.
    pub fn direction(&self, i: usize) -> usize {
        self.dir[i] as usize
    }

    /// Lateral equation of pier top `p` (0..=spans).
    pub fn pier_top_lateral(&self, p: usize) -> usize {
        self.pier_top_y[p]
    }

    /// Bridge length `spans L` (m).
    pub fn length(&self) -> f64 {
        self.config.spans as f64 * self.config.span_length
    }

    /// Influence vector `r_d` of a unit rigid ground translation in direction `d` (0, 1, 2):
    /// 1 on every translation equation of that direction.
    pub fn influence(&self, d: usize) -> Vec<f64> {
        self.dir
            .iter()
            .map(|&x| if x as usize == d { 1.0 } else { 0.0 })
            .collect()
    }

    /// Total mass of the free DOFs in direction `d`, `r_dᵀ M r_d` (kg).
    pub fn total_mass(&self, d: usize) -> f64 {
        self.m.quad(&self.influence(d))
    }

    /// Consistent nodal loads of gravity (self weight, g = 9.81 m/s², −z) of girder and piers.
    pub fn gravity_load(&self) -> Vec<f64> {
        let g = crate::units::GRAVITY;
        let mut f = vec![0.0; self.n];
        // Girder: uniform q = −ρAg along z: (w, w') loads q[L/2, L²/12, L/2, −L²/12], θ_y = −w'.
        for el in &self.girder {
            let q = -el.section.mass_per_m() * g;
            let l = el.length;
            let loads = [
                (0, 2, q * l / 2.0),
                (0, 4, -q * l * l / 12.0),
                (1, 2, q * l / 2.0),
                (1, 4, q * l * l / 12.0),
            ];
            for (node, d, v) in loads {
                if let Some(e) = el.eq[node][d] {
                    f[e] += v;
                }
            }
        }
        // Piers: axial, half of each element's weight to each node.
        let pier_w = self.config.pier.mass_per_m() * g * self.config.pier_height
            / self.config.pier_elements as f64;
        for &(e, top) in &self.pier_z {
            f[e] -= if top { 0.5 * pier_w } else { pier_w };
        }
        f
    }

    /// Solves `K u = f` (static response).
    pub fn static_solve(&self, f: &[f64]) -> Result<Vec<f64>, FemError> {
        let c = self
            .k
            .cholesky()
            .map_err(|e| FemError::NotPositiveDefinite {
                matrix: "stiffness",
                row: e.row,
                pivot: e.pivot,
            })?;
        let mut u = f.to_vec();
        c.solve_in_place(&mut u);
        Ok(u)
    }

    /// Girder element under `x` (m from the bridge start) and the local coordinate `s` (m);
    /// `None` off the bridge.
    fn locate(&self, x: f64) -> Option<(&Element, f64)> {
        let total = self.length();
        if !(0.0..=total).contains(&x) {
            return None;
        }
        let le = self.config.span_length / self.config.elements_per_span as f64;
        let i = ((x / le).floor() as usize).min(self.girder.len() - 1);
        Some((&self.girder[i], x - i as f64 * le))
    }

    /// Shape-function weights at `x`: `(element, [N1, N2, N3, N4], [1 − ξ, ξ])`.
    fn weights(&self, x: f64) -> Option<(&Element, [f64; 4], [f64; 2])> {
        let (el, s) = self.locate(x)?;
        let l = el.length;
        let xi = s / l;
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let h = [
            1.0 - 3.0 * x2 + 2.0 * x3,
            l * (xi - 2.0 * x2 + x3),
            3.0 * x2 - 2.0 * x3,
            l * (x3 - x2),
        ];
        Some((el, h, [1.0 - xi, xi]))
    }

    /// Deck pose (girder axis `Y_b`, `Z_b`, roll `θ_b` and rates) at `x` from the bridge
    /// displacements `u` and velocities `v` (relative to the ground); `None` off the bridge.
    pub fn deck_pose(&self, x: f64, u: &[f64], v: &[f64]) -> Option<DeckPose> {
        let (el, h, lin) = self.weights(x)?;
        let val = |vec: &[f64], node: usize, d: usize| el.eq[node][d].map_or(0.0, |e| vec[e]);
        let interp = |vec: &[f64]| {
            let y = h[0] * val(vec, 0, 1)
                + h[1] * val(vec, 0, 5)
                + h[2] * val(vec, 1, 1)
                + h[3] * val(vec, 1, 5);
            let z = h[0] * val(vec, 0, 2) - h[1] * val(vec, 0, 4) + h[2] * val(vec, 1, 2)
                - h[3] * val(vec, 1, 4);
            let th = lin[0] * val(vec, 0, 3) + lin[1] * val(vec, 1, 3);
            (y, z, th)
        };
        let (y, z, theta) = interp(u);
        let (vy, vz, vtheta) = interp(v);
        Some(DeckPose {
            y,
            z,
            theta,
            vy,
            vz,
            vtheta,
        })
    }

    /// Adds to `f` the consistent nodal loads of a lateral force `fy` (N), vertical force `fz`
    /// (N) and roll moment `mx` (N m) on the girder axis at `x` (nothing off the bridge).
    pub fn add_deck_load(&self, x: f64, fy: f64, fz: f64, mx: f64, f: &mut [f64]) {
        let Some((el, h, lin)) = self.weights(x) else {
            return;
        };
        let loads = [
            (0, 1, h[0] * fy),
            (0, 5, h[1] * fy),
            (1, 1, h[2] * fy),
            (1, 5, h[3] * fy),
            (0, 2, h[0] * fz),
            (0, 4, -h[1] * fz),
            (1, 2, h[2] * fz),
            (1, 4, -h[3] * fz),
            (0, 3, lin[0] * mx),
            (1, 3, lin[1] * mx),
        ];
        for (node, d, val) in loads {
            if let Some(e) = el.eq[node][d] {
                f[e] += val;
            }
        }
    }

    /// Elastic energy `uᵀ K u / 2` (J).
    pub fn strain_energy(&self, u: &[f64]) -> f64 {
        0.5 * self.k.quad(u)
    }

    /// Kinetic energy `vᵀ M v / 2` (J).
    pub fn kinetic_energy(&self, v: &[f64]) -> f64 {
        0.5 * self.m.quad(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_stiffness_gives_cantilever_tip_deflection() {
        // One pier element fixed at its base under a lateral tip load P: δ = P h³ / (3 E I).
        let s = Section::table1_pier();
        let h = 20.0;
        let (k, _) = local_matrices(&s, h);
        let kg = to_global(&k, &PIER_ROT);
        // Free DOFs: node 2's y (global) and θx (rotation about global x for bending in y-z).
        let (iy, ix) = (7, 9);
        let det = kg[iy][iy] * kg[ix][ix] - kg[iy][ix] * kg[ix][iy];
        let flex = kg[ix][ix] / det;
        let exact = h * h * h / (3.0 * s.e * s.iz);
        assert!((flex - exact).abs() / exact < 1e-12, "{flex} vs {exact}");
    }

    #[test]
    fn mass_matrix_carries_the_element_mass() {
        let s = Section::table1_girder();
        let (_, m) = local_matrices(&s, 4.0);
        let mut r = [0.0; 12];
        r[1] = 1.0;
        r[7] = 1.0;
        let tot: f64 = (0..12)
            .map(|i| (0..12).map(|j| r[i] * m[i][j] * r[j]).sum::<f64>())
            .sum();
        assert!((tot - s.mass_per_m() * 4.0).abs() < 1e-6);
    }
}
