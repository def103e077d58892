//! Furniture in its own frame, and the quarter turns that stand it in a room.
//!
//! An item's own frame has x across its width, z from its back (0, against a wall) to its
//! front, and y up from the floor; turning it by quarter turns keeps every box axis-aligned.

use super::super::color::Rgb;
use super::super::plan::Side;
use crate::{Aabb, Class, Rect};
use glam::Vec3;

/// Where an item's own frame lies in the room: the room point its origin lands on, and how
/// many quarter turns take its front (+z) to the room's: 0 faces +z, 1 faces +x, 2 faces -z,
/// 3 faces -x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(in crate::gen) struct Frame {
    pub ox: f32,
    pub oz: f32,
    pub turns: u8,
}

impl Frame {
    /// The room point of the local floor point `(lx, lz)`.
    pub fn point(&self, lx: f32, lz: f32) -> (f32, f32) {
        match self.turns % 4 {
            0 => (self.ox + lx, self.oz + lz),
            1 => (self.ox + lz, self.oz - lx),
            2 => (self.ox - lx, self.oz - lz),
            _ => (self.ox - lz, self.oz + lx),
        }
    }

    /// The room box of the local box `lo..hi`.
    pub fn boxed(&self, lo: Vec3, hi: Vec3) -> Aabb {
        let (ax, az) = self.point(lo.x, lo.z);
        let (bx, bz) = self.point(hi.x, hi.z);
        Aabb {
            min: Vec3::new(ax.min(bx), lo.y, az.min(bz)),
            max: Vec3::new(ax.max(bx), hi.y, az.max(bz)),
        }
    }

    /// The frame that stands a footprint `width_m` wide with its back flat on the wall at
    /// `side` of `rect`, its extent along the wall starting at `a_m`. The back lands on the
    /// wall's coordinate exactly (no arithmetic on it), so it touches the wall without
    /// overlapping it.
    pub fn against(rect: &Rect, side: Side, a_m: f32, width_m: f32) -> Frame {
        match side {
            Side::MinZ => Frame {
                ox: a_m,
                oz: rect.z0,
                turns: 0,
            },
            Side::MinX => Frame {
                ox: rect.x0,
                oz: a_m + width_m,
                turns: 1,
            },
            Side::MaxZ => Frame {
                ox: a_m + width_m,
                oz: rect.z1,
                turns: 2,
            },
            Side::MaxX => Frame {
                ox: rect.x1,
                oz: a_m,
                turns: 3,
            },
        }
    }

    /// The frame that centres a `width_m` by `depth_m` footprint on `(cx, cz)`.
    pub fn centred(cx: f32, cz: f32, width_m: f32, depth_m: f32, turns: u8) -> Frame {
        let at_origin = Frame {
            ox: 0.0,
            oz: 0.0,
            turns,
        };
        let (ex, ez) = at_origin.point(width_m * 0.5, depth_m * 0.5);
        Frame {
            ox: cx - ex,
            oz: cz - ez,
            turns,
        }
    }

    /// The wall a frame made by [`Frame::against`] backs onto.
    pub fn back_side(&self) -> Side {
        match self.turns % 4 {
            0 => Side::MinZ,
            1 => Side::MinX,
            2 => Side::MaxZ,
            _ => Side::MaxX,
        }
    }
}

/// One box of an item, with its own class (a lamp's shade and base are both lighting, a
/// basket's clothes are clothes) and colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(in crate::gen) struct Part {
    pub lo: Vec3,
    pub hi: Vec3,
    pub class: Class,
    pub color: Rgb,
}

impl Part {
    pub fn aabb(&self) -> Aabb {
        Aabb {
            min: self.lo,
            max: self.hi,
        }
    }
}

/// One object: the boxes that make it, all sharing its instance id once placed.
#[derive(Clone, Debug, PartialEq)]
pub(in crate::gen) struct Item {
    pub class: Class,
    /// Flat on a wall or hung from the ceiling (pictures, curtains, door leaves, lamps): kept
    /// out of the walkable-floor check and the floor-cover budget.
    pub decor: bool,
    pub parts: Vec<Part>,
}

impl Item {
    pub fn new(class: Class) -> Item {
        Item {
            class,
            decor: false,
            parts: Vec::new(),
        }
    }

    pub fn decor(class: Class) -> Item {
        Item {
            decor: true,
            ..Item::new(class)
        }
    }

    /// Adds a box of the item's own class.
    pub fn with(self, lo: [f32; 3], hi: [f32; 3], color: Rgb) -> Item {
        let class = self.class;
        self.with_class(class, lo, hi, color)
    }

    /// Adds a box of another class.
    pub fn with_class(mut self, class: Class, lo: [f32; 3], hi: [f32; 3], color: Rgb) -> Item {
        self.parts.push(Part {
            lo: Vec3::from(lo),
            hi: Vec3::from(hi),
            class,
            color,
        });
        self
    }

    /// This item slid by `(dx, dz)` in its own frame.
    pub fn moved(&self, dx: f32, dz: f32) -> Item {
        self.framed(&Frame {
            ox: dx,
            oz: dz,
            turns: 0,
        })
    }

    /// This item with every box taken through `frame`.
    pub fn framed(&self, frame: &Frame) -> Item {
        let parts = self
            .parts
            .iter()
            .map(|p| {
                let b = frame.boxed(p.lo, p.hi);
                Part {
                    lo: b.min,
                    hi: b.max,
                    ..*p
                }
            })
            .collect();
        Item {
            parts,
            ..self.clone()
        }
    }

    /// The box around every part.
    pub fn bounds(&self) -> Aabb {
        self.parts
            .iter()
            .fold(Aabb::empty(), |acc, p| acc.union(&p.aabb()))
    }

    /// True when some part stands on the floor.
    pub fn on_floor(&self) -> bool {
        self.parts.iter().any(|p| p.lo.y <= 1e-4)
    }
}

/// Items placed together in one frame (a bed with its nightstands and pillows), over a
/// footprint of `width_m` by `depth_m` in that frame.
#[derive(Clone, Debug, PartialEq)]
pub(in crate::gen) struct Group {
    pub width_m: f32,
    pub depth_m: f32,
    pub items: Vec<Item>,
}

impl Group {
    pub fn one(width_m: f32, depth_m: f32, item: Item) -> Group {
        Group {
            width_m,
            depth_m,
            items: vec![item],
        }
    }

    /// This group slid by `dx` along its width, for hanging a picture centred over a sofa.
    pub fn shifted(&self, dx: f32) -> Group {
        Group {
            items: self.items.iter().map(|it| it.moved(dx, 0.0)).collect(),
            ..self.clone()
        }
    }
}
