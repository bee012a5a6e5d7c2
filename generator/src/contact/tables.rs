//! Precomputed contact tables: the per-patch contact data of the direct trace-line search on a
//! grid of `(Q_y, phi')` at zero yaw. At run time the gap is evaluated exactly (actual roll and
//! yaw) at the four surrounding nodes' contact points (see [`ContactTable::lookup`]).
//!
//! Grid: `Q_y` (lateral position of the nominal contact point of the rolling circle relative to the
//! rail axis, rail frame) from -60 mm to +60 mm every 0.1 mm; roll relative to the rail
//! `phi'` from -0.09 to +0.04 rad every 0.0025 rad (the left wheel; the right wheel is mirrored).
//! Outside the grid the model falls back to the direct search.
use rayon::prelude::*;

use super::geometry::{Geometry, SearchPose, NO_RAIL};
use super::PatchBuilder;
use crate::grid::index_of;

/// Number of interpolated values per patch.
pub const NF: usize = 18;

/// Indices into a patch record.
pub mod f {
    /// Gap relative to `Q_z` (m).
    pub const GAP: usize = 0;
    /// `t = dR/d(eta) = -h'(s)` at the contact point.
    pub const T: usize = 1;
    /// Wheel coordinate s (m).
    pub const S: usize = 2;
    /// Contact point relative to Q, rail frame y (m).
    pub const QY: usize = 3;
    /// Contact point relative to Q, rail frame z (m).
    pub const QZ: usize = 4;
    /// sin of the rail-frame contact angle.
    pub const SIN: usize = 5;
    /// cos of the rail-frame contact angle.
    pub const COS: usize = 6;
    /// Rolling radius (m).
    pub const RAD: usize = 7;
    /// Longitudinal arm (m).
    pub const XARM: usize = 8;
    /// 1/G of the normal law (N^(2/3)/m).
    pub const INVG: usize = 9;
    /// `G ka kb C11` (N/m... per unit x = delta_N/G).
    pub const K11: usize = 10;
    /// `G ka kb C22`.
    pub const K22: usize = 11;
    /// `G (ka kb)^1.5 C23`.
    pub const K23: usize = 12;
    /// `G (ka kb)^2 C33`.
    pub const K33: usize = 13;
    /// Validity (1 or 0).
    pub const VALID: usize = 14;
    /// Semi-axis ratio a/b (diagnostic).
    pub const AB: usize = 15;
    /// Wheel coordinate of the gap's highest point between two patches (m).
    pub const SBAR: usize = 16;
    /// Gap relative to `Q_z` at the highest point between two patches (m; meaningful only when
    /// both patches are valid).
    pub const GBAR: usize = 17;
}

/// One patch record.
pub type Patch = [f64; NF];

/// Grid of the tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// First `Q_y` (m).
    pub y0: f64,
    /// `Q_y` step (m).
    pub dy: f64,
    /// Number of `Q_y` nodes.
    pub ny: usize,
    /// First `phi'` (rad).
    pub p0: f64,
    /// `phi'` step (rad).
    pub dp: f64,
    /// Number of `phi'` nodes.
    pub np: usize,
}

impl Default for Grid {
    fn default() -> Self {
        Grid {
            y0: -0.060,
            dy: 1e-4,
            ny: 1201,
            p0: -0.09,
            dp: 0.0025,
            np: 53,
        }
    }
}

/// `|dR/d(eta)|` above which the gap is refined by a parabolic step (about 17 deg).
pub const STEEP: f64 = 0.3;

/// Height above contact (m) within which a node's secondary minimum is a candidate.
pub const WINDOW: f64 = 3e-4;

/// Smallest distance in `s` between the two patches' candidates (m).
pub const SEP: f64 = 2e-3;

/// Spread of the nodes' contact points below which a tread patch uses one candidate (m).
pub const CLUSTER: f64 = 1e-3;

/// Clearance above which a part is not evaluated exactly (m); its gap is then the bilinear
/// interpolation of the node gaps (an error of order 10 um on the flange).
pub const SKIP: f64 = 3e-3;

/// Gap below which a steep part is refined (m): in or near contact.
pub const NEAR: f64 = 2e-4;

/// Gap above which a node's part is taken to have no rail beneath it (m).
pub const FAR_GAP: f64 = 0.5;

