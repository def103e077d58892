//! Furniture and objects as boxes in their own frames (x across, z from the back, y up), at the
//! sizes of real furniture, varied per piece and rounded to whole centimetres.

use super::frame::{Frame, Group, Item};
use crate::gen::color::{
    pick, tone, vary, Rgb, ART, FABRICS, GLASS, LEAVES, METALS, PORCELAIN, POTS, SCREEN, SOOT,
    STONES, WOODS,
};
use crate::{Class, Rng};

/// Rounds to whole centimetres, so house files read cleanly.
fn q(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

/// A size drawn from `lo..hi`, in whole centimetres.
pub(super) fn size(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    q(rng.range_f32(lo, hi))
}

/// A table `w` wide, `d` deep and `h` high: a top on four legs at its corners.
pub(super) fn table(w: f32, d: f32, h: f32, rng: &mut Rng) -> Item {
    let top = tone(Class::TABLE, pick(&WOODS, rng), rng);
    let legs = vary(top, rng, 12.0);
    let (t, s, e) = (0.04, 0.05, 0.03);
    let mut item = Item::new(Class::TABLE).with([0.0, h - t, 0.0], [w, h, d], top);
    for (x, z) in [
        (e, e),
        (w - e - s, e),
        (e, d - e - s),
        (w - e - s, d - e - s),
    ] {
        item = item.with([x, 0.0, z], [x + s, h - t, z + s], legs);
    }
    // Aprons under the top, between the legs.
    let (a0, a1, r) = (h - t - 0.08, h - t, 0.02);
    item.with([e + s, a0, e], [w - e - s, a1, e + r], legs)
        .with([e + s, a0, d - e - r], [w - e - s, a1, d - e], legs)
        .with([e, a0, e + s], [e + r, a1, d - e - s], legs)
        .with([w - e - r, a0, e + s], [w - e, a1, d - e - s], legs)
}

/// Adds `n` door or drawer fronts with handles across the front (z = `d`) of a cabinet `w`
/// wide, between heights `y0` and `y1`; they stand 4 cm proud of it with their handles.
fn fronts(mut item: Item, w: f32, d: f32, (y0, y1): (f32, f32), n: usize, rng: &mut Rng) -> Item {
    let color = vary(item.parts.first().map_or([128; 3], |p| p.color), rng, 14.0);
    let metal = pick(&METALS, rng);
    let gap = 0.02;
    let fw = (w - 2.0 * gap - (n as f32 - 1.0) * gap) / n as f32;
    for k in 0..n {
        let x = gap + k as f32 * (fw + gap);
        let c = x + fw * 0.5;
        item = item.with([x, y0, d], [x + fw, y1, d + 0.02], color).with(
            [c - 0.05, y1 - 0.06, d + 0.02],
            [c + 0.05, y1 - 0.04, d + 0.04],
            metal,
        );
    }
    item
}

/// Width and depth of a dining chair.
const CHAIR_M: f32 = 0.44;
/// How far a chair's seat reaches under its table.
const TUCK_M: f32 = 0.12;
/// Chairs along a table's side need this much of its length each, so their legs miss the
/// table's.
const CHAIR_SLOT_M: f32 = 0.62;

/// A dining chair facing +z: seat on four legs, back along z = 0.
fn chair(color: Rgb, rng: &mut Rng) -> Item {
    let (w, seat, t, leg) = (CHAIR_M, 0.42, 0.04, 0.04);
    let color = vary(color, rng, 5.0);
    let legs = vary(color, rng, 10.0);
    let mut item = Item::new(Class::CHAIR).with([0.0, seat, 0.0], [w, seat + t, w], color);
    for (x, z) in [
        (0.02, 0.02),
        (w - 0.06, 0.02),
        (0.02, w - 0.06),
        (w - 0.06, w - 0.06),
    ] {
        item = item.with([x, 0.0, z], [x + leg, seat, z + leg], legs);
    }
    item.with([0.0, seat + t, 0.0], [t, 0.9, t], color)
        .with([w - t, seat + t, 0.0], [w, 0.9, t], color)
        .with([t, 0.72, 0.0], [w - t, 0.9, t], color)
}

/// A table with `per_side` chairs along each long side, one at each end when `ends`, and a
/// pendant lamp over it from a ceiling at `pendant_ceiling_m`.
pub(super) fn dining_set(
    table_w: f32,
    table_d: f32,
    per_side: usize,
    ends: bool,
    pendant_ceiling_m: Option<f32>,
    rng: &mut Rng,
) -> Group {
    let reach = CHAIR_M - TUCK_M;
    let x0 = if ends { reach } else { 0.0 };
    let (w, d) = (table_w + 2.0 * x0, table_d + 2.0 * reach);
    let color = tone(Class::CHAIR, pick(&WOODS, rng), rng);
    let mut items = vec![table(table_w, table_d, 0.75, rng).moved(x0, reach)];
    let (cx, cz) = (x0 + table_w * 0.5, reach + table_d * 0.5);
    items.extend(clutter(
        cx - 0.2,
        cx + 0.2,
        cz - 0.2,
        cz + 0.2,
        0.75,
        1,
        rng,
    ));
    let per_side = per_side.min((table_w / CHAIR_SLOT_M) as usize).max(1);
    let slot = table_w / per_side as f32;
    let half = CHAIR_M * 0.5;
    for k in 0..per_side {
        let cx = x0 + (k as f32 + 0.5) * slot;
        let near = Frame {
            ox: cx - half,
            oz: 0.0,
            turns: 0,
        };
        let far = Frame {
            ox: cx + half,
            oz: d,
            turns: 2,
        };
        items.push(chair(color, rng).framed(&near));
        items.push(chair(color, rng).framed(&far));
    }
    if ends {
        let cz = reach + table_d * 0.5;
        let left = Frame {
            ox: 0.0,
            oz: cz + half,
            turns: 1,
        };
        let right = Frame {
            ox: w,
            oz: cz - half,
            turns: 3,
        };
        items.push(chair(color, rng).framed(&left));
        items.push(chair(color, rng).framed(&right));
    }
    if let Some(ceiling) = pendant_ceiling_m {
        items.push(pendant(w * 0.5, d * 0.5, ceiling, rng));
    }
    Group {
        width_m: w,
        depth_m: d,
        items,
    }
}

/// A lamp hung over a table, centred on `(cx, cz)`.
fn pendant(cx: f32, cz: f32, ceiling: f32, rng: &mut Rng) -> Item {
    let shade = tone(Class::LIGHTING, pick(&METALS, rng), rng);
    Item::decor(Class::LIGHTING)
        .with(
            [cx - 0.25, ceiling - 0.75, cz - 0.25],
            [cx + 0.25, ceiling - 0.6, cz + 0.25],
            shade,
        )
        .with(
            [cx - 0.01, ceiling - 0.6, cz - 0.01],
            [cx + 0.01, ceiling, cz + 0.01],
            [40, 40, 40],
        )
}

/// A ceiling lamp, 0.4 m square, its shade 0.5 m below the ceiling.
pub(super) fn ceiling_lamp(ceiling: f32, rng: &mut Rng) -> Group {
    let shade = tone(Class::LIGHTING, pick(&METALS, rng), rng);
    let lamp = Item::decor(Class::LIGHTING)
        .with([0.0, ceiling - 0.5, 0.0], [0.4, ceiling - 0.35, 0.4], shade)
        .with(
            [0.19, ceiling - 0.35, 0.19],
            [0.21, ceiling - 0.03, 0.21],
            [40, 40, 40],
        )
        .with([0.12, ceiling - 0.03, 0.12], [0.28, ceiling, 0.28], shade);
    Group::one(0.4, 0.4, lamp)
}

/// A standing lamp: base, pole and shade.
pub(super) fn floor_lamp(rng: &mut Rng) -> Group {
    let shade = tone(Class::LIGHTING, pick(&FABRICS, rng), rng);
    let metal = pick(&METALS, rng);
    let lamp = Item::new(Class::LIGHTING)
        .with([0.05, 0.0, 0.05], [0.3, 0.03, 0.3], metal)
        .with([0.16, 0.03, 0.16], [0.19, 1.35, 0.19], metal)
        .with([0.0, 1.35, 0.0], [0.35, 1.6, 0.35], shade);
    Group::one(0.35, 0.35, lamp)
}

/// A small lamp standing at `(cx, cz)` on a surface at height `y`.
fn table_lamp(cx: f32, cz: f32, y: f32, rng: &mut Rng) -> Item {
    let shade = tone(Class::LIGHTING, pick(&FABRICS, rng), rng);
    let base = pick(&METALS, rng);
    Item::new(Class::LIGHTING)
        .with(
            [cx - 0.05, y, cz - 0.05],
            [cx + 0.05, y + 0.25, cz + 0.05],
            base,
        )
        .with(
            [cx - 0.13, y + 0.25, cz - 0.13],
            [cx + 0.13, y + 0.45, cz + 0.13],
            shade,
        )
}

/// A bed `bed_w` wide (headboard, base, mattress, pillows) with up to two nightstands beside
/// its head, each with a lamp.
pub(super) fn bed_set(bed_w: f32, nightstands: usize, rng: &mut Rng) -> Group {
    const STAND_M: f32 = 0.45;
    const GAP_M: f32 = 0.05;
    let (head, length) = (0.08, 2.0);
    let x_bed = if nightstands >= 1 {
        STAND_M + GAP_M
    } else {
        0.0
    };
    let width = x_bed
        + bed_w
        + if nightstands >= 2 {
            GAP_M + STAND_M
        } else {
            0.0
        };
    let wood = tone(Class::BED, pick(&WOODS, rng), rng);
    let sheet = tone(Class::BED, pick(&FABRICS, rng), rng);
    let foot = head + length;
    let mut bed = Item::new(Class::BED)
        .with([0.0, 0.0, 0.0], [bed_w, 1.0, head], wood)
        .with([0.0, 0.1, head], [bed_w, 0.3, foot], wood)
        .with(
            [0.03, 0.3, head + 0.02],
            [bed_w - 0.03, 0.52, foot - 0.02],
            sheet,
        )
        .with(
            [0.03, 0.52, head + 0.6],
            [bed_w - 0.03, 0.55, foot - 0.02],
            tone(Class::BED, pick(&FABRICS, rng), rng),
        );
    for (x, z) in [
        (0.0, head),
        (bed_w - 0.06, head),
        (0.0, foot - 0.06),
        (bed_w - 0.06, foot - 0.06),
    ] {
        bed = bed.with([x, 0.0, z], [x + 0.06, 0.1, z + 0.06], wood);
    }
    let mut items = vec![bed.moved(x_bed, 0.0)];
    items.extend(pillows(x_bed, bed_w, head, rng));
    let stands = [0.0, x_bed + bed_w + GAP_M];
    for &x in stands.iter().take(nightstands.min(2)) {
        items.push(nightstand(rng).moved(x, 0.0));
        items.push(table_lamp(x + STAND_M * 0.5, 0.2, 0.55, rng));
    }
    Group {
        width_m: width,
        depth_m: head + length,
        items,
    }
}

/// Pillows side by side at a bed's head, on its mattress.
fn pillows(x_bed: f32, bed_w: f32, head: f32, rng: &mut Rng) -> Vec<Item> {
    let n = if bed_w >= 1.3 { 2 } else { 1 };
    let gap = 0.05;
    let pw = ((bed_w - 0.2) / n as f32 - gap).min(0.65);
    let start = x_bed + (bed_w - (n as f32 * pw + (n - 1) as f32 * gap)) * 0.5;
    let color = tone(Class::CUSHION, pick(&FABRICS, rng), rng);
    (0..n)
        .map(|k| {
            let x = start + k as f32 * (pw + gap);
            Item::new(Class::CUSHION).with(
                [x, 0.52, head + 0.06],
                [x + pw, 0.64, head + 0.42],
                vary(color, rng, 6.0),
            )
        })
        .collect()
}

fn nightstand(rng: &mut Rng) -> Item {
    let wood = tone(Class::CHEST_OF_DRAWERS, pick(&WOODS, rng), rng);
    Item::new(Class::CHEST_OF_DRAWERS)
        .with([0.0, 0.0, 0.0], [0.45, 0.55, 0.4], wood)
        .with([0.04, 0.3, 0.4], [0.41, 0.5, 0.42], vary(wood, rng, 15.0))
}

/// A chest of drawers: body and three drawer fronts.
pub(super) fn chest_of_drawers(rng: &mut Rng) -> Group {
    let (w, d, h) = (size(rng, 0.8, 1.2), 0.45, size(rng, 0.8, 1.1));
    let wood = tone(Class::CHEST_OF_DRAWERS, pick(&WOODS, rng), rng);
    let front = vary(wood, rng, 15.0);
    let band = (h - 0.1) / 3.0;
    let mut item = Item::new(Class::CHEST_OF_DRAWERS).with([0.0; 3], [w, h, d], wood);
    for k in 0..3 {
        let y0 = 0.06 + k as f32 * band + 0.01;
        item = item.with([0.04, y0, d], [w - 0.04, y0 + band - 0.02, d + 0.02], front);
    }
    on_top(w, d + 0.02, item, h, 2, rng)
}

/// A wardrobe with two door handles.
pub(super) fn wardrobe(ceiling: f32, rng: &mut Rng) -> Group {
    let (w, d, h) = (size(rng, 1.0, 1.6), 0.6, (ceiling - 0.15).min(2.0));
    let wood = tone(Class::CABINET, pick(&WOODS, rng), rng);
    let metal = pick(&METALS, rng);
    let c = w * 0.5;
    let item = Item::new(Class::CABINET)
        .with([0.0; 3], [w, h, d], wood)
        .with([c - 0.06, 0.9, d], [c - 0.03, 1.3, d + 0.02], metal)
        .with([c + 0.03, 0.9, d], [c + 0.06, 1.3, d + 0.02], metal);
    Group::one(w, d + 0.02, item)
}

/// A framed picture hung flat on a wall, its canvas standing 3.5 cm off it.
pub(super) fn picture(ceiling: f32, rng: &mut Rng) -> Group {
    let (w, h) = (size(rng, 0.4, 1.0), size(rng, 0.3, 0.7));
    let y0 = size(rng, 1.25, 1.5).min(ceiling - 0.25 - h);
    let frame = tone(Class::PICTURE, pick(&WOODS, rng), rng);
    let canvas = tone(Class::PICTURE, pick(&ART, rng), rng);
    let item = Item::decor(Class::PICTURE)
        .with([0.0, y0, 0.0], [w, y0 + h, 0.03], frame)
        .with(
            [0.03, y0 + 0.03, 0.03],
            [w - 0.03, y0 + h - 0.03, 0.035],
            canvas,
        );
    Group::one(w, 0.035, item)
}

/// A potted plant: pot and foliage.
pub(super) fn plant(rng: &mut Rng) -> Group {
    let (s, h) = (size(rng, 0.35, 0.55), size(rng, 0.7, 1.5));
    let pot = tone(Class::PLANT, pick(&POTS, rng), rng);
    let leaves = tone(Class::PLANT, pick(&LEAVES, rng), rng);
    let item = Item::new(Class::PLANT)
        .with([0.2 * s, 0.0, 0.2 * s], [0.8 * s, 0.3, 0.8 * s], pot)
        .with([0.0, 0.3, 0.0], [s, h, s], leaves);
    Group::one(s, s, item)
}

/// One curtain panel, hung flat on the wall beside a window whose top is at `top_m`.
pub(super) fn curtain(top_m: f32, ceiling: f32, rng: &mut Rng) -> Group {
    let color = tone(Class::CURTAIN, pick(&FABRICS, rng), rng);
    let top = (top_m + 0.12).min(ceiling - 0.02);
    let item = Item::decor(Class::CURTAIN).with([0.0, 0.02, 0.0], [0.3, top, 0.035], color);
    Group::one(0.3, 0.035, item)
}

/// A toilet: cistern against the wall, bowl and seat in front.
pub(super) fn toilet(rng: &mut Rng) -> Group {
    let white = tone(Class::TOILET, PORCELAIN, rng);
    let item = Item::new(Class::TOILET)
        .with([0.0, 0.0, 0.0], [0.4, 0.78, 0.18], white)
        .with([0.05, 0.0, 0.18], [0.35, 0.38, 0.68], white)
        .with([0.04, 0.38, 0.18], [0.36, 0.42, 0.7], vary(white, rng, 8.0));
    Group::one(0.4, 0.7, item)
}

/// A vanity cabinet `w` wide with a basin and tap on it.
pub(super) fn vanity(w: f32, rng: &mut Rng) -> Group {
    let d = 0.5;
    let c = w * 0.5;
    let wood = tone(Class::CABINET, pick(&WOODS, rng), rng);
    let cabinet = Item::new(Class::CABINET).with([0.0; 3], [w, 0.8, d], wood);
    let cabinet = fronts(
        cabinet,
        w,
        d,
        (0.08, 0.76),
        if w > 0.8 { 2 } else { 1 },
        rng,
    );
    let sink = Item::new(Class::SINK)
        .with(
            [c - 0.22, 0.8, 0.08],
            [c + 0.22, 0.92, 0.45],
            tone(Class::SINK, PORCELAIN, rng),
        )
        .with(
            [c - 0.03, 0.8, 0.01],
            [c + 0.03, 1.05, 0.07],
            pick(&METALS, rng),
        );
    Group {
        width_m: w,
        depth_m: d + 0.04,
        items: vec![cabinet, sink],
    }
}

/// A mirror on the wall over a vanity `w` wide.
pub(super) fn mirror(w: f32, rng: &mut Rng) -> Group {
    let half = (0.6f32).min(w) * 0.5;
    let c = w * 0.5;
    let item = Item::decor(Class::MIRROR).with(
        [c - half, 1.15, 0.0],
        [c + half, 1.85, 0.02],
        tone(Class::MIRROR, GLASS, rng),
    );
    Group::one(w, 0.02, item)
}

/// A bathtub along a wall: floor, four rims.
pub(super) fn bathtub(rng: &mut Rng) -> Group {
    let (l, d, h, t) = (size(rng, 1.5, 1.7), 0.75, 0.55, 0.08);
    let white = tone(Class::BATHTUB, PORCELAIN, rng);
    let item = Item::new(Class::BATHTUB)
        .with([0.0, 0.0, 0.0], [l, 0.15, d], white)
        .with([0.0, 0.15, 0.0], [l, h, t], white)
        .with([0.0, 0.15, d - t], [l, h, d], white)
        .with([0.0, 0.15, t], [t, h, d - t], white)
        .with([l - t, 0.15, t], [l, h, d - t], white);
    Group::one(l, d, item)
}

/// A shower: tray, one glass side and a head on the wall.
pub(super) fn shower(rng: &mut Rng) -> Group {
    let s = 0.9;
    let item = Item::new(Class::SHOWER)
        .with([0.0; 3], [s, 0.06, s], tone(Class::SHOWER, PORCELAIN, rng))
        .with(
            [s - 0.02, 0.06, 0.0],
            [s, 2.0, s],
            tone(Class::SHOWER, GLASS, rng),
        )
        .with(
            [s * 0.5 - 0.08, 1.9, 0.0],
            [s * 0.5 + 0.08, 1.95, 0.15],
            pick(&METALS, rng),
        );
    Group::one(s, s, item)
}

/// A towel hung flat on a wall.
pub(super) fn towel(rng: &mut Rng) -> Group {
    let color = tone(Class::TOWEL, pick(&FABRICS, rng), rng);
    let item = Item::decor(Class::TOWEL).with([0.0, 0.95, 0.0], [0.5, 1.55, 0.035], color);
    Group::one(0.5, 0.035, item)
}

/// A run of kitchen counter `len` long with a sink on it and, when long enough, a stove set
/// into it.
pub(super) fn counter_run(len: f32, rng: &mut Rng) -> Group {
    let (d, top_d) = (0.6, 0.62);
    let stove_x = (len >= 2.0).then(|| q(len * 0.62).min(len - 0.6));
    let sink_x = match stove_x {
        Some(sx) => q((sx - 0.6) * 0.5),
        None => q((len - 0.6) * 0.5),
    };
    let body = tone(Class::COUNTER, pick(&WOODS, rng), rng);
    let stone = tone(Class::COUNTER, pick(&STONES, rng), rng);
    let segments = match stove_x {
        Some(sx) => vec![(0.0, sx), (sx + 0.6, len)],
        None => vec![(0.0, len)],
    };
    let mut counter = Item::new(Class::COUNTER);
    for (a, b) in segments.into_iter().filter(|(a, b)| b - a > 0.01) {
        counter = counter.with([a, 0.0, 0.0], [b, 0.86, d], body).with(
            [a, 0.86, 0.0],
            [b, 0.9, top_d],
            stone,
        );
    }
    let metal = pick(&METALS, rng);
    let sink = Item::new(Class::SINK)
        .with(
            [sink_x + 0.05, 0.9, 0.08],
            [sink_x + 0.55, 0.94, 0.5],
            tone(Class::SINK, METALS[2], rng),
        )
        .with(
            [sink_x + 0.27, 0.9, 0.01],
            [sink_x + 0.33, 1.1, 0.07],
            metal,
        );
    let mut items = vec![counter, sink];
    if sink_x >= 0.58 {
        items.push(microwave(0.02, rng));
    }
    let free_end = stove_x.map_or(sink_x + 0.6, |sx| sx + 0.6);
    if len - free_end >= 0.3 {
        items.push(kettle(free_end + (len - free_end) * 0.5, rng));
    }
    if let Some(sx) = stove_x {
        let steel = tone(Class::APPLIANCES, pick(&METALS, rng), rng);
        items.push(
            Item::new(Class::APPLIANCES)
                .with([sx, 0.0, 0.0], [sx + 0.6, 0.88, top_d], steel)
                .with([sx + 0.04, 0.88, 0.06], [sx + 0.56, 0.9, 0.56], SCREEN)
                .with(
                    [sx + 0.05, 0.12, top_d],
                    [sx + 0.55, 0.7, top_d + 0.02],
                    SCREEN,
                ),
        );
    }
    Group {
        width_m: len,
        depth_m: top_d + 0.02,
        items,
    }
}

/// Wall cupboards over a counter run `len` long, from 1.5 m up.
pub(super) fn upper_cabinets(len: f32, ceiling: f32, rng: &mut Rng) -> Group {
    let wood = tone(Class::CABINET, pick(&WOODS, rng), rng);
    let top = (ceiling - 0.1).min(2.2);
    let mut item = Item::decor(Class::CABINET).with([0.0, 1.5, 0.0], [len, top, 0.35], wood);
    let doors = ((len / 0.6).floor() as usize).max(1);
    let door_w = len / doors as f32;
    let front = vary(wood, rng, 14.0);
    for k in 0..doors {
        let x = k as f32 * door_w;
        item = item.with(
            [x + 0.01, 1.52, 0.35],
            [x + door_w - 0.01, top - 0.02, 0.37],
            front,
        );
    }
    Group::one(len, 0.37, item)
}

/// A fridge with a handle.
pub(super) fn fridge(rng: &mut Rng) -> Group {
    let color = tone(Class::APPLIANCES, pick(&METALS, rng), rng);
    let (door, handle) = (vary(color, rng, 6.0), vary(color, rng, 30.0));
    let item = Item::new(Class::APPLIANCES)
        .with([0.0; 3], [0.7, 1.8, 0.66], color)
        .with([0.01, 0.02, 0.66], [0.69, 1.18, 0.68], door)
        .with([0.01, 1.2, 0.66], [0.69, 1.78, 0.68], door)
        .with([0.58, 0.7, 0.68], [0.62, 1.1, 0.71], handle)
        .with([0.58, 1.3, 0.68], [0.62, 1.6, 0.71], handle);
    Group::one(0.7, 0.71, item)
}

/// A sofa `w` wide with back cushions, and a coffee table in front when `with_table`.
pub(super) fn sofa_set(w: f32, with_table: bool, rng: &mut Rng) -> Group {
    let (d, arm, back) = (0.9, 0.2, 0.22);
    let fabric = tone(Class::SOFA, pick(&FABRICS, rng), rng);
    let (lift, base_top, seat_top) = (0.06, 0.34, 0.46);
    let mut sofa = Item::new(Class::SOFA)
        .with([0.0, lift, 0.0], [w, 0.85, back], fabric)
        .with([0.0, lift, back], [arm, 0.62, d], fabric)
        .with([w - arm, lift, back], [w, 0.62, d], fabric)
        .with([arm, lift, back], [w - arm, base_top, d], fabric);
    let seat = w - 2.0 * arm;
    let seats = if seat > 1.3 { 3 } else { 2 };
    // Cushion edges computed once each, so neighbours share them exactly and the last ends
    // exactly at the arm.
    let edges: Vec<f32> = (0..seats)
        .map(|k| arm + k as f32 * seat / seats as f32)
        .chain([w - arm])
        .collect();
    for pair in edges.windows(2) {
        let color = vary(fabric, rng, 8.0);
        sofa = sofa.with([pair[0], base_top, back], [pair[1], seat_top, d], color);
    }
    for (x, z) in [
        (0.02, 0.02),
        (w - 0.07, 0.02),
        (0.02, d - 0.07),
        (w - 0.07, d - 0.07),
    ] {
        sofa = sofa.with([x, 0.0, z], [x + 0.05, lift, z + 0.05], [50, 40, 32]);
    }
    let mut items = vec![sofa];
    let n = ((seat / 0.55).floor() as usize).clamp(1, 3);
    let slot = seat / n as f32;
    let cushion = tone(Class::CUSHION, pick(&FABRICS, rng), rng);
    for k in 0..n {
        let x = arm + (k as f32 + 0.5) * slot - 0.21;
        items.push(Item::new(Class::CUSHION).with(
            [x, seat_top, back],
            [x + 0.42, 0.82, back + 0.14],
            vary(cushion, rng, 6.0),
        ));
    }
    let mut depth = d;
    if with_table {
        let tw = q((w - 0.5).min(1.1));
        let (x0, z0) = ((w - tw) * 0.5, d + 0.4);
        items.push(table(tw, 0.55, 0.42, rng).moved(x0, z0));
        items.extend(clutter(
            x0 + 0.05,
            x0 + tw - 0.05,
            z0 + 0.05,
            z0 + 0.5,
            0.42,
            2,
            rng,
        ));
        depth = d + 0.4 + 0.55;
    }
    Group {
        width_m: w,
        depth_m: depth,
        items,
    }
}

/// A low cabinet `w` wide with a television standing on it.
pub(super) fn tv_set(w: f32, rng: &mut Rng) -> Group {
    let (d, h) = (0.42, 0.5);
    let stand = Item::new(Class::CABINET).with(
        [0.0; 3],
        [w, h, d],
        tone(Class::CABINET, pick(&WOODS, rng), rng),
    );
    let stand = fronts(stand, w, d, (0.05, h - 0.05), 2, rng);
    let sw = q((w - 0.1).min(rng.range_f32(1.0, 1.4)));
    let sh = q(sw * 0.58);
    let c = w * 0.5;
    let black = tone(Class::TV_MONITOR, SCREEN, rng);
    let tv = Item::new(Class::TV_MONITOR)
        .with([c - 0.15, h, 0.1], [c + 0.15, h + 0.03, 0.3], black)
        .with(
            [c - sw * 0.5, h + 0.03, 0.16],
            [c + sw * 0.5, h + 0.03 + sh, 0.21],
            black,
        );
    Group {
        width_m: w,
        depth_m: d + 0.04,
        items: vec![stand, tv],
    }
}

/// An upholstered armchair.
pub(super) fn armchair(rng: &mut Rng) -> Group {
    let fabric = tone(Class::CHAIR, pick(&FABRICS, rng), rng);
    let item = Item::new(Class::CHAIR)
        .with([0.0; 3], [0.8, 0.8, 0.18], fabric)
        .with([0.0, 0.0, 0.18], [0.14, 0.58, 0.8], fabric)
        .with([0.66, 0.0, 0.18], [0.8, 0.58, 0.8], fabric)
        .with([0.14, 0.0, 0.18], [0.66, 0.42, 0.8], vary(fabric, rng, 8.0));
    Group::one(0.8, 0.8, item)
}

/// A footstool.
pub(super) fn ottoman(rng: &mut Rng) -> Group {
    let s = size(rng, 0.5, 0.7);
    let item = Item::new(Class::SEATING).with(
        [0.0; 3],
        [s, 0.42, s],
        tone(Class::SEATING, pick(&FABRICS, rng), rng),
    );
    Group::one(s, s, item)
}

/// An open bookcase: two sides, five shelves, and rows of books on some shelves.
pub(super) fn shelving(ceiling: f32, rng: &mut Rng) -> Group {
    let (w, d, t) = (size(rng, 0.8, 1.2), 0.35, 0.03);
    let h = size(rng, 1.6, 2.0).min(ceiling - 0.2);
    let wood = tone(Class::SHELVING, pick(&WOODS, rng), rng);
    let gap = (h - t) / 4.0;
    let mut shelf = Item::new(Class::SHELVING)
        .with([0.0; 3], [t, h, d], wood)
        .with([w - t, 0.0, 0.0], [w, h, d], wood)
        .with([t, 0.0, 0.0], [w - t, h, 0.01], vary(wood, rng, 10.0));
    let mut books = Item::new(Class::OBJECTS);
    for k in 0..5 {
        let y = k as f32 * gap;
        shelf = shelf.with([t, y, 0.01], [w - t, y + t, d], wood);
        if k < 4 && rng.chance(0.7) {
            let bw = size(rng, 0.2, (w - 0.1).min(0.6));
            let x = t + 0.02 + rng.range_f32(0.0, (w - 2.0 * t - 0.04 - bw).max(0.0));
            let bh = (gap - t - 0.05).min(0.24);
            let color = tone(Class::OBJECTS, pick(&ART, rng), rng);
            books = books.with([x, y + t, 0.03], [x + bw, y + t + bh, 0.28], color);
        }
    }
    let mut items = vec![shelf];
    if !books.parts.is_empty() {
        items.push(books);
    }
    Group {
        width_m: w,
        depth_m: d,
        items,
    }
}

/// A fireplace: two jambs, a lintel, a sooty back and a mantel shelf.
pub(super) fn fireplace(rng: &mut Rng) -> Group {
    let (w, d) = (size(rng, 1.2, 1.6), 0.4);
    let stone = tone(Class::FIREPLACE, pick(&STONES, rng), rng);
    let soot = tone(Class::FIREPLACE, SOOT, rng);
    let item = Item::new(Class::FIREPLACE)
        .with([0.0; 3], [0.25, 1.0, d], stone)
        .with([w - 0.25, 0.0, 0.0], [w, 1.0, d], stone)
        .with([0.25, 0.75, 0.0], [w - 0.25, 1.0, d], stone)
        .with([0.25, 0.0, 0.0], [w - 0.25, 0.75, 0.1], soot)
        .with([0.0, 1.0, 0.0], [w, 1.08, d + 0.06], vary(stone, rng, 12.0));
    Group::one(w, d + 0.06, item)
}

/// A low cabinet for a dining room wall.
pub(super) fn sideboard(rng: &mut Rng) -> Group {
    let (w, d) = (size(rng, 1.2, 1.8), 0.45);
    let wood = tone(Class::CABINET, pick(&WOODS, rng), rng);
    let item = Item::new(Class::CABINET)
        .with([0.0; 3], [w, 0.8, d], wood)
        .with([0.0, 0.8, 0.0], [w, 0.85, d + 0.02], vary(wood, rng, 12.0));
    let item = fronts(item, w, d, (0.08, 0.76), 3, rng);
    on_top(w, d + 0.04, item, 0.85, 2, rng)
}

/// A narrow hallway cabinet.
pub(super) fn console(rng: &mut Rng) -> Group {
    let (w, d) = (size(rng, 0.8, 1.2), 0.32);
    let wood = tone(Class::CABINET, pick(&WOODS, rng), rng);
    let item = Item::new(Class::CABINET)
        .with([0.0; 3], [w, 0.76, d], wood)
        .with([0.0, 0.76, 0.0], [w, 0.8, d + 0.02], vary(wood, rng, 12.0));
    let item = fronts(item, w, d, (0.5, 0.72), 2, rng);
    on_top(w, d + 0.04, item, 0.8, 2, rng)
}

/// A desk `w` wide with a monitor on it and an office chair tucked in front.
pub(super) fn desk_set(w: f32, rng: &mut Rng) -> Group {
    let d = 0.65;
    let c = w * 0.5;
    let black = tone(Class::TV_MONITOR, SCREEN, rng);
    let monitor = Item::new(Class::TV_MONITOR)
        .with([c - 0.12, 0.75, 0.08], [c + 0.12, 0.77, 0.25], black)
        .with([c - 0.28, 0.77, 0.12], [c + 0.28, 1.12, 0.15], black);
    let seat = Frame {
        ox: c + 0.25,
        oz: d + 0.35,
        turns: 2,
    };
    let keyboard = Item::new(Class::OBJECTS).with(
        [c - 0.22, 0.75, 0.32],
        [c + 0.22, 0.77, 0.47],
        tone(Class::OBJECTS, METALS[3], rng),
    );
    let mut items = vec![
        table(w, d, 0.75, rng),
        monitor,
        keyboard,
        office_chair(rng).framed(&seat),
    ];
    items.extend(clutter(c + 0.3, w - 0.05, 0.1, 0.5, 0.75, 1, rng));
    Group {
        width_m: w,
        depth_m: d + 0.35,
        items,
    }
}

/// A swivel chair facing +z, 0.5 m square.
fn office_chair(rng: &mut Rng) -> Item {
    let fabric = tone(Class::CHAIR, pick(&FABRICS, rng), rng);
    let metal = pick(&METALS, rng);
    Item::new(Class::CHAIR)
        .with([0.05, 0.0, 0.05], [0.45, 0.05, 0.45], metal)
        .with([0.22, 0.05, 0.22], [0.28, 0.44, 0.28], metal)
        .with([0.0, 0.44, 0.0], [0.5, 0.48, 0.5], fabric)
        .with([0.0, 0.48, 0.0], [0.5, 1.0, 0.05], fabric)
}

/// A washing machine, and a dryer beside it when `pair`, with folded clothes on top.
pub(super) fn laundry_machines(pair: bool, rng: &mut Rng) -> Group {
    let white = tone(Class::APPLIANCES, METALS[1], rng);
    let xs: &[f32] = if pair { &[0.0, 0.62] } else { &[0.0] };
    let mut items: Vec<Item> = xs
        .iter()
        .map(|&x| {
            Item::new(Class::APPLIANCES)
                .with([x, 0.0, 0.0], [x + 0.6, 0.85, 0.6], vary(white, rng, 4.0))
                .with([x + 0.12, 0.25, 0.6], [x + 0.48, 0.61, 0.62], GLASS)
        })
        .collect();
    let x = xs[xs.len() - 1];
    items.push(Item::new(Class::CLOTHES).with(
        [x + 0.1, 0.85, 0.12],
        [x + 0.5, 0.97, 0.45],
        tone(Class::CLOTHES, pick(&FABRICS, rng), rng),
    ));
    Group {
        width_m: x + 0.6,
        depth_m: 0.62,
        items,
    }
}

/// A laundry basket with clothes heaped in it.
pub(super) fn laundry_basket(rng: &mut Rng) -> Group {
    let basket = Item::new(Class::OBJECTS).with(
        [0.0; 3],
        [0.5, 0.3, 0.35],
        tone(Class::OBJECTS, pick(&WOODS, rng), rng),
    );
    let clothes = Item::new(Class::CLOTHES).with(
        [0.05, 0.3, 0.05],
        [0.45, 0.4, 0.3],
        tone(Class::CLOTHES, pick(&FABRICS, rng), rng),
    );
    Group {
        width_m: 0.5,
        depth_m: 0.35,
        items: vec![basket, clothes],
    }
}

/// Small things on a surface at height `y`: `count` of them spread along `x0..x1`, within
/// `z0..z1` (a vase, a bowl, a stack of books, a potted herb).
fn clutter(x0: f32, x1: f32, z0: f32, z1: f32, y: f32, count: usize, rng: &mut Rng) -> Vec<Item> {
    let slot = (x1 - x0) / count.max(1) as f32;
    (0..count)
        .filter_map(|k| {
            let cx = x0 + (k as f32 + 0.5) * slot;
            let cz = (z0 + z1) * 0.5;
            let room = (slot - 0.04).min(z1 - z0 - 0.02);
            trinket(cx, cz, y, room, rng)
        })
        .collect()
}

/// One small thing centred on `(cx, cz)` standing at height `y`, at most `room` across.
fn trinket(cx: f32, cz: f32, y: f32, room: f32, rng: &mut Rng) -> Option<Item> {
    let kind = rng.range_usize(0, 4);
    let half = match kind {
        0 => 0.06,
        1 => 0.11,
        2 => 0.12,
        _ => 0.08,
    };
    if 2.0 * half > room {
        return None;
    }
    let at = |dx: f32, dy: f32, dz: f32| [cx + dx, y + dy, cz + dz];
    let color = tone(Class::OBJECTS, pick(&ART, rng), rng);
    Some(match kind {
        0 => {
            let h = size(rng, 0.18, 0.32);
            Item::new(Class::OBJECTS)
                .with(at(-half, 0.0, -half), at(half, h, half), color)
                .with_class(
                    Class::PLANT,
                    at(-0.04, h, -0.04),
                    at(0.04, h + 0.12, 0.04),
                    pick(&LEAVES, rng),
                )
        }
        1 => Item::new(Class::OBJECTS).with(at(-half, 0.0, -half), at(half, 0.07, half), color),
        2 => Item::new(Class::OBJECTS)
            .with(at(-half, 0.0, -0.09), at(half, 0.04, 0.09), color)
            .with(
                at(-half + 0.01, 0.04, -0.08),
                at(half - 0.01, 0.08, 0.08),
                tone(Class::OBJECTS, pick(&ART, rng), rng),
            ),
        _ => Item::new(Class::PLANT)
            .with(at(-0.05, 0.0, -0.05), at(0.05, 0.1, 0.05), pick(&POTS, rng))
            .with(
                at(-half, 0.1, -half),
                at(half, 0.26, half),
                pick(&LEAVES, rng),
            ),
    })
}

/// `item` as a group `w` by `d`, with `count` small things on its top at height `y`.
fn on_top(w: f32, d: f32, item: Item, y: f32, count: usize, rng: &mut Rng) -> Group {
    let mut items = vec![item];
    items.extend(clutter(0.05, w - 0.05, 0.05, d - 0.07, y, count, rng));
    Group {
        width_m: w,
        depth_m: d,
        items,
    }
}

/// A microwave on a counter, its left side at `x`.
fn microwave(x: f32, rng: &mut Rng) -> Item {
    let body = tone(Class::APPLIANCES, pick(&METALS, rng), rng);
    Item::new(Class::APPLIANCES)
        .with([x, 0.9, 0.05], [x + 0.5, 1.2, 0.4], body)
        .with([x + 0.05, 0.95, 0.4], [x + 0.35, 1.15, 0.41], SCREEN)
}

/// A kettle on a counter, centred at `cx`.
fn kettle(cx: f32, rng: &mut Rng) -> Item {
    let body = tone(Class::APPLIANCES, pick(&METALS, rng), rng);
    Item::new(Class::APPLIANCES)
        .with([cx - 0.08, 0.9, 0.2], [cx + 0.08, 0.92, 0.36], [30, 30, 30])
        .with([cx - 0.07, 0.92, 0.21], [cx + 0.07, 1.15, 0.35], body)
}

/// A small table with a lamp on it, for beside a sofa or an armchair.
pub(super) fn side_table(rng: &mut Rng) -> Group {
    let s = 0.45;
    Group {
        width_m: s,
        depth_m: s,
        items: vec![
            table(s, s, 0.55, rng),
            table_lamp(s * 0.5, s * 0.5, 0.55, rng),
        ],
    }
}

/// A filing cabinet with three drawer fronts.
pub(super) fn filing_cabinet(rng: &mut Rng) -> Group {
    let (w, d, h) = (0.45, 0.6, 0.72);
    let metal = tone(Class::CABINET, pick(&METALS, rng), rng);
    let front = vary(metal, rng, 12.0);
    let mut item = Item::new(Class::CABINET).with([0.0; 3], [w, h, d], metal);
    for k in 0..3 {
        let y0 = 0.04 + k as f32 * 0.22;
        item = item.with([0.03, y0, d], [w - 0.03, y0 + 0.2, d + 0.02], front);
    }
    Group::one(w, d + 0.02, item)
}

/// A whiteboard hung flat on a wall.
pub(super) fn whiteboard(rng: &mut Rng) -> Group {
    let w = size(rng, 0.9, 1.5);
    let item = Item::decor(Class::BOARD_PANEL)
        .with([0.0, 1.0, 0.0], [w, 1.9, 0.02], pick(&METALS, rng))
        .with([0.02, 1.02, 0.02], [w - 0.02, 1.88, 0.025], PORCELAIN);
    Group::one(w, 0.025, item)
}

/// A long mirror hung flat on a wall.
pub(super) fn wall_mirror(rng: &mut Rng) -> Group {
    let item = Item::decor(Class::MIRROR)
        .with(
            [0.0, 0.4, 0.0],
            [0.5, 1.7, 0.02],
            tone(Class::MIRROR, pick(&WOODS, rng), rng),
        )
        .with(
            [0.03, 0.43, 0.02],
            [0.47, 1.67, 0.025],
            tone(Class::MIRROR, GLASS, rng),
        );
    Group::one(0.5, 0.025, item)
}

/// A bench on four legs.
pub(super) fn bench(rng: &mut Rng) -> Group {
    let (w, d, h) = (size(rng, 0.9, 1.3), 0.38, 0.45);
    let wood = tone(Class::SEATING, pick(&WOODS, rng), rng);
    let mut item = Item::new(Class::SEATING).with([0.0, h - 0.05, 0.0], [w, h, d], wood);
    for (x, z) in [
        (0.02, 0.02),
        (w - 0.07, 0.02),
        (0.02, d - 0.07),
        (w - 0.07, d - 0.07),
    ] {
        item = item.with([x, 0.0, z], [x + 0.05, h - 0.05, z + 0.05], wood);
    }
    Group::one(w, d, item)
}

/// A bathroom cupboard hung on the wall from 1.5 m up.
pub(super) fn wall_cabinet(ceiling: f32, rng: &mut Rng) -> Group {
    let (w, d) = (size(rng, 0.5, 0.8), 0.18);
    let top = (ceiling - 0.2).min(2.1);
    let item = Item::decor(Class::CABINET).with(
        [0.0, 1.5, 0.0],
        [w, top, d],
        tone(Class::CABINET, pick(&WOODS, rng), rng),
    );
    Group::one(w, d, item)
}

/// A shelf on wall brackets, above head height for the agent's body (1.5 m), with things on it.
pub(super) fn wall_shelf(rng: &mut Rng) -> Group {
    let (w, d, y) = (size(rng, 0.6, 1.1), 0.22, size(rng, 1.65, 1.8));
    let wood = tone(Class::SHELVING, pick(&WOODS, rng), rng);
    let metal = pick(&METALS, rng);
    let shelf = Item::decor(Class::SHELVING)
        .with([0.0, y, 0.0], [w, y + 0.03, d], wood)
        .with([0.1, y - 0.15, 0.0], [0.13, y, 0.15], metal)
        .with([w - 0.13, y - 0.15, 0.0], [w - 0.1, y, 0.15], metal);
    let mut items = vec![shelf];
    items.extend(
        clutter(0.05, w - 0.05, 0.02, d - 0.01, y + 0.03, 2, rng)
            .into_iter()
            .map(|mut it| {
                it.decor = true;
                it
            }),
    );
    Group {
        width_m: w,
        depth_m: d,
        items,
    }
}
