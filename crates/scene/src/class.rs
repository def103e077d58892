//! The 40 semantic classes of Matterport3D's mpcat40 list, as Habitat's MP3D scenes use them.

use serde::{Deserialize, Serialize};

/// Names of the mpcat40 classes, indexed by class id (0 = void, 1..=40 the categories).
pub const NAMES: [&str; 41] = [
    "void",
    "wall",
    "floor",
    "chair",
    "door",
    "table",
    "picture",
    "cabinet",
    "cushion",
    "window",
    "sofa",
    "bed",
    "curtain",
    "chest_of_drawers",
    "plant",
    "sink",
    "stairs",
    "ceiling",
    "toilet",
    "stool",
    "towel",
    "mirror",
    "tv_monitor",
    "shower",
    "column",
    "bathtub",
    "counter",
    "fireplace",
    "lighting",
    "beam",
    "railing",
    "shelving",
    "blinds",
    "gym_equipment",
    "seating",
    "board_panel",
    "furniture",
    "appliances",
    "clothes",
    "objects",
    "misc",
];

/// The mpcat40 palette (Matterport's `mpcat40.tsv` hex colours), indexed by class id.
pub const COLORS: [[u8; 3]; 41] = [
    [0xff, 0xff, 0xff],
    [0xae, 0xc7, 0xe8],
    [0x70, 0x80, 0x90],
    [0x98, 0xdf, 0x8a],
    [0xc5, 0xb0, 0xd5],
    [0xff, 0x7f, 0x0e],
    [0xd6, 0x27, 0x28],
    [0x1f, 0x77, 0xb4],
    [0xbc, 0xbd, 0x22],
    [0xff, 0x98, 0x96],
    [0x2c, 0xa0, 0x2c],
    [0xe3, 0x77, 0xc2],
    [0xde, 0x9e, 0xd6],
    [0x94, 0x67, 0xbd],
    [0x8c, 0xa2, 0x52],
    [0x84, 0x3c, 0x39],
    [0x9e, 0xda, 0xe5],
    [0x9c, 0x9e, 0xde],
    [0xe7, 0x96, 0x9c],
    [0x63, 0x79, 0x39],
    [0x8c, 0x56, 0x4b],
    [0xdb, 0xdb, 0x8d],
    [0xd6, 0x61, 0x6b],
    [0xce, 0xdb, 0x9c],
    [0xe7, 0xba, 0x52],
    [0x39, 0x3b, 0x79],
    [0xa5, 0x51, 0x94],
    [0xad, 0x49, 0x4a],
    [0xb5, 0xcf, 0x6b],
    [0x52, 0x54, 0xa3],
    [0xbd, 0x9e, 0x39],
    [0xc4, 0x9c, 0x94],
    [0xf7, 0xb6, 0xd2],
    [0x6b, 0x6e, 0xcf],
    [0xff, 0xbb, 0x78],
    [0xc7, 0xc7, 0xc7],
    [0x8c, 0x6d, 0x31],
    [0xe7, 0xcb, 0x94],
    [0xce, 0x6d, 0xbd],
    [0x17, 0xbe, 0xcf],
    [0x7f, 0x7f, 0x7f],
];

/// Number of real classes (1..=40); the semantic map's multi-hot vectors have this length.
pub const NUM_CLASSES: usize = 40;

/// An mpcat40 class id: 0 is void, 1..=40 the categories in the order of [`NAMES`].
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct Class(pub u8);

impl Class {
    pub const VOID: Class = Class(0);
    pub const WALL: Class = Class(1);
    pub const FLOOR: Class = Class(2);
    pub const CHAIR: Class = Class(3);
    pub const DOOR: Class = Class(4);
    pub const TABLE: Class = Class(5);
    pub const PICTURE: Class = Class(6);
    pub const CABINET: Class = Class(7);
    pub const CUSHION: Class = Class(8);
    pub const WINDOW: Class = Class(9);
    pub const SOFA: Class = Class(10);
    pub const BED: Class = Class(11);
    pub const CURTAIN: Class = Class(12);
    pub const CHEST_OF_DRAWERS: Class = Class(13);
    pub const PLANT: Class = Class(14);
    pub const SINK: Class = Class(15);
    pub const STAIRS: Class = Class(16);
    pub const CEILING: Class = Class(17);
    pub const TOILET: Class = Class(18);
    pub const STOOL: Class = Class(19);
    pub const TOWEL: Class = Class(20);
    pub const MIRROR: Class = Class(21);
    pub const TV_MONITOR: Class = Class(22);
    pub const SHOWER: Class = Class(23);
    pub const COLUMN: Class = Class(24);
    pub const BATHTUB: Class = Class(25);
    pub const COUNTER: Class = Class(26);
    pub const FIREPLACE: Class = Class(27);
    pub const LIGHTING: Class = Class(28);
    pub const BEAM: Class = Class(29);
    pub const RAILING: Class = Class(30);
    pub const SHELVING: Class = Class(31);
    pub const BLINDS: Class = Class(32);
    pub const GYM_EQUIPMENT: Class = Class(33);
    pub const SEATING: Class = Class(34);
    pub const BOARD_PANEL: Class = Class(35);
    pub const FURNITURE: Class = Class(36);
    pub const APPLIANCES: Class = Class(37);
    pub const CLOTHES: Class = Class(38);
    pub const OBJECTS: Class = Class(39);
    pub const MISC: Class = Class(40);

    /// The class with this id, if it is one of the 41 (void included).
    ///
    /// ```
    /// use sasra_scene::Class;
    /// assert_eq!(Class::from_id(14), Some(Class::PLANT));
    /// assert_eq!(Class::from_id(41), None);
    /// ```
    pub fn from_id(id: u32) -> Option<Class> {
        if (id as usize) < NAMES.len() {
            Some(Class(id as u8))
        } else {
            None
        }
    }

    /// The class with this mpcat40 name (exact, lower case, as in [`NAMES`]).
    ///
    /// ```
    /// use sasra_scene::Class;
    /// assert_eq!(Class::from_name("tv_monitor"), Some(Class::TV_MONITOR));
    /// assert_eq!(Class::from_name("television"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Class> {
        NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Class(i as u8))
    }

    /// The mpcat40 name, `"void"` for 0.
    pub fn name(self) -> &'static str {
        NAMES.get(self.0 as usize).copied().unwrap_or("void")
    }

    /// The mpcat40 palette colour of this class.
    pub fn color(self) -> [u8; 3] {
        COLORS.get(self.0 as usize).copied().unwrap_or(COLORS[0])
    }

    /// The class id as an index (0..=40).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_unique() {
        for (i, name) in NAMES.iter().enumerate() {
            assert_eq!(Class::from_name(name), Some(Class(i as u8)));
        }
        assert_eq!(Class::MISC.index(), NUM_CLASSES);
        assert_eq!(Class::TV_MONITOR.name(), "tv_monitor");
    }
}
