//! The speaker's phrasings, one table per slot of a sentence; every word in them is in the
//! VLN-CE vocabulary (a test tokenises every entry of [`ALL`]).
//!
//! Entries of one table say the same thing, so whichever is drawn the instruction stays true.

use sasra_scene::RoomType;

/// Walking on without a named goal ("walk forward").
pub(super) const FORWARD: &[&str] = &[
    "walk forward",
    "walk straight ahead",
    "go straight",
    "move forward",
    "head straight",
    "continue straight",
    "proceed forward",
    "keep going straight",
    "walk straight",
    "go forward",
    "continue forward",
    "head forward",
    "advance forward",
    "keep walking forward",
    "go straight ahead",
    "continue onward",
    "keep moving forward",
    "walk forwards",
    "step forward",
    "simply walk forward",
    "slowly walk forward",
    "walk onward",
    "head onward",
    "move ahead",
    "proceed straight",
];

/// Leaving a room: followed by "the {room}".
pub(super) const EXIT: &[&str] = &[
    "exit",
    "leave",
    "walk out of",
    "go out of",
    "head out of",
    "step out of",
    "get out of",
    "move out of",
    "make your way out of",
    "exit out of",
    "exit from",
    "walk out from",
];

/// Entering a room: followed by "the {room}".
pub(super) const ENTER: &[&str] = &[
    "enter",
    "go into",
    "walk into",
    "step into",
    "head into",
    "move into",
    "proceed into",
    "continue into",
    "make your way into",
    "come into",
    "step inside",
    "walk inside",
    "pass into",
    "cross into",
    "go inside",
];

/// Entering, said as what will happen ("you will enter the kitchen").
pub(super) const ENTER_FUTURE: &[&str] = &[
    "you will enter",
    "you will come into",
    "you will be in",
    "you should now be in",
    "you will find yourself in",
    "you are now in",
    "you'll enter",
    "you're now in",
];
/// Where the doorway just said goes: followed by "the {room}".
pub(super) const TAKES_YOU: &[&str] = &[
    "this takes you into",
    "this leads you into",
    "that takes you into",
    "this will take you into",
];

/// Opening a sentence once a room is reached: followed by "the {room}".
pub(super) const ONCE_IN: &[&str] = &[
    "once you are in",
    "when you are in",
    "once inside",
    "after entering",
    "upon entering",
    "as you enter",
    "once you enter",
    "when you enter",
    "in",
    "inside",
    "once you reach",
    "when you get into",
    "after you enter",
    "as soon as you enter",
    "after getting into",
];

/// Passing a landmark: followed by "the {landmark}".
pub(super) const PAST: &[&str] = &[
    "walk past",
    "go past",
    "pass",
    "walk by",
    "go by",
    "pass by",
    "move past",
    "continue past",
    "head past",
    "keep walking past",
    "proceed past",
    "travel past",
    "step past",
    "continue beyond",
    "walk straight past",
    "go straight past",
    "keep going past",
];

/// Walking on until a landmark: followed by "the {landmark}".
pub(super) const UNTIL: &[&str] = &[
    "walk until you reach",
    "go forward until you reach",
    "continue until you get to",
    "keep going until you reach",
    "walk straight until you get to",
    "head forward until you come to",
    "move ahead until you reach",
    "go straight till you reach",
    "walk forward till you get to",
    "continue walking until you reach",
];

/// Walking to a landmark straight ahead: followed by "the {landmark}".
pub(super) const TOWARD: &[&str] = &[
    "walk towards",
    "head towards",
    "go toward",
    "move toward",
    "walk toward",
    "head toward",
    "proceed towards",
    "make your way towards",
];

/// Looking out for a landmark: followed by "the {landmark} on your {side}".
pub(super) const LOOK_FOR: &[&str] = &[
    "look for",
    "watch for",
    "keep an eye out for",
    "you will notice",
    "you should notice",
    "find",
    "you will find",
    "you will soon see",
    "locate",
];
/// Keeping a landmark to one side while going on: followed by "the {landmark} on your
/// {side}," and what comes next.
pub(super) const KEEPING: &[&str] = &["keeping", "passing", "leaving", "with"];
/// Going between two landmarks either side: followed by "the {a} and the {b}".
pub(super) const BETWEEN: &[&str] = &[
    "walk between",
    "go between",
    "pass between",
    "continue between",
    "head between",
];

