//! Pictures of the map: text for snapshot tests, RGB for reports.

use crate::{Cell, SemanticMap};
use sasra_scene::{Class, Pose};

/// The letter [`SemanticMap::to_ascii`] draws for class id `id`: `a..z` for 1..=26 (wall,
/// 1, is drawn `#` instead), `A..N` for 27..=40, `0..9` for 41..=50, `*` beyond.
///
/// ```
/// use sasra_map::class_letter;
/// use sasra_scene::Class;
/// assert_eq!((class_letter(Class::TABLE), class_letter(Class::MISC)), ('e', 'N'));
/// ```
pub fn class_letter(class: Class) -> char {
    let id = class.0;
    match id {
        1..=26 => (b'a' + id - 1) as char,
        27..=40 => (b'A' + id - 27) as char,
        41..=50 => (b'0' + id - 41) as char,
        _ => '*',
    }
}

/// The character of one cell: ' ' unseen, '.' free, '#' an obstacle that is wall or has no
/// class, else the letter of its dominant class.
fn cell_char(c: Cell) -> char {
    match c.dominant_class() {
        _ if c.is_unseen() => ' ',
        _ if c.is_free() => '.',
        None | Some(Class::WALL) => '#',
        Some(class) => class_letter(class),
    }
}

impl SemanticMap {
    /// A text picture of the `2r x 2r` egocentric crop at `pose`, one character per cell
    /// (see [`class_letter`]: ' ' unseen, '.' free, '#' wall or unlabelled obstacle), framed by
    /// `+--+` and `|` so blank edges stay visible. Row 0 is farthest ahead, column 0 farthest
    /// left; '^' marks crop cell (`r - 1`, `r`), the one ahead-right of the agent's position
    /// (which is the corner of the four central cells).
    pub fn to_ascii(&self, pose: &Pose) -> String {
        let side = self.cfg.crop_side_cells();
        let r = self.cfg.radius_cells as usize;
        let cells = self.egocentric_cells(pose);
        let border = format!("+{}+\n", "-".repeat(side));
        let mut s = border.clone();
        for (row, line) in cells.chunks_exact(side).enumerate() {
            s.push('|');
            for (col, &c) in line.iter().enumerate() {
                s.push(if (row, col) == (r - 1, r) {
                    '^'
                } else {
                    cell_char(c)
                });
            }
            s.push_str("|\n");
        }
        s.push_str(&border);
        s
    }

    /// The `2r x 2r` egocentric crop at `pose` as RGB8 `(side, side, pixels)`, in the
    /// orientation of [`Self::to_ascii`] (row 0 farthest ahead) and the colours of
    /// [`Self::to_rgb`]: what SLAM-T's map tokens are pooled from.
    pub fn egocentric_rgb(&self, pose: &Pose) -> (u32, u32, Vec<u8>) {
        let side = self.cfg.crop_side_cells() as u32;
        let rgb = self
            .egocentric_cells(pose)
            .iter()
            .flat_map(|&c| cell_color(c))
            .collect();
        (side, side, rgb)
    }

    /// The global grid as RGB8 `(width, height, pixels)`, one pixel per cell, row 0 at the
    /// grid's -z edge, column 0 at its -x edge: unseen white, free the floor's palette colour,
    /// obstacles their dominant class's mpcat40 colour ([`sasra_scene::class::COLORS`]),
    /// unlabelled obstacles dark grey.
    pub fn to_rgb(&self) -> (u32, u32, Vec<u8>) {
        let n = self.size_cells() as u32;
        let rgb = self.cells.iter().flat_map(|&c| cell_color(c)).collect();
        (n, n, rgb)
    }
}

fn cell_color(c: Cell) -> [u8; 3] {
    match c.dominant_class() {
        _ if c.is_unseen() => [255; 3],
        _ if c.is_free() => Class::FLOOR.color(),
        None => [64; 3],
        Some(class) => class.color(),
    }
}
