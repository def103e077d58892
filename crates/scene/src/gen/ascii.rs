//! A top-down ASCII drawing of a house, for snapshot tests and for eyeballing plans.

use crate::{Class, House};

/// Most cells drawn along either axis, whatever `cell_m` asks for.
const MAX_CELLS: usize = 400;

/// The house seen from above, one character per `cell_m` square, +x to the right and +z down:
/// `#` wall at walking height, `+` doorway, `=` window, `.` floor, and a letter for each piece of
/// furniture standing on the floor: `B` bed, `T` table, `c` chair, `S` sofa, `K` counter, `A`
/// appliance, `W` toilet, `U` bathtub, `H` shower, `C` cabinet, `D` chest of drawers, `E`
/// shelving, `F` fireplace, `L` lamp, `P` plant, `s` other seating, `o` anything else. Empty for
/// an empty house or a cell size that is not positive.
///
/// ```
/// use sasra_scene::gen::{ascii_plan, generate, GenConfig};
/// let plan = ascii_plan(&generate(1, &GenConfig::default()), 0.5);
/// assert!(plan.contains('#') && plan.contains('+') && plan.contains('.'));
/// ```
pub fn ascii_plan(house: &House, cell_m: f32) -> String {
    let bounds = house.aabb();
    if bounds.is_empty() || !(cell_m.is_finite() && cell_m > 0.0) {
        return String::new();
    }
    let size = bounds.size();
    let cells = |len: f32| ((len / cell_m).ceil().max(1.0) as usize).min(MAX_CELLS);
    let mut canvas = Canvas {
        x0: bounds.min.x,
        z0: bounds.min.z,
        cell_m,
        nx: cells(size.x),
        nz: cells(size.z),
        chars: Vec::new(),
    };
    canvas.chars = vec![' '; canvas.nx * canvas.nz];
    for r in &house.rooms {
        canvas.fill(r.rect.x0, r.rect.x1, r.rect.z0, r.rect.z1, '.');
    }
    // Walls go over furniture: where a cell straddles a wall, the wall is what matters.
    for o in &house.objects {
        if o.aabb.min.y <= 0.01 && o.class != Class::DOOR {
            let b = &o.aabb;
            canvas.fill(b.min.x, b.max.x, b.min.z, b.max.z, letter(o.class));
        }
    }
    let at_walking_height = |min_y: f32, max_y: f32| min_y < 1.0 && max_y > 1.0;
    for s in house.solids.iter().filter(|s| s.class == Class::WALL) {
        if at_walking_height(s.aabb.min.y, s.aabb.max.y) {
            canvas.fill(s.aabb.min.x, s.aabb.max.x, s.aabb.min.z, s.aabb.max.z, '#');
        }
    }
    for d in &house.doors {
        let (c, half) = (d.center, d.width_m * 0.5);
        if d.wall_along_x {
            canvas.fill(c.x - half, c.x + half, c.z, c.z, '+');
        } else {
            canvas.fill(c.x, c.x, c.z - half, c.z + half, '+');
        }
    }
    for w in &house.windows {
        let b = &w.aabb;
        canvas.fill(b.min.x, b.max.x, b.min.z, b.max.z, '=');
    }
    canvas.render()
}

/// The letter drawn for furniture of a class.
fn letter(class: Class) -> char {
    match class {
        Class::BED => 'B',
        Class::TABLE => 'T',
        Class::CHAIR => 'c',
        Class::SOFA => 'S',
        Class::COUNTER => 'K',
        Class::APPLIANCES => 'A',
        Class::TOILET => 'W',
        Class::BATHTUB => 'U',
        Class::SHOWER => 'H',
        Class::CABINET => 'C',
        Class::CHEST_OF_DRAWERS => 'D',
        Class::SHELVING => 'E',
        Class::FIREPLACE => 'F',
        Class::LIGHTING => 'L',
        Class::PLANT => 'P',
        Class::SEATING => 's',
        _ => 'o',
    }
}

struct Canvas {
    x0: f32,
    z0: f32,
    cell_m: f32,
    nx: usize,
    nz: usize,
    chars: Vec<char>,
}

impl Canvas {
    /// Paints the cells whose centres lie in `x0..=x1` by `z0..=z1`; along an axis where the
    /// span is thinner than a cell (a wall, a doorway), the one cell holding its middle.
    fn fill(&mut self, x0: f32, x1: f32, z0: f32, z1: f32, ch: char) {
        let xs = self.span(x0 - self.x0, x1 - self.x0, self.nx);
        let zs = self.span(z0 - self.z0, z1 - self.z0, self.nz);
        for j in zs {
            for i in xs.clone() {
                self.chars[j * self.nx + i] = ch;
            }
        }
    }

    fn span(&self, lo: f32, hi: f32, n: usize) -> std::ops::Range<usize> {
        let c = self.cell_m;
        let first = (lo / c - 0.5).ceil().max(0.0) as usize;
        let end = (((hi / c - 0.5).floor() + 1.0).max(0.0) as usize).min(n);
        if first < end {
            return first..end;
        }
        let mid = (((lo + hi) * 0.5 / c).floor().max(0.0) as usize).min(n.saturating_sub(1));
        mid..(mid + 1).min(n)
    }

    fn render(&self) -> String {
        let rows: Vec<String> = self
            .chars
            .chunks(self.nx.max(1))
            .map(|row| row.iter().collect::<String>().trim_end().to_string())
            .collect();
        rows.join("\n")
    }
}
