//! Hand-built houses for tests, examples and benches, independent of the procedural
//! generator: rooms on a rectilinear plan, walls with door gaps and lintels, floor and ceiling
//! slabs, and furniture of every height class the navigation builder distinguishes (blocking,
//! low enough to step over, high enough to walk under).

use glam::Vec3;
use sasra_scene::{Aabb, Class, Door, House, Object, Rect, Rng, Room, RoomType, Solid};

/// A floor plan on a grid of wall centre lines: `xs` and `zs` are the lines (increasing), a
/// room covers the plan cells `i0..i1` x `j0..j1`, and a wall stands wherever two different
/// rooms (or a room and the outside) meet.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub xs: Vec<f32>,
    pub zs: Vec<f32>,
    pub rooms: Vec<PlanRoom>,
    pub doors: Vec<PlanDoor>,
    pub furniture: Vec<Furniture>,
    pub wall_thickness_m: f32,
    pub ceiling_height_m: f32,
    pub door_height_m: f32,
}

/// A room of a [`Plan`]: plan cells `i0..i1` x `j0..j1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanRoom {
    pub room_type: RoomType,
    pub cells: [usize; 4],
}

/// A doorway between two rooms in the `which`-th wall segment they share (in scan order,
/// clamped), its centre at `offset` (0..1) along the segment. An infinite width removes the
/// segment: an open passage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanDoor {
    pub rooms: [usize; 2],
    pub width_m: f32,
    pub offset: f32,
    pub which: usize,
}

/// What a piece of furniture is, which fixes its heights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FurnitureKind {
    /// 0.55 m high: blocks.
    Bed,
    /// A 0.7-0.75 m top on four legs: blocks its whole footprint.
    Table,
    /// 2.0 m high: blocks.
    Cabinet,
    /// 0.85 m high: blocks.
    Sofa,
    /// 0.01 m high: walked over.
    Rug,
    /// A 0.15 m platform: below the step height, walked over.
    LowStep,
    /// Mounted from 1.6 to 1.9 m: above the agent, walked under.
    WallShelf,
    /// 1.2 m high: blocks.
    Plant,
    /// 0.9 m high: blocks.
    Counter,
}

/// A piece of furniture standing on `[x0, z0, x1, z1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Furniture {
    pub kind: FurnitureKind,
    pub footprint: [f32; 4],
}

impl Plan {
    /// The house this plan describes.
    pub fn build(&self) -> House {
        let mut b = Builder::new(self);
        b.rooms_and_slabs();
        b.walls();
        b.furniture();
        b.house
    }

    fn room_at(&self, i: isize, j: isize) -> Option<usize> {
        self.rooms.iter().position(|r| {
            let [i0, j0, i1, j1] = r.cells.map(|c| c as isize);
            (i0..i1).contains(&i) && (j0..j1).contains(&j)
        })
    }

    fn room_rect(&self, r: &PlanRoom) -> Rect {
        let h = 0.5 * self.wall_thickness_m;
        let [i0, j0, i1, j1] = r.cells;
        Rect {
            x0: self.xs[i0] + h,
            z0: self.zs[j0] + h,
            x1: self.xs[i1] - h,
            z1: self.zs[j1] - h,
        }
    }
}

/// One wall segment between plan cells: along z at `x = line` from `a` to `b` when
/// `along_z`, else along x at `z = line`.
#[derive(Clone, Copy, Debug)]
struct Segment {
    along_z: bool,
    line: f32,
    a: f32,
    b: f32,
    rooms: (Option<usize>, Option<usize>),
}

struct Builder<'a> {
    plan: &'a Plan,
    house: House,
    next_instance: u32,
}