/// Crossing a room that is not a hallway: followed by "the {room}".
pub(super) const THROUGH: &[&str] = &[
    "walk through",
    "go through",
    "cross",
    "pass through",
    "head through",
    "move through",
    "continue through",
    "make your way through",
    "travel through",
    "walk across",
    "go across",
    "proceed through",
    "navigate through",
    "traverse",
    "cut through",
];

/// Going along a hallway: followed by "the {hallway name}".
pub(super) const ALONG: &[&str] = &[
    "walk down",
    "go down",
    "continue down",
    "follow",
    "walk along",
    "head down",
    "proceed down",
    "move down",
    "travel down",
    "make your way down",
    "go along",
    "continue along",
];

/// Going along the whole of a hallway: followed by "the {hallway name}".
pub(super) const ALONG_WHOLE: &[&str] = &[
    "walk the entire length of",
    "walk the whole length of",
    "walk all the way down",
    "go all the way down",
    "follow the whole length of",
    "continue to the end of",
    "walk to the end of",
    "go to the far end of",
];

/// A hallway with pictures along it: follows the hallway's name.
pub(super) const LINED: &[&str] = &[
    "lined with pictures",
    "lined with paintings",
    "with pictures on the walls",
    "with paintings on the wall",
];

/// Going through a doorway: followed by "the {door}".
pub(super) const THROUGH_DOOR: &[&str] = &[
    "go through",
    "walk through",
    "take",
    "pass through",
    "head through",
    "step through",
    "exit through",
    "use",
    "move through",
    "head for",
    "go out through",
    "exit using",
    "leave using",
    "leave by",
    "exit by",
];

/// The opening between two rooms.
pub(super) const DOOR: &[&str] = &[
    "doorway",
    "door",
    "doorway",
    "door",
    "opening",
    "entrance",
    "entryway",
    "entranceway",
    "doorframe",
];
/// More than one such opening.
pub(super) const DOORS: &[&str] = &["doorways", "doors", "openings", "entrances", "entryways"];

/// A doorway named by the room it opens into: "the {door} {LEADING} the {room}".
pub(super) const LEADING: &[&str] = &[
    "leading to",
    "leading into",
    "that leads to",
    "that leads into",
    "to",
    "into",
    "that opens into",
    "which leads into",
    "which opens to",
    "connecting to",
];

/// The room a doorway opens into, unnamed: "enter {NEXT_ROOM}".
pub(super) const NEXT_ROOM: &[&str] = &[
    "the next room",
    "the adjoining room",
    "the adjacent room",
    "the room beyond",
];
/// Turning before the doorway into the next room: followed by "the {room},".
pub(super) const BEFORE_ENTERING: &[&str] = &[
    "before entering",
    "before you enter",
    "just before entering",
    "before going into",
];
/// The doorway nearest where the room was entered: followed by "{door}".
pub(super) const NEAREST: &[&str] = &["nearest", "closest"];

/// Going on past doorways not taken: "{PASS_BY} {n} {doors} {side}".
pub(super) const PASS_BY: &[&str] = &["pass", "walk past", "go past", "continue past", "move past"];
/// Leaving the first doorways on a side for a later one: followed by "the first {door}".
pub(super) const IGNORE: &[&str] = &["ignore", "pass", "walk past", "go past"];
/// "and take the {ordinal}".
pub(super) const AND_TAKE: &[&str] = &[
    "and take the",
    "and go through the",
    "then take the",
    "and use the",
];
/// The second of two: "pass the first chair and stop by {OTHER_ONE}".
pub(super) const OTHER_ONE: &[&str] = &["second one", "other one", "next one", "second"];
/// "the next one".
pub(super) const NEXT_ONE: &[&str] = &["next one", "one after"];

/// Crossing into the next room over the doorway: followed by "the {room}".
pub(super) const THRESHOLD: &[&str] = &[
    "cross the threshold into",
    "step across the threshold into",
    "step over the threshold into",
];

/// A sentence opener at the very start.
pub(super) const BEGIN: &[&str] = &[
    "from where you are standing",
    "from your starting position",
    "from where you start",
    "from the start",
    "to begin",
    "first",
    "starting where you are",
    "from this spot",
    "to start",
    "from your current position",
    "from your position",
    "from here",
];