/// What [`ContactTable::lookup`] needs to know of the four nodes of a cell before it chooses
/// its candidates, computed once when the tables are built (it depends on the nodes only).
#[derive(Debug, Clone, Copy)]
struct Cell {
    /// Smallest gap of the nodes' valid slots (infinite if none).
    gmin: f64,
    /// Smallest gap of the non-primary slot over the nodes with two valid slots (infinite if
    /// none): `Q_z + sec_min < WINDOW` is the test of any node's secondary slot.
    sec_min: f64,
    /// Every node has a valid slot, their primary contact points lie within CLUSTER of each
    /// other and none is steep: one candidate suffices unless a secondary slot is in reach.
    simple: bool,
    /// Each node's primary slot (0 or 1).
    prim: [u8; 4],
}

/// The contact tables of one configuration.
#[derive(Debug, Clone)]
pub struct ContactTable {
    /// The grid.
    pub grid: Grid,
    inv_dy: f64,
    inv_dp: f64,
    nodes: Vec<[Patch; 2]>,
    /// Per cell, at the index of its lower-left node (the last row and column are unused).
    cells: Vec<Cell>,
    /// Largest number of parabolic steps refining a steep patch (see [`ContactTable::lookup`]).
    refine_steps: usize,
}

/// The four nodes of the cell whose lower-left node is `k` on a grid of `ny` nodes per row:
/// lower-left, right, up, up-right (`k` must not be in the last row or column).
#[inline(always)]
fn cell_nodes(nodes: &[[Patch; 2]], ny: usize, k: usize) -> [&[Patch; 2]; 4] {
    [&nodes[k], &nodes[k + 1], &nodes[k + ny], &nodes[k + ny + 1]]
}

