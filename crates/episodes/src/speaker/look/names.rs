//! What a person calls a thing, by its class, the room it stands in and its measurements.

use super::Measure;
use sasra_scene::{Class, RoomType};

/// One name of a thing, with its plural (empty where the vocabulary has none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::speaker) struct Name {
    pub one: &'static str,
    pub many: &'static str,
}

const fn n(one: &'static str, many: &'static str) -> Name {
    Name { one, many }
}

const CHAIR: &[Name] = &[n("chair", "chairs"), n("seat", "seats")];
const ARMCHAIR: &[Name] = &[
    n("armchair", "armchairs"),
    n("arm chair", "arm chairs"),
    n("easy chair", ""),
    n("chair", "chairs"),
];
const DESK_CHAIR: &[Name] = &[
    n("desk chair", "desk chairs"),
    n("office chair", "office chairs"),
    n("chair", "chairs"),
];
const TABLE: &[Name] = &[n("table", "tables")];
const COFFEE_TABLE: &[Name] = &[
    n("coffee table", "coffee tables"),
    n("low table", "low tables"),
];
const SIDE_TABLE: &[Name] = &[
    n("side table", "side tables"),
    n("end table", "end tables"),
    n("accent table", "accent tables"),
];
const DESK: &[Name] = &[
    n("desk", "desks"),
    n("computer desk", "computer desks"),
    n("work desk", ""),
    n("writing desk", ""),
];
const DINING_TABLE: &[Name] = &[
    n("dining table", "dining tables"),
    n("dinner table", ""),
    n("table", "tables"),
];
const KITCHEN_TABLE: &[Name] = &[
    n("kitchen table", "kitchen tables"),
    n("dining table", "dining tables"),
    n("breakfast table", ""),
    n("table", "tables"),
];
const PICTURE: &[Name] = &[
    n("picture", "pictures"),
    n("painting", "paintings"),
    n("framed picture", "framed pictures"),
    n("artwork", "artworks"),
    n("picture frame", "picture frames"),
    n("piece of art", "pieces of art"),
];
const CABINET: &[Name] = &[
    n("cabinet", "cabinets"),
    n("storage cabinet", "storage cabinets"),
    n("storage unit", "storage units"),
];
const KITCHEN_CUPBOARD: &[Name] = &[
    n("cupboard", "cupboards"),
    n("kitchen cabinet", "kitchen cabinets"),
    n("upper cabinet", "upper cabinets"),
];
const WARDROBE: &[Name] = &[
    n("wardrobe", ""),
    n("armoire", ""),
    n("cabinet", "cabinets"),
];
const CUPBOARD: &[Name] = &[
    n("cupboard", "cupboards"),
    n("wall cabinet", "wall cabinets"),
    n("upper cabinet", "upper cabinets"),
];
const VANITY: &[Name] = &[
    n("vanity", ""),
    n("bathroom cabinet", ""),
    n("cabinet", "cabinets"),
];
const TV_STAND: &[Name] = &[
    n("tv stand", ""),
    n("media cabinet", "media cabinets"),
    n("entertainment center", ""),
    n("cabinet", "cabinets"),
];
const BUFFET: &[Name] = &[n("buffet", ""), n("credenza", ""), n("cabinet", "cabinets")];
const CONSOLE: &[Name] = &[
    n("console", ""),
    n("hallway cabinet", ""),
    n("hall cabinet", ""),
    n("cabinet", "cabinets"),
];
const SOFA: &[Name] = &[n("couch", "couches"), n("sofa", "sofas"), n("settee", "")];
const LOVESEAT: &[Name] = &[
    n("loveseat", ""),
    n("love seat", ""),
    n("couch", "couches"),
    n("sofa", "sofas"),
];
const BED: &[Name] = &[n("bed", "beds")];
const NIGHTSTAND: &[Name] = &[n("nightstand", "")];
const DRESSER: &[Name] = &[
    n("dresser", "dressers"),
    n("chest of drawers", ""),
    n("set of drawers", ""),
    n("bureau", ""),
];
const PLANT: &[Name] = &[
    n("plant", "plants"),
    n("potted plant", "potted plants"),
    n("houseplant", ""),
    n("planter", "planters"),
    n("indoor plant", ""),
    n("plant pot", "plant pots"),
];
const SMALL_PLANT: &[Name] = &[
    n("small plant", "small plants"),
    n("little plant", ""),
    n("tiny plant", ""),
    n("potted plant", "potted plants"),
];
const BATHROOM_SINK: &[Name] = &[
    n("sink", "sinks"),
    n("bathroom sink", ""),
    n("basin", ""),
    n("wash basin", ""),
];
const KITCHEN_SINK: &[Name] = &[n("sink", "sinks"), n("kitchen sink", "")];
const TOILET: &[Name] = &[n("toilet", "")];
const STOOL: &[Name] = &[n("stool", "stools")];
const TOWEL: &[Name] = &[n("towel", "towels"), n("hand towel", "hand towels")];
const MIRROR: &[Name] = &[n("mirror", "mirrors"), n("wall mirror", "")];
/// A bathroom's mirror: the generator hangs one only over the vanity.
const BATHROOM_MIRROR: &[Name] = &[
    n("mirror", "mirrors"),
    n("bathroom mirror", ""),
    n("vanity mirror", ""),
];
const TV: &[Name] = &[
    n("tv", ""),
    n("television", "televisions"),
    n("tv screen", ""),
    n("flat screen tv", ""),
    n("widescreen tv", ""),
    n("tv set", ""),
    n("television set", ""),
];
const COMPUTER: &[Name] = &[
    n("computer", "computers"),
    n("computer screen", "computer screens"),
    n("screen", "screens"),
    n("desktop computer", ""),
    n("pc", ""),
];
const SHOWER: &[Name] = &[
    n("shower", "showers"),
    n("shower stall", ""),
    n("shower area", ""),
    n("walk-in shower", ""),
];
const BATHTUB: &[Name] = &[
    n("bathtub", "bathtubs"),
    n("tub", "tubs"),
    n("bath", ""),
    n("bath tub", ""),
];
const COUNTER: &[Name] = &[
    n("counter", "counters"),
    n("kitchen counter", ""),
    n("countertop", "countertops"),
    n("counter top", "counter tops"),
];
const FIREPLACE: &[Name] = &[n("fireplace", "fireplaces"), n("fireplace mantel", "")];
const BOOKSHELF: &[Name] = &[
    n("bookshelf", "bookshelves"),
    n("bookcase", "bookcases"),
    n("shelving unit", "shelving units"),
    n("book shelf", "book shelves"),
    n("set of shelves", "sets of shelves"),
];
const WALL_SHELF: &[Name] = &[
    n("shelf", "shelves"),
    n("wall shelf", ""),
    n("high shelf", ""),
];
const OTTOMAN: &[Name] = &[
    n("ottoman", "ottomans"),
    n("footstool", ""),
    n("footrest", ""),
];
const BENCH: &[Name] = &[n("bench", "benches"), n("hall bench", "")];
const GYM: &[Name] = &[n("exercise equipment", ""), n("exercise machine", "")];
const FRIDGE: &[Name] = &[n("fridge", ""), n("refrigerator", "")];
const STOVE: &[Name] = &[
    n("stove", "stoves"),
    n("oven", "ovens"),
    n("cooker", ""),
    n("stove top", ""),
];
const MICROWAVE: &[Name] = &[n("microwave", "microwaves"), n("microwave oven", "")];
const KETTLE: &[Name] = &[n("kettle", ""), n("tea kettle", "")];
const WASHER: &[Name] = &[
    n("washing machine", "washing machines"),
    n("washer", ""),
    n("laundry machine", "laundry machines"),
    n("clothes washer", ""),
];
const FLOOR_LAMP: &[Name] = &[
    n("floor lamp", ""),
    n("lamp", "lamps"),
    n("standing lamp", ""),
];
const TABLE_LAMP: &[Name] = &[n("lamp", "lamps"), n("small lamp", "small lamps")];
const BEDSIDE_LAMP: &[Name] = &[
    n("lamp", "lamps"),
    n("small lamp", "small lamps"),
    n("bedside lamp", "bedside lamps"),
];
const WHITEBOARD: &[Name] = &[
    n("whiteboard", ""),
    n("white board", ""),
    n("board", "boards"),
    n("dry erase board", ""),
    n("marker board", ""),
];
const CEILING_LAMP: &[Name] = &[
    n("ceiling lamp", ""),
    n("overhead lamp", ""),
    n("hanging lamp", ""),
    n("light fixture", ""),
    n("ceiling fixture", ""),
];
const PENDANT: &[Name] = &[
    n("pendant lamp", ""),
    n("hanging lamp", ""),
    n("chandelier", ""),
];
pub(super) const WINDOW: &[Name] = &[n("window", "windows")];
const CUSHION: &[Name] = &[
    n("pillow", "pillows"),
    n("cushion", "cushions"),
    n("throw pillow", "throw pillows"),
];
const CURTAIN: &[Name] = &[n("curtain", "curtains"), n("drapery", "drapes")];

