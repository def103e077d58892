//! A text picture of the grid, for snapshot tests and for looking at a scene in a terminal.

use super::{CellKind, NavGrid};

impl NavGrid {
    /// The grid as text, x to the right and z downwards (Habitat's top-down map): `.`
    /// navigable, `#` blocked, `:` floor the agent cannot stand on (too close to an obstacle or
    /// on a small island), ` ` no floor. Wider than 120 cells, it shows blocks of k x k cells,
    /// each drawn by the first kind present in the order `. # :`.
    pub fn to_ascii(&self) -> String {
        self.to_ascii_width(120)
    }

    /// As [`NavGrid::to_ascii`] with at most `max_cols` characters a line.
    pub fn to_ascii_width(&self, max_cols: usize) -> String {
        let g = &self.geom;
        let k = g.nx.div_ceil(max_cols.max(1)).max(1);
        let mut out = String::new();
        for bj in 0..g.nz.div_ceil(k) {
            let line: String = (0..g.nx.div_ceil(k))
                .map(|bi| self.block_char(bi, bj, k))
                .collect();
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }

    fn block_char(&self, bi: usize, bj: usize, k: usize) -> char {
        let g = &self.geom;
        let mut best = ' ';
        for j in bj * k..((bj + 1) * k).min(g.nz) {
            for i in bi * k..((bi + 1) * k).min(g.nx) {
                let c = match self.kind[j * g.nx + i] {
                    CellKind::Navigable => return '.',
                    CellKind::Blocked => '#',
                    CellKind::TooClose | CellKind::OtherIsland => ':',
                    CellKind::NoFloor => ' ',
                };
                if c == '#' || (c == ':' && best == ' ') {
                    best = c;
                }
            }
        }
        best
    }
}
