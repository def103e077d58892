//! What each type of room holds, essential piece first (a bedroom's bed, a bathroom's toilet, a
//! kitchen's counter), then the rest as space allows, wall decorations last so they find the
//! walls furniture left free.

use super::models::*;
use super::{Anchor, Frame, Group, RoomCtx, Spot};
use crate::gen::Builder;
use crate::{Rng, RoomType};

/// Furnishes one room; false when its essential piece found no spot.
pub(super) fn furnish_room(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    if matches!(
        ctx.room_type,
        RoomType::Bedroom | RoomType::LivingRoom | RoomType::DiningRoom | RoomType::Office
    ) {
        hang_curtains(ctx, rng, b);
    }
    let essential = match ctx.room_type {
        RoomType::Bedroom => bedroom(ctx, rng, b),
        RoomType::Bathroom => bathroom(ctx, rng, b),
        RoomType::Kitchen => kitchen(ctx, rng, b),
        RoomType::LivingRoom => living_room(ctx, rng, b),
        RoomType::DiningRoom => dining_room(ctx, rng, b),
        RoomType::Office => office(ctx, rng, b),
        RoomType::Hallway => hallway(ctx, rng, b),
        RoomType::Laundry => laundry(ctx, rng, b),
    };
    if ctx.room_type != RoomType::DiningRoom {
        let lamp = ceiling_lamp(ctx.ceiling_m, rng);
        maybe(ctx, &lamp, Spot::Centre, rng, b);
    }
    essential
}

/// Places `group` at `spot` if it fits; for the optional pieces, whose absence is fine.
fn maybe(ctx: &mut RoomCtx, group: &Group, spot: Spot, rng: &mut Rng, b: &mut Builder) {
    ctx.place(group, spot, rng, b);
}

/// Places the first of `variants` that fits at `first`, else the first that fits at `then`.
fn place_either(
    ctx: &mut RoomCtx,
    variants: &[Group],
    (first, then): (Spot, Spot),
    rng: &mut Rng,
    b: &mut Builder,
) -> Option<(usize, Frame)> {
    match ctx.place_first(variants, first, rng, b) {
        Some(placed) => Some(placed),
        None => ctx.place_first(variants, then, rng, b),
    }
}

/// Spots against a wall, in a corner first.
const CORNER_FIRST: (Spot, Spot) = (Spot::Wall(Anchor::Corner), Spot::Wall(Anchor::Any));

/// A curtain panel either side of each window, where the wall has room.
fn hang_curtains(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) {
    const GAP_M: f32 = 0.06;
    for (side, a0, a1, top) in ctx.windows() {
        let panel = curtain(top, ctx.ceiling_m, rng);
        for a in [a0 - GAP_M - panel.width_m, a1 + GAP_M] {
            let frame = Frame::against(&ctx.rect, side, a, panel.width_m);
            maybe(ctx, &panel, Spot::At(frame), rng, b);
        }
    }
}

/// A picture centred over a piece `under_w` wide just placed at `frame`.
fn picture_over(ctx: &mut RoomCtx, under_w: f32, frame: Frame, rng: &mut Rng, b: &mut Builder) {
    let pic = picture(ctx.ceiling_m, rng);
    let centred = pic.shifted((under_w - pic.width_m) * 0.5);
    maybe(ctx, &centred, Spot::At(frame), rng, b);
}