/// The summary of the cell whose nodes are `nodes` (lower-left, right, up, up-right).
fn cell_of(nodes: [&[Patch; 2]; 4]) -> Cell {
    let mut gmin = f64::INFINITY;
    let mut sec_min = f64::INFINITY;
    let mut prim = [0u8; 4];
    let mut all_prim = true;
    let (mut smin, mut smax, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (c, n) in nodes.iter().enumerate() {
        let (v0, v1) = (n[0][f::VALID] >= 0.5, n[1][f::VALID] >= 0.5);
        let j = usize::from(v1 && (!v0 || n[1][f::GAP] < n[0][f::GAP]));
        prim[c] = j as u8;
        if v0 {
            gmin = gmin.min(n[0][f::GAP]);
        }
        if v1 {
            gmin = gmin.min(n[1][f::GAP]);
        }
        all_prim &= v0 || v1;
        if v0 && v1 {
            sec_min = sec_min.min(n[1 - j][f::GAP]);
        }
        smin = smin.min(n[j][f::S]);
        smax = smax.max(n[j][f::S]);
        tmax = tmax.max(n[j][f::T].abs());
    }
    Cell {
        gmin,
        sec_min,
        simple: all_prim && smax - smin < CLUSTER && tmax < STEEP,
        prim,
    }
}

impl ContactTable {
    /// Builds the tables by the direct search at every node (in parallel); a steep patch near
    /// contact is refined by up to `refine_steps` parabolic steps at lookup.
    pub fn build(geom: &Geometry, pb: &PatchBuilder, grid: Grid, refine_steps: usize) -> Self {
        let nodes: Vec<[Patch; 2]> = (0..grid.np * grid.ny)
            .into_par_iter()
            .map(|k| {
                let (ip, iy) = (k / grid.ny, k % grid.ny);
                let phi = grid.p0 + ip as f64 * grid.dp;
                let (sp, cp) = phi.sin_cos();
                let pose = SearchPose {
                    qy: grid.y0 + iy as f64 * grid.dy,
                    lx: 0.0,
                    sin_p: sp,
                    cos_p: cp,
                };
                let raw = geom.search(&pose);
                [pb.patch(&raw[0]), pb.patch(&raw[1])]
            })
            .collect();
        let cells = (0..grid.np * grid.ny)
            .map(|k| {
                let (ip, iy) = (k / grid.ny, k % grid.ny);
                if ip + 1 >= grid.np || iy + 1 >= grid.ny {
                    let n = &nodes[k];
                    return cell_of([n, n, n, n]);
                }
                cell_of(cell_nodes(&nodes, grid.ny, k))
            })
            .collect();
        ContactTable {
            grid,
            inv_dy: 1.0 / grid.dy,
            inv_dp: 1.0 / grid.dp,
            nodes,
            cells,
            refine_steps,
        }
    }

    /// Both patches for the search pose `pose` (roll `phi`, height of `Q` `qz`); `None` outside
    /// the grid.
    ///
    /// The node records' contact points `s_c` (up to two per node, four nodes around the query)
    /// are the candidates. The trace point of each at the actual pose (roll and yaw exact) is
    /// compared with the rail, `G_c = q_z(s_c) - z_r(Q_y + q_y(s_c))`: the smallest is the first
    /// patch, with the rail slope there as contact angle and the rest of that node's record;
    /// each `G_c` bounds the true minimum from above and the best is within second order in
    /// `s - s_c` of it, also where the contact point jumps. The best candidate at least SEP away
    /// in `s` is the second patch if the gap rises between the two (checked where the node
    /// had its highest gap between them). Shortcuts: far from contact (all node gaps more than SKIP
    /// clear) the node gaps are interpolated; on the tread with a single contact point per node
    /// within CLUSTER of each other the nearest node alone is a candidate. On steep patches
    /// (`|t| > STEEP`) within NEAR of contact parabolic steps in `s` follow, each of at most one
    /// wheel grid step, while they lower the gap, up to `refine_steps` of them (one by default;
    /// where wheel and rail nearly conform the gap is flat over millimetres and the nodes'
    /// points can lie several grid steps from its minimum). What these tests
    /// need of the four nodes (their smallest gap, primary slots, the one-candidate condition and
    /// the smallest secondary gap) is the cell's summary, computed when the tables are built, so
    /// that a lookup reads one summary instead of scanning the nodes (the same decisions: test
    /// `cell_summaries_decide_as_the_nodes`).
    #[inline]
    pub fn lookup(
        &self,
        geom: &Geometry,
        pose: &SearchPose,
        phi: f64,
        qz: f64,
        out: &mut [Patch; 2],
    ) -> bool {
        match self.locate(geom, pose, phi, qz, out) {
            Located::Outside => false,
            Located::Done => true,
            Located::One(p) => {
                one_candidate(geom, pose, qz, p, self.refine_steps, &mut out[0]);
                true
            }
        }
    }

    /// [`ContactTable::lookup`] of several wheels, in two passes: first each wheel's cell and
    /// the decisions that depend on it (the general cases completed there), then the patch
    /// records of the wheels with one candidate, whose computations are independent of each
    /// other and overlap in the processor. The results are those of [`ContactTable::lookup`]
    /// wheel by wheel (the same `locate` and `one_candidate`; `lookup` keeps its own two-line
    /// match because going through this with one wheel made a single lookup 25 % slower).
    #[inline]
    pub fn lookup_wheels<const N: usize>(
        &self,
        geom: &Geometry,
        poses: [(&SearchPose, f64, f64); N],
        out: &mut [[Patch; 2]; N],
    ) -> [bool; N] {
        let located: [Located; N] = std::array::from_fn(|w| {
            self.locate(geom, poses[w].0, poses[w].1, poses[w].2, &mut out[w])
        });
        let mut found = [false; N];
        for (w, l) in located.iter().enumerate() {
            found[w] = match l {
                Located::Outside => false,
                Located::Done => true,
                Located::One(p) => {
                    one_candidate(
                        geom,
                        poses[w].0,
                        poses[w].2,
                        p,
                        self.refine_steps,
                        &mut out[w][0],
                    );
                    true
                }
            };
        }
        found
    }

    /// The first part of [`ContactTable::lookup`]: the cell of the pose and what it decides.
    /// Outside the tables nothing is written; far from contact and in the general cases the
    /// records are complete in `out`; with one candidate `out[1]` is complete and `out[0]` is
    /// for [`one_candidate`] to fill from the node record returned.
    #[inline(always)]
    fn locate(
        &self,
        geom: &Geometry,
        pose: &SearchPose,
        phi: f64,
        qz: f64,
        out: &mut [Patch; 2],
    ) -> Located<'_> {
        let g = &self.grid;
        let fy = (pose.qy - g.y0) * self.inv_dy;
        let fp = (phi - g.p0) * self.inv_dp;
        if !(fy >= 0.0 && fp >= 0.0) {
            return Located::Outside;
        }
        let (iy, ip) = (index_of(fy), index_of(fp));
        if iy + 1 >= g.ny || ip + 1 >= g.np {
            return Located::Outside;
        }
        let (wy, wp) = (fy - iy as f64, fp - ip as f64);
        let k = ip * g.ny + iy;
        let nodes = cell_nodes(&self.nodes, g.ny, k);
        let w = [
            (1.0 - wy) * (1.0 - wp),
            wy * (1.0 - wp),
            (1.0 - wy) * wp,
            wy * wp,
        ];
        let rail = &geom.rail.samples;
        out[1][f::VALID] = 0.0;
        out[1][f::GAP] = 1.0;
        // the cell's summary; `Q_z + min(g) = min(Q_z + g)` (rounding is monotonic), so its
        // tests are those of every node's gaps
        let cell = &self.cells[k];
        let gmin = cell.gmin;
        let prim = cell.prim.map(usize::from);
        let secondary = qz + cell.sec_min < WINDOW;
        if !(qz + gmin <= SKIP) {
            out[0] = nodes[0][0];
            let wv: f64 = (0..4).map(|c| w[c] * nodes[c][0][f::VALID]).sum();
            out[0][f::GAP] = (0..4).map(|c| w[c] * nodes[c][0][f::GAP]).sum();
            out[0][f::VALID] = if wv >= 0.5 { 1.0 } else { 0.0 };
            return Located::Done;
        }
        if cell.simple && !secondary {
            // one candidate, the primary slot of the nearest node: no second patch
            let mut kbest = 0;
            for c in 1..4 {
                if w[c] > w[kbest] {
                    kbest = c;
                }
            }
            return Located::One(&nodes[kbest][prim[kbest]]);
        }
        // candidates (corner, slot) and their exact gaps
        let mut cand = [(0.0f64, 0.0f64, 0.0f64, 0usize, 0usize); 8];
        let mut nc = 0;
        for (c, node) in nodes.iter().enumerate() {
            for (j, p) in node.iter().enumerate() {
                if p[f::VALID] >= 0.5
                    && p[f::GAP] < FAR_GAP
                    && (j == prim[c] || qz + p[f::GAP] < WINDOW)
                {
                    cand[nc] = (0.0, 0.0, 0.0, c, j);
                    nc += 1;
                }
            }
        }
        if nc == 0 {
            out[0] = nodes[0][0];
            out[0][f::GAP] = 1.0;
            out[0][f::VALID] = 0.0;
            return Located::Done;
        }
        let mut a = 0;
        for i in 0..nc {
            let p = &nodes[cand[i].3][cand[i].4];
            let (qy_c, qz_c) = geom.trace_rt(pose, p[f::S], p[f::RAD], p[f::T]);
            cand[i].0 = qz_c - rail.value_or(pose.qy + qy_c, NO_RAIL);
            cand[i].1 = qy_c;
            cand[i].2 = qz_c;
            if cand[i].0 < cand[a].0 {
                a = i;
            }
        }
        let s_of = |i: usize| nodes[cand[i].3][cand[i].4][f::S];
        // the second patch: the lowest candidate at least SEP away from the first whose gap
        // rises between the two (checked where its node had its highest gap between them, else
        // at the midpoint; any rise, the candidate gaps being upper bounds of the minima)
        // (the gap there when it rises, for the shared-overlap rule of the forces)
        let separate = |i: usize| {
            let (lo, hi) = (s_of(a).min(s_of(i)), s_of(a).max(s_of(i)));
            let st = nodes[cand[i].3][cand[i].4][f::SBAR];
            let sm = if st > lo && st < hi {
                st
            } else {
                0.5 * (lo + hi)
            };
            geom.wheel.samples.eval(sm).and_then(|(h, dh, _)| {
                let (qy_m, qz_m) = geom.trace_rt(pose, sm, geom.r0 + h, -dh);
                let gm = qz_m - rail.value_or(pose.qy + qy_m, NO_RAIL);
                (gm > cand[a].0.max(cand[i].0)).then_some(gm)
            })
        };
        let mut b = usize::MAX;
        let mut gbar = 1.0;
        let mut tried = [false; 8];
        // (a single candidate has no second patch)
        for _ in 0..if nc > 1 { 3 } else { 0 } {
            let mut next = usize::MAX;
            for i in 0..nc {
                if !tried[i]
                    && (s_of(i) - s_of(a)).abs() > SEP
                    && (next == usize::MAX || cand[i].0 < cand[next].0)
                {
                    next = i;
                }
            }
            if next == usize::MAX {
                break;
            }
            tried[next] = true;
            if let Some(gm) = separate(next) {
                b = next;
                gbar = gm;
                break;
            }
        }
        let steps = self.refine_steps;
        let fill = |i: usize, o: &mut Patch| {
            let c = cand[i];
            fill(geom, pose, qz, &nodes[c.3][c.4], (c.0, c.1, c.2), steps, o);
        };
        if b == usize::MAX {
            fill(a, &mut out[0]);
        } else {
            // ordered by s
            let (i0, i1) = if s_of(b) < s_of(a) { (b, a) } else { (a, b) };
            fill(i0, &mut out[0]);
            fill(i1, &mut out[1]);
            out[0][f::GBAR] = gbar;
            out[1][f::GBAR] = gbar;
            if out[1][f::S] < out[0][f::S] {
                out.swap(0, 1);
            }
        }
        Located::Done
    }

    /// Memory held by the nodes and cell summaries (bytes).
    pub fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<[Patch; 2]>()
            + self.cells.len() * std::mem::size_of::<Cell>()
    }
}

