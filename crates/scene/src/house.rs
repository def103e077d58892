//! What a procedural house is made of: its floor plan (rooms, doors, windows), the objects in it
//! and the solids (axis-aligned labelled boxes) its mesh is built from.
//!
//! The layout is kept beside the mesh because later stages need it: the navigation builder uses
//! the solids directly, and the instruction speaker names rooms, doorways and objects.

use crate::{Aabb, BoxFaces, Class, Mesh};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// The kinds of room a house has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoomType {
    Bedroom,
    Bathroom,
    Kitchen,
    LivingRoom,
    DiningRoom,
    Hallway,
    Office,
    Laundry,
}

impl RoomType {
    /// How a person names the room ("living room").
    pub fn name(self) -> &'static str {
        match self {
            RoomType::Bedroom => "bedroom",
            RoomType::Bathroom => "bathroom",
            RoomType::Kitchen => "kitchen",
            RoomType::LivingRoom => "living room",
            RoomType::DiningRoom => "dining room",
            RoomType::Hallway => "hallway",
            RoomType::Office => "office",
            RoomType::Laundry => "laundry room",
        }
    }
}

/// A rectangle on the floor plane: x from `x0` to `x1`, z from `z0` to `z1` (metres).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rect {
    pub x0: f32,
    pub z0: f32,
    pub x1: f32,
    pub z1: f32,
}

impl Rect {
    pub fn width(&self) -> f32 {
        self.x1 - self.x0
    }
    pub fn depth(&self) -> f32 {
        self.z1 - self.z0
    }
    pub fn area(&self) -> f32 {
        self.width() * self.depth()
    }
    /// True when `(x, z)` lies inside or on the boundary.
    pub fn contains(&self, x: f32, z: f32) -> bool {
        x >= self.x0 && x <= self.x1 && z >= self.z0 && z <= self.z1
    }
    pub fn center(&self) -> (f32, f32) {
        ((self.x0 + self.x1) * 0.5, (self.z0 + self.z1) * 0.5)
    }
}

/// One room of the floor plan; its floor is at y = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Room {
    /// Index of the room in [`House::rooms`].
    pub id: usize,
    pub room_type: RoomType,
    /// The floor inside the walls.
    pub rect: Rect,
}

/// A doorway: an opening in a wall between two rooms (or to the outside when `rooms[1]` is
/// `None`), with its centre on the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Door {
    pub rooms: [Option<usize>; 2],
    pub center: Vec3,
    pub width_m: f32,
    pub height_m: f32,
    /// True when the wall it pierces runs along x (so one walks through it along z).
    pub wall_along_x: bool,
}

/// A window in an outer wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub room: usize,
    pub aabb: Aabb,
    pub instance: u32,
}

/// A piece of furniture or a smaller object, possibly made of several solids.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// Instance id shared by this object's solids and faces.
    pub instance: u32,
    pub class: Class,
    pub room: usize,
    /// The box around all of the object's solids.
    pub aabb: Aabb,
}

/// An axis-aligned labelled box; the house's mesh is the union of its solids' faces.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Solid {
    pub aabb: Aabb,
    pub class: Class,
    pub instance: u32,
    pub color: [u8; 3],
}

/// A procedural house: the floor plan, its objects and the solids that make its mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct House {
    /// The seed it was generated from.
    pub seed: u64,
    /// The generator's version; a house file from another version is still read as it is.
    pub generator: String,
    pub ceiling_height_m: f32,
    pub rooms: Vec<Room>,
    pub doors: Vec<Door>,
    pub windows: Vec<Window>,
    pub objects: Vec<Object>,
    pub solids: Vec<Solid>,
}

impl House {
    /// The triangles of every solid, outward faces only; faces lying on the floor plane
    /// (y = 0 bottoms of things standing on the floor) are left out since nothing sees them.
    pub fn mesh(&self) -> Mesh {
        let mut mesh = Mesh::new();
        for s in &self.solids {
            let faces = BoxFaces {
                neg_y: s.aabb.min.y != 0.0 || s.class == Class::FLOOR,
                ..BoxFaces::ALL
            };
            mesh.push_box(&s.aabb, faces, s.class, s.instance, s.color);
        }
        mesh
    }

    /// The room whose floor holds `(x, z)`, if any.
    pub fn room_at(&self, x: f32, z: f32) -> Option<&Room> {
        self.rooms.iter().find(|r| r.rect.contains(x, z))
    }

    /// The box around every solid.
    pub fn aabb(&self) -> Aabb {
        self.solids
            .iter()
            .fold(Aabb::empty(), |acc, s| acc.union(&s.aabb))
    }

    /// The object with this instance id.
    pub fn object(&self, instance: u32) -> Option<&Object> {
        self.objects.iter().find(|o| o.instance == instance)
    }
}
