//! A synthetic house for tests and benchmarks, independent of the procedural generator: five
//! rooms on a 12 m x 9 m plan, floor and ceiling slabs, walls 0.1 m thick with doorways, and
//! furniture built of boxes (tables with chairs, shelves with books, beds, sofas, counters,
//! pictures, lamps), about 6,400 triangles, the size of a generated house.
//!
//! ```
//! let mesh = sasra_render::testscene::house();
//! assert!((6000..7000).contains(&mesh.len()));
//! ```

use glam::Vec3;
use sasra_scene::{Aabb, BoxFaces, Class, Mesh, Pose, Rng};

/// Wall height and thickness (m).
const WALL_H_M: f32 = 2.6;
const WALL_T_M: f32 = 0.1;
const DOOR_W_M: f32 = 0.9;
const DOOR_H_M: f32 = 2.1;

/// The rooms: `(x0, z0, x1, z1)` in metres.
const ROOMS: [[f32; 4]; 5] = [
    [0.0, 0.0, 6.0, 5.0],
    [6.0, 0.0, 12.0, 5.0],
    [0.0, 5.0, 4.0, 9.0],
    [4.0, 5.0, 7.0, 9.0],
    [7.0, 5.0, 12.0, 9.0],
];

/// Builds the house (deterministic).
pub fn house() -> Mesh {
    let mut b = Builder {
        mesh: Mesh::new(),
        rng: Rng::new(7),
        next_instance: 1,
    };
    for r in ROOMS {
        b.slabs(r);
    }
    b.walls();
    for (i, r) in ROOMS.into_iter().enumerate() {
        b.furnish(i, r);
    }
    b.mesh
}

/// Camera poses spread over the rooms, looking in eight directions: standing points 1 m in
/// from a room's corners and at its centre, none inside furniture at camera height.
pub fn poses(count: usize) -> Vec<Pose> {
    (0..count)
        .map(|i| {
            let r = ROOMS[i % ROOMS.len()];
            let spot = (i / ROOMS.len()) % 3;
            let (fx, fz) = [(0.2, 0.8), (0.5, 0.5), (0.8, 0.25)][spot];
            let x = r[0] + (r[2] - r[0]) * fx;
            let z = r[1] + (r[3] - r[1]) * fz;
            let yaw = (i % 8) as f32 * std::f32::consts::FRAC_PI_4 + 0.1;
            Pose::from_yaw(Vec3::new(x, 0.0, z), yaw)
        })
        .collect()
}

struct Builder {
    mesh: Mesh,
    rng: Rng,
    next_instance: u32,
}

impl Builder {
    fn solid(&mut self, lo: [f32; 3], hi: [f32; 3], class: Class, instance: u32, color: [u8; 3]) {
        let b = Aabb::from_corners(Vec3::from(lo), Vec3::from(hi));
        self.mesh
            .push_box(&b, BoxFaces::ALL, class, instance, color);
    }

    fn instance(&mut self) -> u32 {
        self.next_instance += 1;
        self.next_instance - 1
    }

    fn tint(&mut self, base: [u8; 3]) -> [u8; 3] {
        let k = self.rng.range_f32(0.8, 1.0);
        base.map(|c| (c as f32 * k) as u8)
    }

    fn slabs(&mut self, [x0, z0, x1, z1]: [f32; 4]) {
        let (floor, ceiling) = (self.instance(), self.instance());
        self.solid(
            [x0, -0.1, z0],
            [x1, 0.0, z1],
            Class::FLOOR,
            floor,
            [150, 120, 90],
        );
        let top = WALL_H_M;
        self.solid(
            [x0, top, z0],
            [x1, top + 0.1, z1],
            Class::CEILING,
            ceiling,
            [235, 235, 230],
        );
    }

    /// The outer walls and the inner ones with a doorway into every room.
    fn walls(&mut self) {
        // (fixed coordinate, from, to, along x?, doorway centres)
        let walls: [(f32, f32, f32, bool, &[f32]); 8] = [
            (0.0, 0.0, 12.0, true, &[]),
            (9.0, 0.0, 12.0, true, &[]),
            (0.0, 0.0, 9.0, false, &[]),
            (12.0, 0.0, 9.0, false, &[]),
            (5.0, 0.0, 12.0, true, &[2.0, 5.5, 9.5]),
            (6.0, 0.0, 5.0, false, &[2.5]),
            (4.0, 5.0, 9.0, false, &[]),
            (7.0, 5.0, 9.0, false, &[]),
        ];
        for (at, from, to, along_x, doors) in walls {
            let id = self.instance();
            let mut start = from;
            for &d in doors {
                let (gap0, gap1) = (d - DOOR_W_M / 2.0, d + DOOR_W_M / 2.0);
                self.wall_piece(at, (start, gap0), (0.0, WALL_H_M), along_x, id);
                self.wall_piece(at, (gap0, gap1), (DOOR_H_M, WALL_H_M), along_x, id);
                start = gap1;
            }
            self.wall_piece(at, (start, to), (0.0, WALL_H_M), along_x, id);
        }
    }

