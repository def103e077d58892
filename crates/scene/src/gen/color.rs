//! Base colours: real materials (paint, wood, tile, fabric) nudged toward each class's mpcat40
//! palette colour, with a little per-instance variation so two chairs are not identical.

use super::plan::Plan;
use crate::{Class, Rng, RoomType};

pub(super) type Rgb = [u8; 3];

pub(super) const WALL_PAINTS: [Rgb; 8] = [
    [236, 230, 218],
    [228, 232, 236],
    [238, 226, 204],
    [214, 228, 216],
    [222, 230, 240],
    [240, 224, 222],
    [230, 226, 240],
    [232, 232, 228],
];
pub(super) const FACADE: Rgb = [200, 196, 188];
pub(super) const CEILING_WHITE: Rgb = [245, 245, 242];
pub(super) const FLOOR_WOODS: [Rgb; 4] = [
    [164, 120, 80],
    [190, 150, 104],
    [132, 96, 66],
    [206, 176, 136],
];
pub(super) const FLOOR_TILES: [Rgb; 4] = [
    [210, 208, 204],
    [180, 182, 186],
    [226, 222, 214],
    [150, 150, 156],
];
pub(super) const WOODS: [Rgb; 7] = [
    [176, 132, 88],
    [110, 78, 52],
    [212, 184, 140],
    [150, 84, 60],
    [236, 233, 226],
    [52, 50, 50],
    [140, 140, 140],
];
pub(super) const FABRICS: [Rgb; 8] = [
    [128, 128, 132],
    [196, 178, 150],
    [52, 64, 98],
    [86, 112, 82],
    [168, 92, 62],
    [226, 218, 198],
    [64, 64, 68],
    [200, 160, 60],
];
pub(super) const METALS: [Rgb; 4] = [
    [180, 182, 186],
    [235, 235, 232],
    [160, 164, 168],
    [40, 40, 42],
];
pub(super) const STONES: [Rgb; 4] = [
    [220, 216, 208],
    [90, 90, 92],
    [170, 160, 150],
    [240, 238, 232],
];
pub(super) const POTS: [Rgb; 3] = [[176, 96, 64], [236, 236, 232], [96, 96, 100]];
pub(super) const LEAVES: [Rgb; 3] = [[64, 120, 60], [88, 140, 70], [48, 96, 56]];
pub(super) const ART: [Rgb; 6] = [
    [200, 60, 50],
    [40, 90, 160],
    [230, 180, 40],
    [60, 140, 110],
    [120, 70, 140],
    [30, 30, 30],
];
pub(super) const PORCELAIN: Rgb = [242, 242, 238];
pub(super) const GLASS: Rgb = [190, 220, 235];
pub(super) const SCREEN: Rgb = [24, 26, 30];
pub(super) const SOOT: Rgb = [40, 34, 32];

/// `a` blended toward `b` by `t` (0 = a, 1 = b).
pub(super) fn mix(a: Rgb, b: Rgb, t: f32) -> Rgb {
    let lerp = |x: u8, y: u8| (f32::from(x) + (f32::from(y) - f32::from(x)) * t).round() as u8;
    [lerp(a[0], b[0]), lerp(a[1], b[1]), lerp(a[2], b[2])]
}

/// `c` made a little lighter or darker, by up to `amount` in every channel together.
pub(super) fn vary(c: Rgb, rng: &mut Rng, amount: f32) -> Rgb {
    let d = rng.range_f32(-amount, amount);
    c.map(|v| (f32::from(v) + d).clamp(0.0, 255.0).round() as u8)
}

/// A material colour for a solid of `class`: the real colour pulled a fifth of the way to the
/// class's palette colour, then varied.
pub(super) fn tone(class: Class, real: Rgb, rng: &mut Rng) -> Rgb {
    vary(mix(real, class.color(), 0.2), rng, 10.0)
}

/// One colour of a palette.
pub(super) fn pick(palette: &[Rgb], rng: &mut Rng) -> Rgb {
    rng.choose(palette).copied().unwrap_or([128, 128, 128])
}

/// The paint, floor and ceiling colours of one room.
#[derive(Clone, Copy, Debug)]
pub(super) struct RoomLook {
    pub wall: Rgb,
    pub floor: Rgb,
    pub ceiling: Rgb,
}

/// A look per room: pastel walls, wood floors in dry rooms and tile in wet ones.
pub(super) fn room_looks(plan: &Plan, rng: &mut Rng) -> Vec<RoomLook> {
    plan.rooms
        .iter()
        .map(|r| {
            let wet = matches!(
                r.room_type,
                RoomType::Bathroom | RoomType::Kitchen | RoomType::Laundry
            );
            let floor = pick(if wet { &FLOOR_TILES } else { &FLOOR_WOODS }, rng);
            RoomLook {
                wall: tone(Class::WALL, pick(&WALL_PAINTS, rng), rng),
                floor: tone(Class::FLOOR, floor, rng),
                ceiling: vary(CEILING_WHITE, rng, 4.0),
            }
        })
        .collect()
}
