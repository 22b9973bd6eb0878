//! The static set: a 2.5D grid of cell heights.

use glam::{DVec2, DVec3};

use super::check;
use crate::error::{Error, Result};

/// A 2.5D height map: `nx * ny` square cells of side `cell_size` metres, cell
/// `(i, j)` covering `x in [ox + i g, ox + (i+1) g]`, `y in [oy + j g, oy + (j+1) g]`
/// and standing as a solid box from `z = 0` to its height.
///
/// Heights are stored x-major: `heights[i * ny + j]` is cell `(i, j)`.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightMap {
    nx: usize,
    ny: usize,
    cell_size: f64,
    origin: DVec2,
    heights: Vec<f64>,
}

/// The cells of a map without their heights: where cell `(i, j)` is, and
/// which cell holds a point, the one lookup rule every part of vp4d uses
/// (the map, the conflict rule, the renderers). Small and `Copy`, so that
/// constraint sets can carry it instead of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellGrid {
    /// World position of the corner of cell (0, 0).
    pub origin: DVec2,
    /// Side of a cell, metres.
    pub cell_size: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
}

impl CellGrid {
    /// The cell coordinates of `(x, y)`, unbounded and not yet integers:
    /// `floor((x - ox) / g)`, `floor((y - oy) / g)`. A point on a shared
    /// edge belongs to the cell with the larger index.
    pub fn cell_coords(&self, x: f64, y: f64) -> (f64, f64) {
        (((x - self.origin.x) / self.cell_size).floor(), ((y - self.origin.y) / self.cell_size).floor())
    }

    /// The cell containing `(x, y)`, or `None` outside the grid (or NaN).
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let (fx, fy) = self.cell_coords(x, y);
        (fx.is_finite()
            && fy.is_finite()
            && fx >= 0.0
            && fy >= 0.0
            && (fx as usize) < self.nx
            && (fy as usize) < self.ny)
            .then_some((fx as usize, fy as usize))
    }

    /// The cell nearest to containing `(x, y)`: [`CellGrid::cell_at`] clamped
    /// into the grid (for ranges of cells around a point).
    pub fn cell_clamped(&self, x: f64, y: f64) -> (usize, usize) {
        let (fx, fy) = self.cell_coords(x, y);
        let clamp = |f: f64, n: usize| (f.max(0.0) as usize).min(n.saturating_sub(1));
        (clamp(fx, self.nx), clamp(fy, self.ny))
    }

    /// World position of the centre of cell `(i, j)`.
    pub fn cell_center(&self, i: usize, j: usize) -> DVec2 {
        self.origin + (DVec2::new(i as f64, j as f64) + 0.5) * self.cell_size
    }
}

/// Smallest accepted cell side in metres (a micrometre): below it a value is
/// a unit error, not a set.
pub const MIN_CELL_SIZE: f64 = 1e-6;

/// Largest accepted side in cells; larger maps are almost surely a unit error
/// and would make the lattice unwieldy.
pub const MAX_MAP_SIDE: usize = 1 << 14;

impl HeightMap {
    /// Validates and builds a height map. `heights` is x-major, metres, `>= 0`.
    pub fn new(nx: usize, ny: usize, cell_size: f64, origin: DVec2, heights: Vec<f64>) -> Result<Self> {
        if nx == 0 || nx > MAX_MAP_SIDE {
            return Err(Error::invalid("nx", nx, format!("must be within 1..={MAX_MAP_SIDE} cells")));
        }
        if ny == 0 || ny > MAX_MAP_SIDE {
            return Err(Error::invalid("ny", ny, format!("must be within 1..={MAX_MAP_SIDE} cells")));
        }
        check::in_range("cell_size", cell_size, MIN_CELL_SIZE, 1e6)?;
        check::finite("origin[0]", origin.x)?;
        check::finite("origin[1]", origin.y)?;
        if heights.len() != nx * ny {
            return Err(Error::invalid(
                "heights",
                format!("{} values", heights.len()),
                format!("expected nx * ny = {nx} * {ny} = {}", nx * ny),
            ));
        }
        // The field is named only for a bad cell: formatting one per cell
        // would cost more than the map's whole check.
        if let Some(k) = heights.iter().position(|h| !(h.is_finite() && *h >= 0.0)) {
            check::non_negative(&format!("heights[{}][{}]", k / ny, k % ny), heights[k])?;
        }
        Ok(HeightMap { nx, ny, cell_size, origin, heights })
    }

    /// A flat map (all heights 0).
    pub fn flat(nx: usize, ny: usize, cell_size: f64) -> Result<Self> {
        Self::new(nx, ny, cell_size, DVec2::ZERO, vec![0.0; nx * ny])
    }

    /// Number of cells along x.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Number of cells along y.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Side of a cell in metres.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// World position of the corner of cell (0, 0).
    pub fn origin(&self) -> DVec2 {
        self.origin
    }

    /// All heights, x-major (`[i * ny + j]`), metres.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// Height of cell `(i, j)` in metres. Panics when out of range (an
    /// internal invariant; use [`HeightMap::cell_at`] for user positions).
    pub fn height(&self, i: usize, j: usize) -> f64 {
        self.heights[i * self.ny + j]
    }