    /// A piece of the wall at `at` spanning `(from, to)` along it and `(y0, y1)` in height.
    fn wall_piece(
        &mut self,
        at: f32,
        (from, to): (f32, f32),
        (y0, y1): (f32, f32),
        along_x: bool,
        id: u32,
    ) {
        let (a, b) = (at - WALL_T_M / 2.0, at + WALL_T_M / 2.0);
        let (lo, hi) = if along_x {
            ([from, y0, a], [to, y1, b])
        } else {
            ([a, y0, from], [b, y1, to])
        };
        self.solid(lo, hi, Class::WALL, id, [210, 205, 195]);
    }

    fn furnish(&mut self, room: usize, [x0, z0, x1, z1]: [f32; 4]) {
        let (cx, cz) = ((x0 + x1) / 2.0, (z0 + z1) / 2.0);
        self.table_with_chairs(cx + 0.6, cz - 0.6);
        self.shelf_with_books(x0 + 0.2, z1 - 0.5);
        match room {
            0 => self.sofa(x0 + 0.6, z0 + 1.5),
            1 => self.counter(x1 - 0.4, z0 + 0.5, z1 - 1.5),
            2 => self.bed(x0 + 1.2, z0 + 0.8),
            3 => self.counter(x1 - 0.4, z0 + 1.5, z1 - 0.5),
            _ => self.sofa(x1 - 1.4, z0 + 0.5),
        }
        let pictures = ((x1 - x0) / 1.2) as usize;
        for k in 0..pictures {
            let x = x0 + 0.6 + k as f32 * 1.2;
            self.picture(x, z0 + WALL_T_M / 2.0);
        }
        self.lamp(x1 - 0.5, z1 - 0.5);
    }

    fn table_with_chairs(&mut self, x: f32, z: f32) {
        let id = self.instance();
        let c = self.tint([120, 80, 40]);
        self.solid(
            [x - 0.6, 0.72, z - 0.4],
            [x + 0.6, 0.76, z + 0.4],
            Class::TABLE,
            id,
            c,
        );
        for (dx, dz) in [(-0.55, -0.35), (0.55, -0.35), (-0.55, 0.35), (0.55, 0.35)] {
            let (lx, lz) = (x + dx, z + dz);
            self.solid(
                [lx - 0.03, 0.0, lz - 0.03],
                [lx + 0.03, 0.72, lz + 0.03],
                Class::TABLE,
                id,
                c,
            );
        }
        for (dx, dz, back) in [
            (-0.3, -0.7, -1.0),
            (0.3, -0.7, -1.0),
            (-0.3, 0.7, 1.0),
            (0.3, 0.7, 1.0),
        ] {
            self.chair(x + dx, z + dz, back);
        }
        for k in 0..6 {
            let ox = x - 0.45 + 0.18 * k as f32;
            self.small_object(ox, 0.76, z - 0.1 + 0.04 * (k % 3) as f32);
        }
    }

    /// A chair whose back is on the `back_dz` side (-1 or +1 along z).
    fn chair(&mut self, x: f32, z: f32, back_dz: f32) {
        let id = self.instance();
        let c = self.tint([90, 60, 30]);
        self.solid(
            [x - 0.22, 0.43, z - 0.22],
            [x + 0.22, 0.47, z + 0.22],
            Class::CHAIR,
            id,
            c,
        );
        for (dx, dz) in [(-0.19, -0.19), (0.19, -0.19), (-0.19, 0.19), (0.19, 0.19)] {
            let (lx, lz) = (x + dx, z + dz);
            self.solid(
                [lx - 0.02, 0.0, lz - 0.02],
                [lx + 0.02, 0.43, lz + 0.02],
                Class::CHAIR,
                id,
                c,
            );
        }
        let bz = z + back_dz * 0.2;
        self.solid(
            [x - 0.22, 0.47, bz - 0.02],
            [x + 0.22, 0.95, bz + 0.02],
            Class::CHAIR,
            id,
            c,
        );
    }

    /// A shelf against a wall at `x` (its back), centred on `z`, with books on each board.
    fn shelf_with_books(&mut self, x: f32, z: f32) {
        let id = self.instance();
        let c = self.tint([160, 130, 90]);
        let (w, d) = (0.45, 0.35);
        self.solid(
            [x, 0.0, z - w],
            [x + d, 2.0, z - w + 0.03],
            Class::SHELVING,
            id,
            c,
        );
        self.solid(
            [x, 0.0, z + w - 0.03],
            [x + d, 2.0, z + w],
            Class::SHELVING,
            id,
            c,
        );
        self.solid(
            [x, 0.0, z - w],
            [x + 0.02, 2.0, z + w],
            Class::SHELVING,
            id,
            c,
        );
        for board in 0..5 {
            let y = 0.1 + board as f32 * 0.45;
            self.solid(
                [x, y, z - w],
                [x + d, y + 0.03, z + w],
                Class::SHELVING,
                id,
                c,
            );
            if board < 4 {
                self.books(x + 0.03, y + 0.03, z - w + 0.05, z + w - 0.05);
            }
        }
    }