impl<'a> Builder<'a> {
    fn new(plan: &'a Plan) -> Builder<'a> {
        Builder {
            plan,
            house: House {
                seed: 0,
                generator: "sasra-nav testhouse".into(),
                ceiling_height_m: plan.ceiling_height_m,
                rooms: Vec::new(),
                doors: Vec::new(),
                windows: Vec::new(),
                objects: Vec::new(),
                solids: Vec::new(),
            },
            next_instance: 1,
        }
    }

    fn solid(&mut self, min: Vec3, max: Vec3, class: Class, instance: u32) {
        self.house.solids.push(Solid {
            aabb: Aabb::from_corners(min, max),
            class,
            instance,
            color: class.color(),
        });
    }

    fn instance(&mut self) -> u32 {
        self.next_instance += 1;
        self.next_instance - 1
    }

    /// Rooms, and per room a floor slab (top at y = 0) and a ceiling slab, both reaching to
    /// the wall centre lines so that doorways have floor.
    fn rooms_and_slabs(&mut self) {
        let (h, top) = (0.5 * self.plan.wall_thickness_m, self.plan.ceiling_height_m);
        for (id, r) in self.plan.rooms.iter().enumerate() {
            let rect = self.plan.room_rect(r);
            self.house.rooms.push(Room {
                id,
                room_type: r.room_type,
                rect,
            });
            let (x0, z0, x1, z1) = (rect.x0 - h, rect.z0 - h, rect.x1 + h, rect.z1 + h);
            let floor = self.instance();
            self.solid(
                Vec3::new(x0, -0.05, z0),
                Vec3::new(x1, 0.0, z1),
                Class::FLOOR,
                floor,
            );
            let ceiling = self.instance();
            self.solid(
                Vec3::new(x0, top, z0),
                Vec3::new(x1, top + 0.05, z1),
                Class::CEILING,
                ceiling,
            );
        }
    }

    fn segments(&self) -> Vec<Segment> {
        let p = self.plan;
        let (ni, nj) = (p.xs.len() as isize - 1, p.zs.len() as isize - 1);
        let mut out = Vec::new();
        for k in 0..=ni {
            for j in 0..nj {
                let rooms = (p.room_at(k - 1, j), p.room_at(k, j));
                let (a, b) = (p.zs[j as usize], p.zs[j as usize + 1]);
                out.push(Segment {
                    along_z: true,
                    line: p.xs[k as usize],
                    a,
                    b,
                    rooms,
                });
            }
        }
        for k in 0..=nj {
            for i in 0..ni {
                let rooms = (p.room_at(i, k - 1), p.room_at(i, k));
                let (a, b) = (p.xs[i as usize], p.xs[i as usize + 1]);
                out.push(Segment {
                    along_z: false,
                    line: p.zs[k as usize],
                    a,
                    b,
                    rooms,
                });
            }
        }
        out.retain(|s| s.rooms.0 != s.rooms.1);
        out
    }

    /// The door cut into segment `index` of `segs`, if any.
    fn door_of(&self, segs: &[Segment], index: usize) -> Option<PlanDoor> {
        let s = segs[index];
        self.plan.doors.iter().copied().find(|d| {
            let pair = |s: &Segment| {
                let want = (Some(d.rooms[0]), Some(d.rooms[1]));
                s.rooms == want || s.rooms == (want.1, want.0)
            };
            let shared: Vec<usize> = (0..segs.len()).filter(|k| pair(&segs[*k])).collect();
            pair(&s) && shared.get(d.which.min(shared.len().saturating_sub(1))) == Some(&index)
        })
    }

    fn walls(&mut self) {
        let segs = self.segments();
        for k in 0..segs.len() {
            let door = self.door_of(&segs, k);
            self.wall(segs[k], door);
        }
    }

    /// A wall segment's boxes: one whole box, or two beside the door gap and a lintel above.
    fn wall(&mut self, s: Segment, door: Option<PlanDoor>) {
        let (h, top) = (0.5 * self.plan.wall_thickness_m, self.plan.ceiling_height_m);
        let inst = self.instance();
        let Some(d) = door else {
            self.wall_box(s, s.a - h, s.b + h, 0.0, top, inst);
            return;
        };
        if d.width_m.is_infinite() {
            return;
        }
        let c = s.a + d.offset * (s.b - s.a);
        let (g0, g1) = (c - 0.5 * d.width_m, c + 0.5 * d.width_m);
        self.wall_box(s, s.a - h, g0, 0.0, top, inst);
        self.wall_box(s, g1, s.b + h, 0.0, top, inst);
        self.wall_box(s, g0, g1, self.plan.door_height_m, top, inst);
        let center = if s.along_z {
            Vec3::new(s.line, 0.0, c)
        } else {
            Vec3::new(c, 0.0, s.line)
        };
        self.house.doors.push(Door {
            rooms: [Some(d.rooms[0]), Some(d.rooms[1])],
            center,
            width_m: d.width_m,
            height_m: self.plan.door_height_m,
            wall_along_x: !s.along_z,
        });
    }

    fn wall_box(&mut self, s: Segment, a: f32, b: f32, y0: f32, y1: f32, inst: u32) {
        let h = 0.5 * self.plan.wall_thickness_m;
        let (lo, hi) = if s.along_z {
            (Vec3::new(s.line - h, y0, a), Vec3::new(s.line + h, y1, b))
        } else {
            (Vec3::new(a, y0, s.line - h), Vec3::new(b, y1, s.line + h))
        };
        self.solid(lo, hi, Class::WALL, inst);
    }

    fn furniture(&mut self) {
        for f in self.plan.furniture.clone() {
            let inst = self.instance();
            let [x0, z0, x1, z1] = f.footprint;
            let boxes = furniture_boxes(f);
            let class = boxes[0].1;
            let mut aabb = Aabb::empty();
            for (b, class) in boxes {
                aabb = aabb.union(&b);
                self.solid(b.min, b.max, class, inst);
            }
            let (cx, cz) = (0.5 * (x0 + x1), 0.5 * (z0 + z1));
            let room = self.house.room_at(cx, cz).map_or(0, |r| r.id);
            self.house.objects.push(Object {
                instance: inst,
                class,
                room,
                aabb,
            });
        }
    }
}

/// The boxes (and classes) of one piece of furniture.
fn furniture_boxes(f: Furniture) -> Vec<(Aabb, Class)> {
    let [x0, z0, x1, z1] = f.footprint;
    let slab = |y0: f32, y1: f32, class: Class| {
        (
            Aabb::from_corners(Vec3::new(x0, y0, z0), Vec3::new(x1, y1, z1)),
            class,
        )
    };
    match f.kind {
        FurnitureKind::Bed => vec![slab(0.0, 0.55, Class::BED)],
        FurnitureKind::Cabinet => vec![slab(0.0, 2.0, Class::CABINET)],
        FurnitureKind::Sofa => vec![slab(0.0, 0.85, Class::SOFA)],
        FurnitureKind::Rug => vec![slab(0.0, 0.01, Class::OBJECTS)],
        FurnitureKind::LowStep => vec![slab(0.0, 0.15, Class::MISC)],
        FurnitureKind::WallShelf => vec![slab(1.6, 1.9, Class::SHELVING)],
        FurnitureKind::Plant => vec![slab(0.0, 1.2, Class::PLANT)],
        FurnitureKind::Counter => vec![slab(0.0, 0.9, Class::COUNTER)],
        FurnitureKind::Table => {
            let mut v = vec![slab(0.7, 0.75, Class::TABLE)];
            let leg = 0.05;
            for (lx, lz) in [
                (x0, z0),
                (x1 - leg, z0),
                (x0, z1 - leg),
                (x1 - leg, z1 - leg),
            ] {
                let b =
                    Aabb::from_corners(Vec3::new(lx, 0.0, lz), Vec3::new(lx + leg, 0.7, lz + leg));
                v.push((b, Class::TABLE));
            }
            v
        }
    }
}

impl Plan {
    /// A plan with 0.1 m walls, a 2.7 m ceiling, 2.1 m doors and no furniture.
    pub fn new(xs: Vec<f32>, zs: Vec<f32>, rooms: Vec<PlanRoom>, doors: Vec<PlanDoor>) -> Plan {
        Plan {
            xs,
            zs,
            rooms,
            doors,
            furniture: Vec::new(),
            wall_thickness_m: 0.1,
            ceiling_height_m: 2.7,
            door_height_m: 2.1,
        }
    }
}

impl PlanRoom {
    /// A room over plan cells `i0..i1` x `j0..j1` (`cells = [i0, j0, i1, j1]`).
    pub fn new(room_type: RoomType, cells: [usize; 4]) -> PlanRoom {
        PlanRoom { room_type, cells }
    }
}

impl PlanDoor {
    /// A door between rooms `a` and `b` in the first wall segment they share.
    pub fn new(a: usize, b: usize, width_m: f32, offset: f32) -> PlanDoor {
        PlanDoor {
            rooms: [a, b],
            width_m,
            offset,
            which: 0,
        }
    }
}

impl Furniture {
    /// A piece of furniture on `[x0, z0] - [x1, z1]`.
    pub fn new(kind: FurnitureKind, x0: f32, z0: f32, x1: f32, z1: f32) -> Furniture {
        Furniture {
            kind,
            footprint: [x0, z0, x1, z1],
        }
    }
}

// Short names for the layouts below, which are mostly tables of numbers.
use Furniture as F;
use PlanDoor as D;
use PlanRoom as R;

/// One empty room whose floor inside the walls is `[0, width] x [0, depth]`.
pub fn open_room(width_m: f32, depth_m: f32) -> House {
    let h = 0.05;
    Plan::new(
        vec![-h, width_m + h],
        vec![-h, depth_m + h],
        vec![R::new(RoomType::LivingRoom, [0, 0, 1, 1])],
        vec![],
    )
    .build()
}

/// A 6 x 4 m room (`[0, 6] x [0, 4]`) with a thin inner wall at x = 3 from the north wall
/// (z = 0) to z = 2.5: the way from one side to the other goes round its end.
pub fn wall_room() -> House {
    let mut house = open_room(6.0, 4.0);
    house.solids.push(Solid {
        aabb: Aabb::from_corners(Vec3::new(2.95, 0.0, 0.0), Vec3::new(3.05, 2.7, 2.5)),
        class: Class::WALL,
        instance: 999,
        color: Class::WALL.color(),
    });
    house
}

/// Five rooms around a hallway, about 9 x 9.5 m: bedroom and office to the north, the
/// hallway across the middle, kitchen and living room to the south (connected to each other
/// too), with furniture of every height class.
pub fn five_rooms() -> House {
    use FurnitureKind::*;
    let mut p = Plan::new(
        vec![0.0, 4.5, 9.0],
        vec![0.0, 4.0, 5.5, 9.5],
        vec![
            R::new(RoomType::Bedroom, [0, 0, 1, 1]),
            R::new(RoomType::Office, [1, 0, 2, 1]),
            R::new(RoomType::Hallway, [0, 1, 2, 2]),
            R::new(RoomType::Kitchen, [0, 2, 1, 3]),
            R::new(RoomType::LivingRoom, [1, 2, 2, 3]),
        ],
        vec![
            D::new(0, 2, 0.9, 0.6),
            D::new(1, 2, 0.9, 0.3),
            D::new(3, 2, 1.0, 0.5),
            D::new(4, 2, 1.0, 0.7),
            D::new(3, 4, 0.9, 0.4),
        ],
    );
    p.furniture = vec![
        F::new(Bed, 0.3, 0.3, 2.3, 1.9),
        F::new(Cabinet, 3.6, 0.2, 4.3, 0.8),
        F::new(Rug, 1.0, 2.2, 3.0, 3.5),
        F::new(Table, 5.5, 1.2, 7.0, 2.2),
        F::new(WallShelf, 8.4, 0.5, 8.9, 3.5),
        F::new(Plant, 8.2, 4.2, 8.8, 4.8),
        F::new(Counter, 0.2, 5.8, 0.8, 8.5),
        F::new(Table, 2.0, 7.0, 3.0, 8.0),
        F::new(Sofa, 5.5, 8.4, 8.0, 9.3),
        F::new(LowStep, 6.0, 6.2, 7.0, 7.0),
        F::new(Cabinet, 8.3, 5.8, 8.9, 6.6),
    ];
    p.build()
}

/// An L-shaped corridor 1.2 m wide (north side and west side) leading to a 4.6 m room in the
/// south-east corner whose only door opens on the west corridor: from the far end of the north
/// corridor the way goes all round the L.
pub fn corridor_house() -> House {
    let mut p = Plan::new(
        vec![0.0, 1.3, 6.0],
        vec![0.0, 1.3, 6.0],
        vec![
            R::new(RoomType::Hallway, [0, 0, 2, 1]),
            R::new(RoomType::Hallway, [0, 1, 1, 2]),
            R::new(RoomType::Office, [1, 1, 2, 2]),
        ],
        vec![D::new(0, 1, f32::INFINITY, 0.5), D::new(1, 2, 0.9, 0.8)],
    );
    p.furniture = vec![
        F::new(FurnitureKind::Plant, 5.3, 0.15, 5.9, 0.55),
        F::new(FurnitureKind::Table, 3.0, 3.0, 4.5, 4.0),
    ];
    p.build()
}

/// A random house: a 2-3 x 2-3 grid of rooms 2.5-5 m wide, doors along a random spanning tree
/// (plus sometimes one more), and 0-3 random pieces of furniture per room kept clear of the
/// doorways. The same seed gives the same house.
pub fn random_house(seed: u64) -> House {
    let mut rng = Rng::new(seed);
    let (ni, nj) = (rng.range_usize(2, 4), rng.range_usize(2, 4));
    let xs = cumulative(&mut rng, ni);
    let zs = cumulative(&mut rng, nj);
    let types = [
        RoomType::Bedroom,
        RoomType::Kitchen,
        RoomType::Office,
        RoomType::LivingRoom,
    ];
    let rooms: Vec<PlanRoom> = (0..nj)
        .flat_map(|j| (0..ni).map(move |i| [i, j, i + 1, j + 1]))
        .map(|cells| R::new(types[(cells[0] + cells[1]) % types.len()], cells))
        .collect();
    let doors = random_doors(&mut rng, ni, nj);
    let mut p = Plan::new(xs, zs, rooms, doors);
    let house = p.build();
    p.furniture = random_furniture(&mut rng, &house);
    p.build()
}

fn cumulative(rng: &mut Rng, n: usize) -> Vec<f32> {
    let mut v = vec![0.0f32];
    for _ in 0..n {
        let w = (rng.range_f32(2.5, 5.0) * 20.0).round() / 20.0;
        v.push(v[v.len() - 1] + w);
    }
    v
}

/// Doors along a random spanning tree of the room grid (randomised Prim), plus one more half
/// of the time.
fn random_doors(rng: &mut Rng, ni: usize, nj: usize) -> Vec<PlanDoor> {
    let id = |i: usize, j: usize| j * ni + i;
    let mut edges = Vec::new();
    for j in 0..nj {
        for i in 0..ni {
            if i + 1 < ni {
                edges.push((id(i, j), id(i + 1, j)));
            }
            if j + 1 < nj {
                edges.push((id(i, j), id(i, j + 1)));
            }
        }
    }
    let mut inside = vec![false; ni * nj];
    inside[0] = true;
    let mut chosen = Vec::new();
    while chosen.len() + 1 < ni * nj {
        let frontier: Vec<(usize, usize)> = edges
            .iter()
            .copied()
            .filter(|(a, b)| inside[*a] != inside[*b])
            .collect();
        let Some(&(a, b)) = rng.choose(&frontier) else {
            break;
        };
        inside[a] = true;
        inside[b] = true;
        chosen.push((a, b));
    }
    if rng.chance(0.5) {
        let rest: Vec<(usize, usize)> = edges
            .iter()
            .copied()
            .filter(|e| !chosen.contains(e))
            .collect();
        if let Some(e) = rng.choose(&rest) {
            chosen.push(*e);
        }
    }
    chosen
        .into_iter()
        .map(|(a, b)| D::new(a, b, rng.range_f32(0.8, 1.1), rng.range_f32(0.3, 0.7)))
        .collect()
}

fn random_furniture(rng: &mut Rng, house: &House) -> Vec<Furniture> {
    use FurnitureKind::*;
    let kinds = [Bed, Table, Cabinet, Sofa, Rug, LowStep, WallShelf, Plant];
    let mut out = Vec::new();
    for r in &house.rooms {
        for _ in 0..rng.range_usize(0, 4) {
            let kind = kinds[rng.range_usize(0, kinds.len())];
            let (w, d) = (rng.range_f32(0.4, 1.8), rng.range_f32(0.4, 1.8));
            let (w, d) = (w.min(r.rect.width() - 0.4), d.min(r.rect.depth() - 0.4));
            let x0 = rng.range_f32(r.rect.x0 + 0.1, r.rect.x1 - 0.1 - w);
            let z0 = rng.range_f32(r.rect.z0 + 0.1, r.rect.z1 - 0.1 - d);
            let f = F::new(kind, x0, z0, x0 + w, z0 + d);
            if clear_of_doors(&f, house) {
                out.push(f);
            }
        }
    }
    out
}

/// True when the footprint keeps 0.9 m from every door centre.
fn clear_of_doors(f: &Furniture, house: &House) -> bool {
    let [x0, z0, x1, z1] = f.footprint;
    house.doors.iter().all(|d| {
        let dx = (x0 - d.center.x).max(d.center.x - x1).max(0.0);
        let dz = (z0 - d.center.z).max(d.center.z - z1).max(0.0);
        dx.hypot(dz) > 0.9
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_build_walls_doors_and_floors() {
        let h = five_rooms();
        assert_eq!(h.rooms.len(), 5);
        assert_eq!(h.doors.len(), 5);
        let floors = h.solids.iter().filter(|s| s.class == Class::FLOOR).count();
        assert_eq!(floors, 5);
        // The hallway spans two plan cells with no wall between them.
        assert!(h
            .room_at(4.5, 4.75)
            .is_some_and(|r| r.room_type == RoomType::Hallway));
        assert_eq!(corridor_house().doors.len(), 1);
    }

    #[test]
    fn random_houses_are_deterministic() {
        assert_eq!(random_house(3), random_house(3));
        assert_ne!(random_house(3), random_house(4));
    }
}