/// What [`ContactTable::locate`] leaves to do.
enum Located<'a> {
    /// The pose is outside the tables.
    Outside,
    /// The records are complete.
    Done,
    /// One candidate, from this node record.
    One(&'a Patch),
}

/// The patch record of the single candidate `p` (a node's primary slot) at `pose`: its exact
/// gap at the node's wheel point, then [`fill`].
#[inline(always)]
fn one_candidate(
    geom: &Geometry,
    pose: &SearchPose,
    qz: f64,
    p: &Patch,
    steps: usize,
    o: &mut Patch,
) {
    fill(geom, pose, qz, p, candidate_gap(geom, pose, p), steps, o);
}

/// The exact gap, `Q_y` and `Q_z` `(gap, qy, qz)` of a candidate at its node's wheel point.
#[inline(always)]
fn candidate_gap(geom: &Geometry, pose: &SearchPose, p: &Patch) -> (f64, f64, f64) {
    let (qy_c, qz_c) = geom.trace_rt(pose, p[f::S], p[f::RAD], p[f::T]);
    let gap = qz_c - geom.rail.samples.value_or(pose.qy + qy_c, NO_RAIL);
    (gap, qy_c, qz_c)
}

/// A patch record from the node record `src` of a candidate with gap, `Q_y` and `Q_z`
/// `(gap, qy, qz_c)` at `pose` (height `qz`): the node's fields, field by field (GAP, QY, QZ,
/// SIN, COS and VALID are set here: inline moves instead of a call to copy the whole record),
/// a steep patch in or near contact refined by up to `steps` parabolic steps in `s`, the
/// contact angle from the rail slope.
#[inline(always)]
fn fill(
    geom: &Geometry,
    pose: &SearchPose,
    qz: f64,
    src: &Patch,
    (gap, qy, qz_c): (f64, f64, f64),
    steps: usize,
    o: &mut Patch,
) {
    let rail = &geom.rail.samples;
    for k in [
        f::T,
        f::S,
        f::RAD,
        f::XARM,
        f::INVG,
        f::K11,
        f::K22,
        f::K23,
        f::K33,
        f::AB,
        f::SBAR,
    ] {
        o[k] = src[k];
    }
    let (mut best, mut bq) = (gap, (qy, qz_c));
    // steep patch in or near contact: parabolic steps in s
    if o[f::T].abs() > STEEP && qz + best < NEAR {
        let wh = &geom.wheel.samples;
        let ev = |s: f64| {
            wh.eval(s).map(|(h, dh, _)| {
                let (qy_s, qz_s) = geom.trace_rt(pose, s, geom.r0 + h, -dh);
                (
                    qz_s - rail.value_or(pose.qy + qy_s, NO_RAIL),
                    qy_s,
                    qz_s,
                    h,
                    dh,
                )
            })
        };
        let ds = wh.dx;
        for _ in 0..steps {
            let s0 = o[f::S];
            let mut moved = false;
            if let (Some(m), Some(z), Some(p)) = (ev(s0 - ds), ev(s0), ev(s0 + ds)) {
                let den = m.0 - 2.0 * z.0 + p.0;
                if den > 0.0 && m.0 < FAR_GAP && p.0 < FAR_GAP {
                    let s1 = s0 + (0.5 * (m.0 - p.0) / den).clamp(-1.0, 1.0) * ds;
                    if let Some(r) = ev(s1) {
                        if r.0 < best {
                            best = r.0;
                            bq = (r.1, r.2);
                            o[f::S] = s1;
                            o[f::RAD] = geom.r0 + r.3;
                            o[f::T] = -r.4;
                            o[f::XARM] = o[f::RAD] * o[f::T] - s1;
                            moved = true;
                        }
                    }
                }
            }
            if !moved {
                break;
            }
        }
    }
    o[f::GAP] = best;
    o[f::QY] = bq.0;
    o[f::QZ] = bq.1;
    let dz = rail.slope_or_zero(pose.qy + bq.0);
    let nr = 1.0 / (1.0 + dz * dz).sqrt();
    o[f::SIN] = dz * nr;
    o[f::COS] = nr;
    o[f::VALID] = 1.0;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ContactConfig, NonlinearContact};

    /// The cell summaries decide as the four nodes' own tests would (written out node by node
    /// here, as `lookup` did before the summaries): same smallest gap, primary slots, one-
    /// candidate condition, and the same secondary-slot test at heights around each node's
    /// threshold.
    #[test]
    fn cell_summaries_decide_as_the_nodes() {
        let model = NonlinearContact::new(&ContactConfig::default()).unwrap();
        let t = model.table().unwrap();
        let g = t.grid;
        let (mut checked, mut with_secondary, mut simple) = (0, 0, 0);
        for ip in 0..g.np - 1 {
            for iy in 0..g.ny - 1 {
                let k = ip * g.ny + iy;
                let nodes = cell_nodes(&t.nodes, g.ny, k);
                let cell = &t.cells[k];
                let mut gmin = f64::INFINITY;
                let mut all_prim = true;
                let (mut smin, mut smax, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
                let mut thresholds = vec![0.0, -1e-3, 1e-3];
                // the non-primary gaps of the nodes with two valid slots
                let mut secondary_gaps = Vec::new();
                for (c, n) in nodes.iter().enumerate() {
                    let (v0, v1) = (n[0][f::VALID] >= 0.5, n[1][f::VALID] >= 0.5);
                    let j = usize::from(v1 && (!v0 || n[1][f::GAP] < n[0][f::GAP]));
                    assert_eq!(usize::from(cell.prim[c]), j, "cell {k} node {c}");
                    for (v, slot) in [(v0, 0), (v1, 1)] {
                        if v {
                            gmin = gmin.min(n[slot][f::GAP]);
                        }
                    }
                    all_prim &= v0 || v1;
                    smin = smin.min(n[j][f::S]);
                    smax = smax.max(n[j][f::S]);
                    tmax = tmax.max(n[j][f::T].abs());
                    if v0 && v1 {
                        secondary_gaps.push(n[1 - j][f::GAP]);
                        let q = WINDOW - n[1 - j][f::GAP];
                        thresholds.extend([q, q * (1.0 + 1e-15), q * (1.0 - 1e-15)]);
                    }
                }
                assert_eq!(cell.gmin.to_bits(), gmin.to_bits(), "cell {k}");
                let one = all_prim && smax - smin < CLUSTER && tmax < STEEP;
                assert_eq!(cell.simple, one, "cell {k}");
                simple += usize::from(one);
                for qz in thresholds {
                    // node by node, as lookup did
                    let secondary = secondary_gaps.iter().any(|g| qz + g < WINDOW);
                    assert_eq!(qz + cell.sec_min < WINDOW, secondary, "cell {k} qz {qz}");
                    with_secondary += usize::from(secondary);
                    checked += 1;
                }
            }
        }
        // the grid holds both kinds of cell, and secondary slots in reach
        assert!(
            simple > 1000 && simple < (g.np - 1) * (g.ny - 1),
            "{simple}"
        );
        assert!(with_secondary > 100, "{with_secondary} of {checked}");
    }
}