    fn books(&mut self, x: f32, y: f32, z0: f32, z1: f32) {
        let mut z = z0;
        while z + 0.08 < z1 {
            let id = self.instance();
            let thick = self.rng.range_f32(0.03, 0.06);
            let tall = self.rng.range_f32(0.18, 0.3);
            let c = self.tint([60, 90, 160]);
            self.solid(
                [x, y, z],
                [x + 0.25, y + tall, z + thick],
                Class::OBJECTS,
                id,
                c,
            );
            z += thick + 0.02;
        }
    }

    fn small_object(&mut self, x: f32, y: f32, z: f32) {
        let id = self.instance();
        let h = self.rng.range_f32(0.05, 0.25);
        let c = self.tint([200, 60, 60]);
        self.solid(
            [x - 0.04, y, z - 0.04],
            [x + 0.04, y + h, z + 0.04],
            Class::OBJECTS,
            id,
            c,
        );
    }

    fn sofa(&mut self, x: f32, z: f32) {
        let id = self.instance();
        let c = self.tint([70, 110, 80]);
        self.solid(
            [x - 0.45, 0.0, z - 1.0],
            [x + 0.45, 0.4, z + 1.0],
            Class::SOFA,
            id,
            c,
        );
        self.solid(
            [x - 0.45, 0.4, z - 1.0],
            [x - 0.25, 0.85, z + 1.0],
            Class::SOFA,
            id,
            c,
        );
        self.solid(
            [x - 0.25, 0.4, z - 1.0],
            [x + 0.45, 0.6, z - 0.85],
            Class::SOFA,
            id,
            c,
        );
        self.solid(
            [x - 0.25, 0.4, z + 0.85],
            [x + 0.45, 0.6, z + 1.0],
            Class::SOFA,
            id,
            c,
        );
        for k in 0..3 {
            let cz = z - 0.57 + 0.57 * k as f32;
            let cushion = self.instance();
            self.solid(
                [x - 0.22, 0.4, cz - 0.27],
                [x + 0.4, 0.52, cz + 0.27],
                Class::CUSHION,
                cushion,
                [200, 190, 150],
            );
        }
    }

    fn counter(&mut self, x: f32, z0: f32, z1: f32) {
        let id = self.instance();
        self.solid(
            [x - 0.3, 0.0, z0],
            [x + 0.3, 0.9, z1],
            Class::COUNTER,
            id,
            [180, 180, 175],
        );
        let sink = self.instance();
        let zc = (z0 + z1) / 2.0;
        self.solid(
            [x - 0.2, 0.9, zc - 0.25],
            [x + 0.2, 0.95, zc + 0.25],
            Class::SINK,
            sink,
            [220, 220, 230],
        );
        for k in 0..4 {
            let cabinet = self.instance();
            let z = z0 + (z1 - z0) * k as f32 / 4.0;
            let top = z + (z1 - z0) / 4.0 - 0.02;
            self.solid(
                [x - 0.3, 1.5, z],
                [x + 0.3, 2.2, top],
                Class::CABINET,
                cabinet,
                [140, 100, 70],
            );
        }
    }

    fn bed(&mut self, x: f32, z: f32) {
        let id = self.instance();
        self.solid(
            [x - 0.8, 0.0, z - 1.0],
            [x + 0.8, 0.35, z + 1.0],
            Class::BED,
            id,
            [120, 100, 90],
        );
        self.solid(
            [x - 0.75, 0.35, z - 0.95],
            [x + 0.75, 0.55, z + 0.95],
            Class::BED,
            id,
            [230, 230, 240],
        );
        self.solid(
            [x - 0.8, 0.0, z - 1.05],
            [x + 0.8, 1.1, z - 0.98],
            Class::BED,
            id,
            [120, 100, 90],
        );
        for dx in [-0.4, 0.4] {
            let pillow = self.instance();
            self.solid(
                [x + dx - 0.3, 0.55, z - 0.9],
                [x + dx + 0.3, 0.68, z - 0.55],
                Class::CUSHION,
                pillow,
                [245, 245, 250],
            );
        }
    }

    /// A picture on the wall whose inner face is at `z` (facing +z).
    fn picture(&mut self, x: f32, z: f32) {
        let id = self.instance();
        let c = self.tint([180, 60, 140]);
        self.solid(
            [x - 0.3, 1.3, z],
            [x + 0.3, 1.7, z + 0.03],
            Class::PICTURE,
            id,
            c,
        );
    }

    fn lamp(&mut self, x: f32, z: f32) {
        let id = self.instance();
        self.solid(
            [x - 0.03, 0.0, z - 0.03],
            [x + 0.03, 1.5, z + 0.03],
            Class::LIGHTING,
            id,
            [60, 60, 60],
        );
        self.solid(
            [x - 0.2, 1.5, z - 0.2],
            [x + 0.2, 1.8, z + 0.2],
            Class::LIGHTING,
            id,
            [250, 240, 200],
        );
    }
}