    /// World extent `(min corner, max corner)` in x, y.
    pub fn extent(&self) -> (DVec2, DVec2) {
        let size = DVec2::new(self.nx as f64, self.ny as f64) * self.cell_size;
        (self.origin, self.origin + size)
    }

    /// Highest cell in metres.
    pub fn max_height(&self) -> f64 {
        self.heights.iter().copied().fold(0.0, f64::max)
    }

    /// The map's cells without their heights.
    pub fn grid(&self) -> CellGrid {
        CellGrid { origin: self.origin, cell_size: self.cell_size, nx: self.nx, ny: self.ny }
    }

    /// The cell containing world point `(x, y)`, or `None` outside the map
    /// ([`CellGrid::cell_at`]).
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        self.grid().cell_at(x, y)
    }

    /// World position of the centre of cell `(i, j)`.
    pub fn cell_center(&self, i: usize, j: usize) -> DVec2 {
        self.grid().cell_center(i, j)
    }

    /// Whether cell `(i, j)` blocks a drone flying at altitude `z`: its top
    /// reaches the altitude (`height >= z`, the thesis's conservative rule).
    pub fn is_obstacle(&self, i: usize, j: usize, z: f64) -> bool {
        self.height(i, j) >= z
    }

    /// Signed distance from `p` to the nearest box of the map (negative
    /// inside one; cell (i, j) is the box over its footprint from z = 0 to
    /// its height), looking at the cells within `reach` metres of `p`'s
    /// cell: a box farther than the search is not seen, so the answer is
    /// capped at the search's radius, which keeps it a lower bound of the
    /// true distance (what a clearance proof needs).
    pub fn box_distance(&self, p: DVec3, reach: f64) -> f64 {
        let g = self.cell_size;
        let cells = (reach.max(0.0) / g).ceil() as i64 + 1;
        let (fi, fj) = self.grid().cell_coords(p.x, p.y);
        if !(fi.is_finite() && fj.is_finite()) {
            return f64::NAN;
        }
        let (ci, cj) = (fi as i64, fj as i64);
        let mut best = cells as f64 * g;
        for i in (ci - cells).max(0)..=(ci + cells).min(self.nx as i64 - 1) {
            for j in (cj - cells).max(0)..=(cj + cells).min(self.ny as i64 - 1) {
                let h = self.height(i as usize, j as usize);
                if h <= 0.0 {
                    continue;
                }
                let c = self.cell_center(i as usize, j as usize);
                let q = (p - DVec3::new(c.x, c.y, h / 2.0)).abs() - DVec3::new(g / 2.0, g / 2.0, h / 2.0);
                best = best.min(q.max(DVec3::ZERO).length() + q.max_element().min(0.0));
            }
        }
        best
    }

    /// Number of cells that block flight at altitude `z`.
    pub fn obstacle_count(&self, z: f64) -> usize {
        self.heights.iter().filter(|&&h| h >= z).count()
    }

    /// Number of cells with a non-zero height (anything that can occlude).
    pub fn occluder_count(&self) -> usize {
        self.heights.iter().filter(|&&h| h > 0.0).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_obstacles() {
        let mut h = vec![0.0; 6];
        h[3 + 2] = 5.0; // cell (1, 2) with ny = 3
        let m = HeightMap::new(2, 3, 2.0, DVec2::new(-1.0, 0.0), h).unwrap();
        assert_eq!(m.height(1, 2), 5.0);
        assert_eq!(m.cell_at(-1.0, 0.0), Some((0, 0)));
        assert_eq!(m.cell_at(2.99, 5.99), Some((1, 2)));
        assert_eq!(m.cell_at(3.0, 0.0), None);
        assert_eq!(m.cell_at(-1.01, 0.0), None);
        assert_eq!(m.cell_at(f64::NAN, 0.0), None);
        assert_eq!(m.cell_center(1, 2), DVec2::new(2.0, 5.0));
        assert!(m.is_obstacle(1, 2, 5.0));
        assert!(!m.is_obstacle(1, 2, 5.01));
        assert_eq!(m.obstacle_count(5.0), 1);
        assert_eq!(m.obstacle_count(0.0), 6);
        assert_eq!(m.occluder_count(), 1);
        assert_eq!(m.extent().1, DVec2::new(3.0, 6.0));
    }

    #[test]
    fn rejects_bad_values() {
        let e = HeightMap::new(2, 2, 1.0, DVec2::ZERO, vec![0.0, 1.0, f64::NAN, 0.0]).unwrap_err();
        assert_eq!(e.field(), "heights[1][0]");
        assert!(HeightMap::new(2, 2, -1.0, DVec2::ZERO, vec![0.0; 4]).is_err());
        assert!(HeightMap::new(2, 2, 1.0, DVec2::ZERO, vec![0.0; 3]).is_err());
        assert!(HeightMap::new(0, 2, 1.0, DVec2::ZERO, vec![]).is_err());
        assert!(HeightMap::new(1, 1, 1.0, DVec2::ZERO, vec![-0.5]).is_err());
    }
}