/// Every name table.
pub(in crate::speaker) const ALL_NAMES: &[&[Name]] = &[
    CHAIR,
    ARMCHAIR,
    DESK_CHAIR,
    TABLE,
    COFFEE_TABLE,
    SIDE_TABLE,
    DESK,
    DINING_TABLE,
    KITCHEN_TABLE,
    PICTURE,
    CABINET,
    WARDROBE,
    CUPBOARD,
    KITCHEN_CUPBOARD,
    VANITY,
    TV_STAND,
    BUFFET,
    CONSOLE,
    SOFA,
    LOVESEAT,
    BED,
    NIGHTSTAND,
    DRESSER,
    PLANT,
    SMALL_PLANT,
    BATHROOM_SINK,
    KITCHEN_SINK,
    TOILET,
    STOOL,
    TOWEL,
    MIRROR,
    TV,
    COMPUTER,
    SHOWER,
    BATHTUB,
    COUNTER,
    FIREPLACE,
    BOOKSHELF,
    WALL_SHELF,
    OTTOMAN,
    BENCH,
    GYM,
    FRIDGE,
    STOVE,
    MICROWAVE,
    KETTLE,
    WASHER,
    FLOOR_LAMP,
    TABLE_LAMP,
    BEDSIDE_LAMP,
    CEILING_LAMP,
    PENDANT,
    BATHROOM_MIRROR,
    WHITEBOARD,
    WINDOW,
    CUSHION,
    CURTAIN,
];