/// Saying which room the route starts in: followed by "the {room}".
pub(super) const START_IN: &[&str] = &[
    "you are in",
    "you start in",
    "you are standing in",
    "you begin in",
    "you are starting in",
    "you are now in",
];
/// The same as an opener: followed by "the {room},".
pub(super) const STARTING_IN: &[&str] = &[
    "starting in",
    "beginning in",
    "from",
    "standing in",
    "starting off in",
];
/// What the agent faces at the start: followed by "the {thing}".
pub(super) const FACING: &[&str] = &[
    "you are facing",
    "you should be facing",
    "in front of you is",
];
/// What is at the agent's back at the start or the stop: "with your back to the {thing}".
pub(super) const BACK_TO: &[&str] = &["with your back to", "with your back towards"];

/// Joins two clauses in a sentence ("a, then b").
pub(super) const THEN: &[&str] = &[" and ", ", then ", " and then ", ", and ", " then "];

/// Opens a sentence that follows another.
pub(super) const NEXT: &[&str] = &[
    "then",
    "next",
    "after that",
    "now",
    "from there",
    "from here",
    "after this",
    "at this point",
    "at that point",
    "once there",
    "continuing on",
];
/// Opens the last sentence.
pub(super) const FINALLY: &[&str] = &["finally", "at last", "eventually", "in the end"];

/// Turns said as they happen: "{ON_ENTERING} {turn}".
pub(super) const ON_ENTERING: &[&str] = &["immediately", "right away", "directly"];
/// A turn right on entering a room, by side: "take an immediate left".
pub(super) const IMMEDIATE: &[&str] = &["take an immediate", "make an immediate"];
/// Two turns the same way, one after the other: "turn left twice".
pub(super) const TWICE: &[&str] = &["twice"];
/// Leaving a room, as an opener: followed by "the {room},".
pub(super) const COMING_OUT: &[&str] = &[
    "coming out of",
    "as you exit",
    "once out of",
    "after leaving",
    "after exiting",
    "upon leaving",
    "as you leave",
];
/// Going along a hallway, as an opener: followed by "the {hallway},".
pub(super) const FOLLOWING: &[&str] = &["following", "walking down", "heading down", "going along"];
/// Turning soon after a landmark: "{SOON_AFTER} the {landmark}, {turn}".
pub(super) const SOON_AFTER: &[&str] = &[
    "after passing",
    "having passed",
    "shortly after",
    "soon after",
    "just after",
    "once you pass",
    "once past",
];
/// Walking on with a landmark to one side: "{FORWARD} {WHILE} the {landmark} on your {side}".
pub(super) const WHILE: &[&str] = &["while keeping", "keeping"];
/// Before the stop: a sentence of its own.
pub(super) const ALMOST: &[&str] = &[
    "you are almost there",
    "you're almost there",
    "almost there",
    "you are almost done",
];
/// What is at the agent's back at the stop: "{STOP} with the {thing} {BEHIND_YOU}".
pub(super) const BEHIND_YOU: &[&str] = &["behind you", "at your back"];
/// The same turn as the one before: follows the turn.
pub(super) const AGAIN: &[&str] = &["again", "once more"];

/// Stopping: followed by "{near} the {goal}".
pub(super) const STOP: &[&str] = &[
    "stop",
    "wait",
    "stand",
    "halt",
    "pause",
    "come to a stop",
    "come to a halt",
    "stay",
    "stop walking",
    "stand still",
    "remain",
    "come to rest",
    "please stop",
    "please wait",
    "end your walk",
    "stop moving",
    "stand and wait",
    "stop and wait",
    "come to a complete stop",
    "hold your position",
];

/// True of any point within reach of the goal object.
pub(super) const NEAR: &[&str] = &[
    "next to",
    "beside",
    "by",
    "near",
    "close to",
    "right next to",
    "just beside",
    "alongside",
    "at",
    "adjacent to",
    "by the side of",
    "immediately next to",
    "near to",
];

/// True only when the goal object is ahead at the end.
pub(super) const IN_FRONT: &[&str] = &[
    "in front of",
    "facing",
    "directly in front of",
    "just in front of",
    "right in front of",
    "straight in front of",
    "so that you are facing",
];