fn bedroom(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let double = size(rng, 1.4, 1.8);
    let beds = [
        bed_set(double, 2, rng),
        bed_set(double, 1, rng),
        bed_set(1.4, 0, rng),
        bed_set(0.9, 1, rng),
        bed_set(0.9, 0, rng),
    ];
    let Some((k, frame)) = ctx.place_first(&beds, Spot::Wall(Anchor::Centred), rng, b) else {
        return false;
    };
    picture_over(ctx, beds[k].width_m, frame, rng, b);
    maybe(ctx, &chest_of_drawers(rng), Spot::Wall(Anchor::Any), rng, b);
    if ctx.rect.area() > 12.0 {
        maybe(
            ctx,
            &wardrobe(ctx.ceiling_m, rng),
            Spot::Wall(Anchor::Corner),
            rng,
            b,
        );
    }
    if ctx.rect.area() > 14.0 && rng.chance(0.5) {
        maybe(ctx, &desk_set(1.1, rng), Spot::Wall(Anchor::Any), rng, b);
    }
    if rng.chance(0.5) {
        maybe(ctx, &plant(rng), Spot::Wall(Anchor::Corner), rng, b);
    }
    if rng.chance(0.4) {
        maybe(ctx, &wall_mirror(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    if rng.chance(0.5) {
        maybe(ctx, &wall_shelf(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    hang_pictures(ctx, 2, rng, b);
    true
}

/// Up to `most` pictures on whatever wall is free, at least one tried.
fn hang_pictures(ctx: &mut RoomCtx, most: usize, rng: &mut Rng, b: &mut Builder) {
    let count = rng.range_usize(1, most + 1);
    for _ in 0..count {
        maybe(
            ctx,
            &picture(ctx.ceiling_m, rng),
            Spot::Wall(Anchor::Any),
            rng,
            b,
        );
    }
}

fn bathroom(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let has_toilet = ctx
        .place(&toilet(rng), Spot::Wall(Anchor::Any), rng, b)
        .is_some();
    let washes = if rng.chance(0.55) {
        vec![bathtub(rng), shower(rng)]
    } else {
        vec![shower(rng)]
    };
    ctx.place_first(&washes, Spot::Wall(Anchor::Corner), rng, b);
    let w = size(rng, 0.6, 1.0);
    if let Some(frame) = ctx.place(&vanity(w, rng), Spot::Wall(Anchor::Any), rng, b) {
        maybe(ctx, &mirror(w, rng), Spot::At(frame), rng, b);
    }
    maybe(ctx, &towel(rng), Spot::Wall(Anchor::Any), rng, b);
    if rng.chance(0.5) {
        maybe(
            ctx,
            &wall_cabinet(ctx.ceiling_m, rng),
            Spot::Wall(Anchor::Any),
            rng,
            b,
        );
    }
    has_toilet
}

fn kitchen(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let longest = ctx.rect.width().max(ctx.rect.depth());
    let start = (longest - 0.8).min(rng.range_f32(2.4, 4.0));
    let lengths: Vec<f32> = (0..)
        .map(|k| start - 0.3 * k as f32)
        .take_while(|l| *l >= 1.2)
        .collect();
    let runs: Vec<Group> = lengths.iter().map(|l| counter_run(*l, rng)).collect();
    let Some((k, frame)) = place_either(ctx, &runs, CORNER_FIRST, rng, b) else {
        return false;
    };
    let cupboards = upper_cabinets(runs[k].width_m, ctx.ceiling_m, rng);
    maybe(ctx, &cupboards, Spot::At(frame), rng, b);
    place_either(ctx, &[fridge(rng)], CORNER_FIRST, rng, b);
    if !ctx.house_has_dining && ctx.rect.area() >= 10.0 {
        let tables = [
            dining_set(1.2, 0.8, 2, false, None, rng),
            dining_set(0.9, 0.8, 1, false, None, rng),
        ];
        ctx.place_first(&tables, Spot::Free, rng, b);
    }
    if rng.chance(0.3) {
        maybe(ctx, &plant(rng), Spot::Wall(Anchor::Corner), rng, b);
    }
    if rng.chance(0.5) {
        maybe(ctx, &wall_shelf(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    hang_pictures(ctx, 1, rng, b);
    true
}

fn living_room(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let sofas = [
        sofa_set(size(rng, 1.8, 2.2), true, rng),
        sofa_set(1.7, true, rng),
        sofa_set(1.7, false, rng),
        sofa_set(1.4, false, rng),
    ];
    let Some((k, frame)) = ctx.place_first(&sofas, Spot::Wall(Anchor::Centred), rng, b) else {
        return false;
    };
    picture_over(ctx, sofas[k].width_m, frame, rng, b);
    let tv = [tv_set(size(rng, 1.2, 1.8), rng)];
    let facing = Spot::WallAt(frame.back_side().opposite(), Anchor::Centred);
    place_either(ctx, &tv, (facing, Spot::Wall(Anchor::Any)), rng, b);
    if rng.chance(0.3) {
        maybe(ctx, &fireplace(rng), Spot::Wall(Anchor::Centred), rng, b);
    }
    if rng.chance(0.6) {
        maybe(ctx, &armchair(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    maybe(ctx, &side_table(rng), Spot::Wall(Anchor::Any), rng, b);
    if rng.chance(0.5) {
        maybe(
            ctx,
            &shelving(ctx.ceiling_m, rng),
            Spot::Wall(Anchor::Any),
            rng,
            b,
        );
    }
    if rng.chance(0.4) {
        maybe(ctx, &ottoman(rng), Spot::Free, rng, b);
    }
    maybe(ctx, &plant(rng), Spot::Wall(Anchor::Corner), rng, b);
    if rng.chance(0.5) {
        maybe(ctx, &floor_lamp(rng), Spot::Wall(Anchor::Corner), rng, b);
    }
    if rng.chance(0.5) {
        maybe(ctx, &wall_shelf(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    hang_pictures(ctx, 2, rng, b);
    true
}

fn dining_room(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let c = Some(ctx.ceiling_m);
    let sets = [
        dining_set(1.8, 0.9, 2, true, c, rng),
        dining_set(1.6, 0.9, 2, true, c, rng),
        dining_set(1.4, 0.85, 2, false, c, rng),
        dining_set(1.2, 0.8, 1, true, c, rng),
        dining_set(1.0, 0.8, 1, false, c, rng),
    ];
    let has_table = ctx.place_first(&sets, Spot::Free, rng, b).is_some();
    maybe(ctx, &sideboard(rng), Spot::Wall(Anchor::Centred), rng, b);
    if rng.chance(0.5) {
        maybe(ctx, &plant(rng), Spot::Wall(Anchor::Corner), rng, b);
    }
    hang_pictures(ctx, 3, rng, b);
    has_table
}

fn office(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let desks = [desk_set(size(rng, 1.2, 1.5), rng), desk_set(1.0, rng)];
    let has_desk = ctx
        .place_first(&desks, Spot::Wall(Anchor::Any), rng, b)
        .is_some();
    maybe(
        ctx,
        &shelving(ctx.ceiling_m, rng),
        Spot::Wall(Anchor::Any),
        rng,
        b,
    );
    maybe(
        ctx,
        &filing_cabinet(rng),
        Spot::Wall(Anchor::Corner),
        rng,
        b,
    );
    if rng.chance(0.6) {
        maybe(ctx, &plant(rng), Spot::Wall(Anchor::Corner), rng, b);
    }
    if rng.chance(0.5) {
        maybe(ctx, &whiteboard(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    maybe(ctx, &wall_shelf(rng), Spot::Wall(Anchor::Any), rng, b);
    hang_pictures(ctx, 2, rng, b);
    has_desk
}

fn hallway(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    if rng.chance(0.6) {
        maybe(ctx, &console(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    if rng.chance(0.4) {
        maybe(ctx, &bench(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    if rng.chance(0.5) {
        maybe(ctx, &plant(rng), Spot::Wall(Anchor::Corner), rng, b);
    }
    hang_pictures(ctx, 3, rng, b);
    true
}

fn laundry(ctx: &mut RoomCtx, rng: &mut Rng, b: &mut Builder) -> bool {
    let machines = [laundry_machines(true, rng), laundry_machines(false, rng)];
    let has_machines = place_either(ctx, &machines, CORNER_FIRST, rng, b).is_some();
    maybe(
        ctx,
        &shelving(ctx.ceiling_m, rng),
        Spot::Wall(Anchor::Any),
        rng,
        b,
    );
    if rng.chance(0.5) {
        maybe(ctx, &laundry_basket(rng), Spot::Wall(Anchor::Any), rng, b);
    }
    maybe(ctx, &towel(rng), Spot::Wall(Anchor::Any), rng, b);
    has_machines
}