/// The names of an object of `class` so measured in a room of type `room`; empty for things
/// nobody names (walls, trinkets, door trim, ceiling lamps).
pub(super) fn names(class: Class, room: RoomType, m: Measure) -> &'static [Name] {
    let hung = m.bottom > 1.2;
    match class {
        Class::CHAIR if m.short >= 0.7 => ARMCHAIR,
        Class::CHAIR if room == RoomType::Office => DESK_CHAIR,
        Class::CHAIR => CHAIR,
        Class::TABLE => table_names(room, m),
        Class::PICTURE => PICTURE,
        Class::CABINET => cabinet_names(room, m),
        Class::SOFA if m.long <= 1.5 => LOVESEAT,
        Class::SOFA => SOFA,
        Class::BED => BED,
        Class::CHEST_OF_DRAWERS if m.long <= 0.5 => NIGHTSTAND,
        Class::CHEST_OF_DRAWERS => DRESSER,
        Class::PLANT if m.height >= 0.5 => PLANT,
        Class::PLANT => SMALL_PLANT,
        Class::SINK if room == RoomType::Kitchen => KITCHEN_SINK,
        Class::SINK => BATHROOM_SINK,
        Class::TOILET => TOILET,
        Class::STOOL => STOOL,
        Class::TOWEL => TOWEL,
        Class::MIRROR if room == RoomType::Bathroom => BATHROOM_MIRROR,
        Class::MIRROR => MIRROR,
        Class::TV_MONITOR if matches!(room, RoomType::Office | RoomType::Bedroom) => COMPUTER,
        Class::TV_MONITOR => TV,
        Class::SHOWER => SHOWER,
        Class::BATHTUB => BATHTUB,
        Class::COUNTER => COUNTER,
        Class::FIREPLACE => FIREPLACE,
        Class::SHELVING if hung => WALL_SHELF,
        Class::SHELVING => BOOKSHELF,
        Class::SEATING if room == RoomType::LivingRoom => OTTOMAN,
        Class::SEATING => BENCH,
        Class::GYM_EQUIPMENT => GYM,
        Class::APPLIANCES => appliance_names(room, m),
        Class::LIGHTING if m.bottom < 0.05 && m.height > 1.2 => FLOOR_LAMP,
        Class::LIGHTING if m.bottom > 1.4 && room == RoomType::DiningRoom => PENDANT,
        Class::LIGHTING if m.bottom > 1.4 => CEILING_LAMP,
        Class::LIGHTING if (0.3..1.2).contains(&m.bottom) && m.height < 0.8 => {
            if room == RoomType::Bedroom {
                BEDSIDE_LAMP
            } else {
                TABLE_LAMP
            }
        }
        Class::BOARD_PANEL if room == RoomType::Office => WHITEBOARD,
        Class::CUSHION => CUSHION,
        Class::CURTAIN => CURTAIN,
        _ => &[],
    }
}