/// Stopping on arrival: followed by "the {goal}".
pub(super) const STOP_ON_ARRIVAL: &[&str] = &[
    "once you reach",
    "when you reach",
    "when you get to",
    "as soon as you reach",
    "once you get to",
    "when you arrive at",
    "once you arrive at",
    "when you come to",
    "after reaching",
    "upon reaching",
    "when you have reached",
    "once you have reached",
    "as you reach",
    "the moment you reach",
    "right when you reach",
];

/// Going up to the goal object: followed by "the {goal}", then "and {STOP}".
pub(super) const GO_TO: &[&str] = &[
    "walk up to",
    "go to",
    "head to",
    "approach",
    "walk over to",
    "make your way to",
    "head over to",
    "move to",
    "proceed to",
    "walk towards",
    "go over to",
    "get to",
    "walk right up to",
    "head straight to",
    "go up to",
    "go across to",
    "navigate to",
    "go a little further to",
    "walk a bit further to",
];

/// The end as the goal: followed by "{near} the {goal}".
pub(super) const DESTINATION: &[&str] = &[
    "your destination is",
    "your goal is",
    "you will end up",
    "you should end",
    "finish",
    "end",
    "the final position is",
    "you are done when you are",
    "your target is",
    "you will finish",
    "you should be standing",
    "you will be standing",
    "the goal is",
    "you'll end up",
    "your final destination is",
    "your stopping point is",
    "you want to end up",
    "you need to end up",
    "your final position should be",
    "the place to stop is",
    "the spot to stop is",
    "you will be stopping",
    "your final location is",
];

/// A sentence after the stop.
pub(super) const AFTER_STOP: &[&str] = &[
    "wait there",
    "that is your destination",
    "you are done",
    "stop there",
    "you have arrived",
    "this is your goal",
    "wait here",
    "that is the end",
    "stay there",
    "you have reached your destination",
    "you've arrived",
    "you're done",
    "that's it",
    "this is where you stop",
    "please wait there",
    "you will be finished",
    "that's your stopping point",
    "this is the spot",
    "that is where you need to be",
    "you have reached the goal",
    "you are there",
    "you made it",
    "this is your final destination",
];

/// Going past a landmark said as what will happen: followed by "a {landmark}".
pub(super) const WILL_PASS: &[&str] = &[
    "you will pass",
    "you will see",
    "you should see",
    "you will walk past",
    "you will notice",
    "you should pass",
    "you'll pass",
    "you will go past",
    "on the way you will see",
    "along the way you will pass",
];
/// The same for a second landmark: followed by "a {landmark}".
pub(super) const ALSO_PASS: &[&str] = &[
    "you will also pass",
    "you will also see",
    "you'll also pass",
];

/// A landmark's place, said after its side ("there is a plant on your left").
pub(super) const THERE_IS: &[&str] = &[
    "there is",
    "there will be",
    "you will see",
    "there should be",
    "you'll see",
];

/// Keeping a landmark to one side: followed by "the {landmark} on your {side}".
pub(super) const KEEP: &[&str] = &["keep", "walk with", "continue with", "go with"];

/// "On your left", by side.
pub(super) const ON_LEFT: &[&str] = &[
    "on your left",
    "to your left",
    "on the left",
    "on your left side",
    "on your left-hand side",
    "to the left",
    "on the left side",
    "on the left-hand side",
    "on your left hand side",
];
pub(super) const ON_RIGHT: &[&str] = &[
    "on your right",
    "to your right",
    "on the right",
    "on your right side",
    "on your right-hand side",
    "to the right",
    "on the right side",
    "on the right-hand side",
    "on your right hand side",
];

