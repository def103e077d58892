//! Heading changes, sorted into what a person would say, and their phrasings.

use glam::Vec3;

/// Heading changes below this (degrees) are not turns worth saying.
pub(super) const TURN_MIN_DEG: f32 = 35.0;

/// A heading change, sorted into what a person would say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Turn {
    SlightLeft,
    Left,
    SharpLeft,
    SlightRight,
    Right,
    SharpRight,
    Around,
}

impl Turn {
    /// "left" or "right" for a plain turn either way.
    pub(super) fn plain_side(self) -> Option<&'static str> {
        match self {
            Turn::Left => Some("left"),
            Turn::Right => Some("right"),
            _ => None,
        }
    }

    pub(super) fn is_slight(self) -> bool {
        matches!(self, Turn::SlightLeft | Turn::SlightRight)
    }

    /// `deg` is the signed change, left positive.
    pub(super) fn from_deg(deg: f32) -> Option<Turn> {
        let a = deg.abs();
        let left = deg > 0.0;
        let (l, r) = match a {
            _ if a < TURN_MIN_DEG => return None,
            _ if a < 65.0 => (Turn::SlightLeft, Turn::SlightRight),
            _ if a < 115.0 => (Turn::Left, Turn::Right),
            _ if a < 150.0 => (Turn::SharpLeft, Turn::SharpRight),
            _ => return Some(Turn::Around),
        };
        Some(if left { l } else { r })
    }

    /// Every way to say this turn of `deg` degrees; the ones naming an angle only when the
    /// turn is close to it.
    pub(super) fn phrases(self, deg: f32) -> Vec<&'static str> {
        let mut out = self.table().to_vec();
        let a = deg.abs();
        let exact: &[&str] = match self {
            Turn::Left if (a - 90.0).abs() < 2.0 => &LEFT_90_EXACT,
            Turn::Right if (a - 90.0).abs() < 2.0 => &RIGHT_90_EXACT,
            Turn::Left if (a - 90.0).abs() < 15.0 => &LEFT_90,
            Turn::Right if (a - 90.0).abs() < 15.0 => &RIGHT_90,
            Turn::Around if a > 165.0 => &AROUND_180,
            Turn::SlightLeft if (a - 45.0).abs() < 8.0 => &LEFT_45,
            Turn::SlightRight if (a - 45.0).abs() < 8.0 => &RIGHT_45,
            Turn::SharpLeft if (a - 135.0).abs() < 8.0 => &LEFT_135,
            Turn::SharpRight if (a - 135.0).abs() < 8.0 => &RIGHT_135,
            _ => &[],
        };
        out.extend_from_slice(exact);
        out
    }

    fn table(self) -> &'static [&'static str] {
        match self {
            Turn::Left => LEFT,
            Turn::Right => RIGHT,
            Turn::SlightLeft => SLIGHT_LEFT,
            Turn::SlightRight => SLIGHT_RIGHT,
            Turn::SharpLeft => SHARP_LEFT,
            Turn::SharpRight => SHARP_RIGHT,
            Turn::Around => AROUND,
        }
    }
}

