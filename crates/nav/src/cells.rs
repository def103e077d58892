//! The grid's geometry: which cell holds a point, where a cell lies.

/// Placement of a regular grid on the floor plane: cell `(i, j)` covers
/// `x in [origin_x_m + i s, origin_x_m + (i + 1) s)` and likewise for z; cells are stored
/// row-major (`index = j * nx + i`, rows along z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridGeom {
    /// x of the grid's corner with the smallest coordinates (m).
    pub origin_x_m: f32,
    /// z of that corner (m).
    pub origin_z_m: f32,
    /// Side of a cell (m).
    pub cell_size_m: f32,
    /// Cells along x.
    pub nx: usize,
    /// Cells along z.
    pub nz: usize,
}

impl GridGeom {
    /// A grid aligned to multiples of the cell size, covering `[x0, x1] x [z0, z1]` plus
    /// `margin` cells on every side. Alignment makes grids built from the same scene by
    /// different builders coincide cell for cell.
    pub(crate) fn covering(bounds: [f32; 4], cell_size_m: f32, margin: usize) -> GridGeom {
        let [x0, z0, x1, z1] = bounds;
        let s = cell_size_m;
        let (i0, k0) = ((x0 / s).floor(), (z0 / s).floor());
        let (i1, k1) = ((x1 / s).ceil(), (z1 / s).ceil());
        let m = margin as f32;
        GridGeom {
            origin_x_m: (i0 - m) * s,
            origin_z_m: (k0 - m) * s,
            cell_size_m: s,
            nx: ((i1 - i0).max(1.0) + 2.0 * m) as usize,
            nz: ((k1 - k0).max(1.0) + 2.0 * m) as usize,
        }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.nx * self.nz
    }

    /// True for a grid without cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell holding `(x, z)`; `None` off the grid or for NaN.
    #[inline]
    pub fn cell_of(&self, x: f32, z: f32) -> Option<(usize, usize)> {
        let fx = (x - self.origin_x_m) / self.cell_size_m;
        let fz = (z - self.origin_z_m) / self.cell_size_m;
        if fx >= 0.0 && fz >= 0.0 && fx < self.nx as f32 && fz < self.nz as f32 {
            Some((fx as usize, fz as usize))
        } else {
            None
        }
    }

    /// The index of the cell holding `(x, z)`.
    #[inline]
    pub fn index_of(&self, x: f32, z: f32) -> Option<usize> {
        self.cell_of(x, z).map(|(i, j)| j * self.nx + i)
    }

    /// Column and row of a cell index.
    #[inline]
    pub fn coords(&self, index: usize) -> (usize, usize) {
        (index % self.nx, index / self.nx)
    }

    /// The centre of cell `index` as `(x, z)`.
    #[inline]
    pub fn center(&self, index: usize) -> (f32, f32) {
        let (i, j) = self.coords(index);
        self.center_ij(i, j)
    }

    /// The centre of cell `(i, j)` as `(x, z)`.
    #[inline]
    pub fn center_ij(&self, i: usize, j: usize) -> (f32, f32) {
        (
            self.origin_x_m + (i as f32 + 0.5) * self.cell_size_m,
            self.origin_z_m + (j as f32 + 0.5) * self.cell_size_m,
        )
    }

    /// The cell's square as `[x0, z0, x1, z1]`.
    pub fn rect(&self, index: usize) -> [f32; 4] {
        let (i, j) = self.coords(index);
        let s = self.cell_size_m;
        let x0 = self.origin_x_m + i as f32 * s;
        let z0 = self.origin_z_m + j as f32 * s;
        [x0, z0, x0 + s, z0 + s]
    }

    /// The distance from `(x, z)` to the square of cell `index` (0 inside it).
    #[inline]
    pub fn distance_to_cell(&self, x: f32, z: f32, index: usize) -> f32 {
        let (cx, cz) = self.center(index);
        let h = 0.5 * self.cell_size_m;
        let dx = ((x - cx).abs() - h).max(0.0);
        let dz = ((z - cz).abs() - h).max(0.0);
        (dx * dx + dz * dz).sqrt()
    }

    /// Cell columns whose centres lie in `[x0, x1]`, clamped to the grid (empty when none).
    pub(crate) fn centers_between_x(&self, x0: f32, x1: f32) -> std::ops::Range<usize> {
        centers_between(x0, x1, self.origin_x_m, self.cell_size_m, self.nx)
    }

    /// Cell rows whose centres lie in `[z0, z1]`, clamped to the grid.
    pub(crate) fn centers_between_z(&self, z0: f32, z1: f32) -> std::ops::Range<usize> {
        centers_between(z0, z1, self.origin_z_m, self.cell_size_m, self.nz)
    }

    /// Cell columns holding some point of `[x0, x1]` (cells are half-open, as in `cell_of`),
    /// clamped to the grid.
    pub(crate) fn cells_touching_x(&self, x0: f32, x1: f32) -> std::ops::Range<usize> {
        touching(x0, x1, self.origin_x_m, self.cell_size_m, self.nx)
    }

    /// Cell rows holding some point of `[z0, z1]`, clamped to the grid.
    pub(crate) fn cells_touching_z(&self, z0: f32, z1: f32) -> std::ops::Range<usize> {
        touching(z0, z1, self.origin_z_m, self.cell_size_m, self.nz)
    }
}

fn clamp_range(lo: f32, hi: f32, n: usize) -> std::ops::Range<usize> {
    // NaN bounds fail every comparison and give an empty range too.
    if lo.is_nan() || hi.is_nan() || lo > hi || hi < 0.0 || lo >= n as f32 {
        return 0..0;
    }
    let a = lo.max(0.0) as usize;
    let b = (hi.min(n as f32 - 1.0) as usize + 1).min(n);
    a..b
}

fn centers_between(a: f32, b: f32, origin: f32, s: f32, n: usize) -> std::ops::Range<usize> {
    clamp_range(
        ((a - origin) / s - 0.5).ceil(),
        ((b - origin) / s - 0.5).floor(),
        n,
    )
}

fn touching(a: f32, b: f32, origin: f32, s: f32, n: usize) -> std::ops::Range<usize> {
    clamp_range(((a - origin) / s).floor(), ((b - origin) / s).floor(), n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom() -> GridGeom {
        GridGeom {
            origin_x_m: -1.0,
            origin_z_m: 2.0,
            cell_size_m: 0.5,
            nx: 4,
            nz: 3,
        }
    }

    #[test]
    fn cells_and_centres_agree() {
        let g = geom();
        for idx in 0..g.len() {
            let (x, z) = g.center(idx);
            assert_eq!(g.index_of(x, z), Some(idx));
        }
        assert_eq!(g.cell_of(-1.01, 2.0), None);
        assert_eq!(g.cell_of(f32::NAN, 2.0), None);
        assert_eq!(g.cell_of(0.999, 3.49), Some((3, 2)));
    }

    #[test]
    fn ranges_clamp() {
        let g = geom();
        assert_eq!(g.centers_between_x(-0.75, 0.25), 0..3);
        assert_eq!(g.centers_between_x(-0.7, 0.2), 1..2);
        assert_eq!(g.cells_touching_x(-0.5, -0.5), 1..2);
        assert_eq!(g.cells_touching_x(-0.6, -0.5), 0..2);
        assert_eq!(g.cells_touching_x(-9.0, 9.0), 0..4);
        assert_eq!(g.cells_touching_z(9.0, 10.0), 0..0);
        assert_eq!(g.distance_to_cell(-1.0, 2.0, g.len() - 1), 3.25f32.sqrt());
    }
}