/// Walking under a lamp hung from the ceiling: followed by "the {lamp}".
pub(super) const UNDER: &[&str] = &[
    "walk under",
    "pass under",
    "go under",
    "walk beneath",
    "pass beneath",
    "walk underneath",
];
/// Turning about halfway along a hallway: followed by "{hallway},".
pub(super) const HALFWAY: &[&str] = &[
    "halfway down the",
    "midway down the",
    "halfway along the",
    "halfway through the",
];
/// Against one wall.
pub(super) const AGAINST_WALL: &[&str] = &[
    "against the wall",
    "along the wall",
    "up against the wall",
    "pushed against the wall",
];
/// Walking by doorways not taken: "{PASSED_DOORS} a doorway on your left".
pub(super) const PASSED_DOORS: &[&str] = &[
    "pass",
    "walk past",
    "go past",
    "continue past",
    "you will pass",
];
/// A side as a clock face: "at your {CLOCK_LEFT}".
pub(super) const CLOCK_LEFT: &[&str] = &[
    "at your nine o'clock",
    "at your 9 o'clock",
    "at nine o'clock",
];
pub(super) const CLOCK_RIGHT: &[&str] = &[
    "at your three o'clock",
    "at your 3 o'clock",
    "at three o'clock",
];
pub(super) const CLOCK_AHEAD: &[&str] = &["at your twelve o'clock", "at twelve o'clock"];
/// What a room holds, after its name: "the kitchen, {HAS} a stove".
pub(super) const HAS: &[&str] = &["which has", "which contains", "with", "where there is"];
/// A turn said as what must be done: "{MUST} turn left".
pub(super) const MUST: &[&str] = &[
    "you will need to",
    "you need to",
    "you'll have to",
    "you must",
    "you should",
    "you will want to",
    "you want to",
];
/// What is behind the agent at the start: "{thing} {IS_BEHIND}".
pub(super) const IS_BEHIND: &[&str] = &[
    "is behind you",
    "is right behind you",
    "should be behind you",
];
/// Where an object stands in its room.
pub(super) const IN_CORNER: &[&str] = &[
    "in the corner",
    "in the corner of the room",
    "sitting in the corner",
    "placed in the corner",
    "located in the corner",
    "in the far corner",
];
pub(super) const IN_MIDDLE: &[&str] = &[
    "in the middle of the room",
    "in the center of the room",
    "in the middle",
    "standing in the middle of the room",
    "in the center",
    "centered in the room",
];
pub(super) const BY_WINDOW: &[&str] = &[
    "by the window",
    "near the window",
    "next to the window",
    "beside the window",
];
pub(super) const ON_WALL: &[&str] = &[
    "on the wall",
    "hanging on the wall",
    "hung on the wall",
    "mounted on the wall",
];

/// One object standing on another: followed by "the {support}".
pub(super) const ON_TOP: &[&str] = &[
    "on",
    "on top of",
    "sitting on",
    "atop",
    "placed on",
    "standing on",
];
/// One object above another: followed by "the {below}".
pub(super) const ABOVE: &[&str] = &[
    "above",
    "over",
    "hanging above",
    "hanging over",
    "mounted above",
];
/// Chairs around a table: followed by "{count} chairs".
pub(super) const WITH_AROUND: &[&str] = &["with", "surrounded by", "and"];
/// Pillows on a couch, curtains at a window: followed by "the {things}".
pub(super) const WITH: &[&str] = &["with", "and"];
/// A bed between two nightstands: followed by "two {nightstands}".
pub(super) const FLANKED: &[&str] = &["flanked by", "between", "with"];
/// A bed with one nightstand either side: "with a nightstand on {EACH_SIDE}".
pub(super) const EACH_SIDE: &[&str] = &["each side", "either side", "both sides"];
/// One object under another on the wall above it: followed by "the {above}".
pub(super) const BELOW: &[&str] = &["under", "underneath", "below", "beneath"];
/// One object right beside another: followed by "the {other}".
pub(super) const BESIDE: &[&str] = &["next to", "beside", "by", "near"];
/// The room's one doorway besides the one the route came in by.
pub(super) const ONLY_DOOR: &[&str] = &["the only other", "the other"];
/// A doorway in the wall across from the one the route came in by: follows the doorway.
pub(super) const ACROSS_ROOM: &[&str] = &[
    "across the room",
    "on the other side of the room",
    "on the opposite side of the room",
    "on the far side of the room",
];
/// A lamp's shade: "with a white {SHADES}".
pub(super) const SHADES: &[&str] = &["shade", "lampshade", "lamp shade"];
/// Near the head end of a bed: "{stop} {HEAD_OF_BED}".
pub(super) const HEAD_OF_BED: &[&str] = &[
    "by the head of the bed",
    "near the headboard of the bed",
    "next to the headboard of the bed",
];
/// Seeing a landmark to one side: "{LOOKING} {left}, you will see a {landmark}".
pub(super) const LOOKING: &[&str] = &["looking to your", "if you look to your", "look to your"];
/// A bed's cover: "with a blue {COVERS}".
pub(super) const COVERS: &[&str] = &[
    "blanket",
    "bedspread",
    "comforter",
    "duvet",
    "quilt",
    "cover",
];
/// Small things on a piece of furniture.
pub(super) const HOLDING_ITEMS: &[&str] = &[
    "with some items on it",
    "with a few things on top",
    "with some objects on top",
    "with items on top of it",
    "with some decorations on it",
];
pub(super) const HOLDING_BOOKS: &[&str] = &[
    "with books",
    "full of books",
    "with books on it",
    "filled with books",
];
pub(super) const HOLDING_CLOTHES: &[&str] = &[
    "with clothes on top",
    "with some clothes on it",
    "with clothing on top",
];