const LEFT: &[&str] = &[
    "turn left",
    "make a left",
    "take a left",
    "turn to the left",
    "turn to your left",
    "go left",
    "hang a left",
    "make a left turn",
    "take a left turn",
    "head left",
    "rotate left",
    "pivot left",
    "make a quick left",
    "turn towards the left",
    "go to the left",
    "turn left here",
];
const RIGHT: &[&str] = &[
    "turn right",
    "make a right",
    "take a right",
    "turn to the right",
    "turn to your right",
    "go right",
    "hang a right",
    "make a right turn",
    "take a right turn",
    "head right",
    "rotate right",
    "pivot right",
    "make a quick right",
    "turn towards the right",
    "go to the right",
    "turn right here",
    "turn clockwise",
];
const SLIGHT_LEFT: &[&str] = &[
    "turn slightly left",
    "bear left",
    "veer left",
    "turn slightly to the left",
    "go slightly left",
    "make a slight left",
    "take a slight left",
    "veer to the left",
    "bear to the left",
    "curve left",
    "turn a little to the left",
    "make a slight left turn",
    "go a bit left",
    "veer slightly left",
    "angle slightly left",
];
const SLIGHT_RIGHT: &[&str] = &[
    "turn slightly right",
    "bear right",
    "veer right",
    "turn slightly to the right",
    "go slightly right",
    "make a slight right",
    "take a slight right",
    "veer to the right",
    "bear to the right",
    "curve right",
    "turn a little to the right",
    "make a slight right turn",
    "go a bit right",
    "veer slightly right",
    "angle slightly right",
];
const SHARP_LEFT: &[&str] = &[
    "make a sharp left",
    "turn sharply left",
    "take a hard left",
    "turn hard left",
    "make a sharp left turn",
    "turn sharply to the left",
    "make a hard left",
    "take a sharp left",
    "turn very sharply left",
];
const SHARP_RIGHT: &[&str] = &[
    "make a sharp right",
    "turn sharply right",
    "take a hard right",
    "turn hard right",
    "make a sharp right turn",
    "turn sharply to the right",
    "make a hard right",
    "take a sharp right",
    "turn very sharply right",
];
const AROUND: &[&str] = &[
    "turn around",
    "make a u-turn",
    "turn all the way around",
    "turn back",
    "reverse direction",
    "turn around completely",
    "face the other way",
    "face the opposite direction",
    "do a u-turn",
    "turn back around",
    "face the way you came",
    "turn to face the opposite way",
    "turn round",
];
const LEFT_90: [&str; 3] = [
    "turn 90 degrees to the left",
    "turn ninety degrees left",
    "turn left 90 degrees",
];
const RIGHT_90: [&str; 3] = [
    "turn 90 degrees to the right",
    "turn ninety degrees right",
    "turn right 90 degrees",
];
const LEFT_90_EXACT: [&str; 4] = [
    "turn 90 degrees to the left",
    "turn ninety degrees left",
    "turn left 90 degrees",
    "turn exactly 90 degrees left",
];
const RIGHT_90_EXACT: [&str; 4] = [
    "turn 90 degrees to the right",
    "turn ninety degrees right",
    "turn right 90 degrees",
    "turn exactly 90 degrees right",
];
const AROUND_180: [&str; 3] = [
    "turn 180 degrees",
    "turn around 180 degrees",
    "rotate 180 degrees",
];
const LEFT_45: [&str; 2] = [
    "turn 45 degrees to the left",
    "turn forty-five degrees left",
];
const RIGHT_45: [&str; 2] = [
    "turn 45 degrees to the right",
    "turn forty-five degrees right",
];
const LEFT_135: [&str; 1] = ["turn 135 degrees to the left"];
const RIGHT_135: [&str; 1] = ["turn 135 degrees to the right"];

/// Every turn table, for the vocabulary test.
#[cfg(test)]
pub(super) const ALL: &[&[&str]] = &[
    LEFT,
    RIGHT,
    SLIGHT_LEFT,
    SLIGHT_RIGHT,
    SHARP_LEFT,
    SHARP_RIGHT,
    AROUND,
    &LEFT_90,
    &RIGHT_90,
    &LEFT_90_EXACT,
    &RIGHT_90_EXACT,
    &AROUND_180,
    &LEFT_45,
    &RIGHT_45,
    &LEFT_135,
    &RIGHT_135,
];

/// The signed heading change from `a` to `b` on the floor (degrees, left positive: a turn
/// about +y, which takes -z towards -x).
pub(super) fn heading_change_deg(a: Vec3, b: Vec3) -> f32 {
    let cross = a.z * b.x - a.x * b.z;
    let dot = a.x * b.x + a.z * b.z;
    cross.atan2(dot).to_degrees()
}