fn table_names(room: RoomType, m: Measure) -> &'static [Name] {
    match room {
        _ if m.height < 0.5 => COFFEE_TABLE,
        _ if m.long <= 0.5 => SIDE_TABLE,
        RoomType::Office | RoomType::Bedroom => DESK,
        RoomType::DiningRoom => DINING_TABLE,
        RoomType::Kitchen => KITCHEN_TABLE,
        _ => TABLE,
    }
}

fn cabinet_names(room: RoomType, m: Measure) -> &'static [Name] {
    match room {
        RoomType::Kitchen if m.bottom > 1.2 => KITCHEN_CUPBOARD,
        _ if m.bottom > 1.2 => CUPBOARD,
        RoomType::Bedroom if m.height > 1.6 => WARDROBE,
        RoomType::Bathroom => VANITY,
        RoomType::LivingRoom if m.height <= 0.6 => TV_STAND,
        RoomType::DiningRoom => BUFFET,
        RoomType::Hallway => CONSOLE,
        _ => CABINET,
    }
}

fn appliance_names(room: RoomType, m: Measure) -> &'static [Name] {
    match room {
        RoomType::Laundry => WASHER,
        _ if m.height > 1.4 => FRIDGE,
        _ if m.bottom < 0.05 => STOVE,
        _ if m.long >= 0.4 => MICROWAVE,
        _ => KETTLE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::speaker::look::Measure;
    use sasra_scene::{Class, RoomType};

    #[test]
    fn names_follow_measurements() {
        let m = |long, short, height, bottom| Measure {
            long,
            short,
            height,
            bottom,
        };
        let living = RoomType::LivingRoom;
        assert_eq!(
            names(Class::TABLE, living, m(1.1, 0.55, 0.42, 0.0)),
            COFFEE_TABLE
        );
        assert_eq!(
            names(Class::TABLE, RoomType::Office, m(1.2, 0.65, 0.75, 0.0)),
            DESK
        );
        assert_eq!(
            names(Class::APPLIANCES, RoomType::Kitchen, m(0.7, 0.7, 1.8, 0.0)),
            FRIDGE
        );
        assert_eq!(
            names(
                Class::APPLIANCES,
                RoomType::Kitchen,
                m(0.16, 0.16, 0.23, 0.9)
            ),
            KETTLE
        );
        assert_eq!(
            names(
                Class::CHEST_OF_DRAWERS,
                RoomType::Bedroom,
                m(0.45, 0.42, 0.55, 0.0)
            ),
            NIGHTSTAND
        );
        assert_eq!(
            names(Class::LIGHTING, living, m(0.4, 0.4, 0.5, 2.0)),
            CEILING_LAMP
        );
        assert_eq!(
            names(Class::OBJECTS, living, m(0.2, 0.2, 0.1, 0.5)),
            &[] as &[Name]
        );
    }
}