/// Rooms by size.
pub(super) const LARGE_ROOM: &[&str] = &["large", "big"];
pub(super) const SMALL_ROOM: &[&str] = &["small", "little"];
pub(super) const LONG_HALL: &str = "long";
pub(super) const NARROW_HALL: &str = "narrow";
pub(super) const SQUARE_ROOM: &str = "square";
pub(super) const EMPTY_ROOM: &str = "empty";
pub(super) const LARGEST_ROOM: &str = "largest";
pub(super) const SMALLEST_ROOM: &str = "smallest";
/// Room words said after the room, not before it: "the kitchen, the largest room in the
/// house".
pub(super) const RANKS: [&str; 2] = [LARGEST_ROOM, SMALLEST_ROOM];
pub(super) const ROOM_IN_HOUSE: &[&str] = &["room in the house", "room of the house", "room"];
/// Going through several rooms without saying them: followed by "{n} rooms".
pub(super) const THROUGH_ROOMS: &[&str] = &[
    "walk through",
    "go through",
    "pass through",
    "continue through",
    "cross",
];

/// A walk of about so many metres: a number goes after it.
pub(super) const ABOUT: &[&str] = &["about", "around", "approximately", "just about", "almost"];
pub(super) const METERS: &[&str] = &["meters", "metres"];
pub(super) const FEW_STEPS: &[&str] = &[
    "a few steps",
    "a couple of steps",
    "a few paces",
    "a short distance",
    "a little",
];
/// Feet a walk may be given in, as words and figures: `(feet, words)`.
pub(super) const FEET: &[(usize, &[&str])] = &[
    (5, &["five", "5"]),
    (10, &["ten", "10"]),
    (20, &["twenty", "20"]),
    (25, &["25"]),
    (30, &["thirty", "30"]),
];

/// Where the doorway taken is.
pub(super) const AHEAD: &[&str] = &[
    "ahead",
    "ahead of you",
    "in front of you",
    "straight ahead",
    "directly ahead",
    "right in front of you",
];
pub(super) const AT_END: &[&str] = &[
    "at the end of the",
    "at the far end of the",
    "at the very end of the",
];

/// Counting words: `NUMBERS[n - 1]` is n.
pub(super) const NUMBERS: [&str; 10] = [
    "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
];
/// The same in figures.
pub(super) const DIGITS: [&str; 10] = ["1", "2", "3", "4", "5", "6", "7", "8", "9", "10"];
/// `ORDINALS[n - 1]` is the n-th.
pub(super) const ORDINALS: [&str; 5] = ["first", "second", "third", "fourth", "fifth"];
/// The same in figures.
pub(super) const ORDINAL_DIGITS: [&str; 5] = ["1st", "2nd", "3rd", "4th", "5th"];
/// Two of a kind, and several.
pub(super) const PAIR: &[&str] = &["a pair of", "a couple of", "two", "both"];
pub(super) const SEVERAL: &[&str] = &["several", "multiple", "a few", "some"];

/// The names of a room type, the usual one most often.
pub(super) fn room_names(room: RoomType) -> &'static [&'static str] {
    match room {
        RoomType::Bedroom => &["bedroom"],
        RoomType::Bathroom => &["bathroom", "bathroom", "restroom", "washroom"],
        RoomType::Kitchen => &[
            "kitchen",
            "kitchen",
            "kitchen",
            "kitchen area",
            "cooking area",
        ],
        RoomType::LivingRoom => &[
            "living room",
            "living room",
            "lounge",
            "family room",
            "sitting room",
            "den",
            "parlor",
            "living area",
            "lounge area",
        ],
        RoomType::DiningRoom => &[
            "dining room",
            "dining room",
            "dining area",
            "eating area",
            "dining space",
        ],
        RoomType::Hallway => &[
            "hallway",
            "hallway",
            "hall",
            "corridor",
            "passageway",
            "walkway",
            "passage",
        ],
        RoomType::Office => &[
            "office",
            "office",
            "study",
            "workroom",
            "workspace",
            "home office",
            "study room",
            "work area",
        ],
        RoomType::Laundry => &[
            "laundry room",
            "laundry room",
            "laundry",
            "utility room",
            "laundry area",
            "utility area",
        ],
    }
}
/// A room by its floor: "the kitchen with the grey {FLOORS}".
pub(super) const FLOORS: &[&str] = &["floor", "floors", "flooring"];
/// A small kitchen's other name.
pub(super) const KITCHENETTE: &str = "kitchenette";

/// Every table, for the vocabulary test.
#[cfg(test)]
pub(super) const ALL: &[&[&str]] = &[
    FORWARD,
    EXIT,
    ENTER,
    ENTER_FUTURE,
    ONCE_IN,
    PAST,
    UNTIL,
    TOWARD,
    LOOK_FOR,
    THROUGH,
    ALONG,
    ALONG_WHOLE,
    LINED,
    THROUGH_DOOR,
    DOOR,
    DOORS,
    LEADING,
    NEAREST,
    PASS_BY,
    IGNORE,
    AND_TAKE,
    NEXT_ONE,
    OTHER_ONE,
    NEXT_ROOM,
    BEFORE_ENTERING,
    THRESHOLD,
    BEGIN,
    START_IN,
    STARTING_IN,
    FACING,
    BACK_TO,
    THEN,
    NEXT,
    FINALLY,
    ON_ENTERING,
    AGAIN,
    IMMEDIATE,
    TWICE,
    COMING_OUT,
    FOLLOWING,
    SOON_AFTER,
    WHILE,
    ALMOST,
    BEHIND_YOU,
    CLOCK_LEFT,
    CLOCK_RIGHT,
    CLOCK_AHEAD,
    HAS,
    MUST,
    IS_BEHIND,
    FLOORS,
    HALFWAY,
    AGAINST_WALL,
    PASSED_DOORS,
    STOP,
    NEAR,
    IN_FRONT,
    STOP_ON_ARRIVAL,
    GO_TO,
    DESTINATION,
    AFTER_STOP,
    WILL_PASS,
    ALSO_PASS,
    THERE_IS,
    KEEP,
    ON_LEFT,
    ON_RIGHT,
    IN_CORNER,
    IN_MIDDLE,
    BY_WINDOW,
    UNDER,
    ON_WALL,
    ON_TOP,
    ABOVE,
    COVERS,
    SHADES,
    HEAD_OF_BED,
    LOOKING,
    BELOW,
    BESIDE,
    ONLY_DOOR,
    ACROSS_ROOM,
    KEEPING,
    BETWEEN,
    WITH,
    WITH_AROUND,
    TAKES_YOU,
    FLANKED,
    EACH_SIDE,
    HOLDING_ITEMS,
    HOLDING_BOOKS,
    HOLDING_CLOTHES,
    LARGE_ROOM,
    SMALL_ROOM,
    &[
        LONG_HALL,
        NARROW_HALL,
        SQUARE_ROOM,
        EMPTY_ROOM,
        LARGEST_ROOM,
        SMALLEST_ROOM,
        KITCHENETTE,
        "rooms",
    ],
    ROOM_IN_HOUSE,
    THROUGH_ROOMS,
    ABOUT,
    METERS,
    FEW_STEPS,
    AHEAD,
    AT_END,
    &NUMBERS,
    &DIGITS,
    &ORDINALS,
    &ORDINAL_DIGITS,
    PAIR,
    SEVERAL,
];

/// Every room type, for the vocabulary test.
#[cfg(test)]
pub(super) const ROOMS: [RoomType; 8] = [
    RoomType::Bedroom,
    RoomType::Bathroom,
    RoomType::Kitchen,
    RoomType::LivingRoom,
    RoomType::DiningRoom,
    RoomType::Hallway,
    RoomType::Office,
    RoomType::Laundry,
];
