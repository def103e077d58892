//! Invariants of generated houses, checked over many seeds.

use super::*;
use crate::{Aabb, Class, Rect, RoomType};
use std::collections::BTreeSet;
use std::sync::OnceLock;

const SEEDS: u64 = 50;

/// The houses for seeds 0..SEEDS with the default config, generated once for every test.
fn houses() -> &'static [House] {
    static HOUSES: OnceLock<Vec<House>> = OnceLock::new();
    HOUSES.get_or_init(|| {
        (0..SEEDS)
            .map(|s| generate(s, &GenConfig::default()))
            .collect()
    })
}

fn wall_m() -> f32 {
    GenConfig::default().wall_thickness_m
}

#[test]
fn same_seed_gives_same_bytes() {
    let cfg = GenConfig::default();
    let a = serde_json::to_string(&generate(42, &cfg)).unwrap();
    let b = serde_json::to_string(&generate(42, &cfg)).unwrap();
    assert_eq!(a, b);
    let c = serde_json::to_string(&generate(43, &cfg)).unwrap();
    assert_ne!(a, c);
}

#[test]
fn different_seeds_give_different_houses() {
    let distinct: BTreeSet<String> = houses()
        .iter()
        .map(|h| serde_json::to_string(&h.solids).unwrap())
        .collect();
    assert_eq!(distinct.len(), houses().len());
}

#[test]
fn house_records_its_origin() {
    for (seed, h) in houses().iter().enumerate() {
        assert_eq!(h.seed, seed as u64);
        assert_eq!(h.generator, GENERATOR_VERSION);
        assert_eq!(h.ceiling_height_m, 2.5);
    }
}

#[test]
fn room_counts_are_in_range() {
    let cfg = GenConfig::default();
    let counts: BTreeSet<usize> = houses().iter().map(|h| h.rooms.len()).collect();
    for n in &counts {
        assert!((cfg.min_rooms..=cfg.max_rooms).contains(n), "{n} rooms");
    }
    assert!(counts.len() >= 5, "room counts hardly vary: {counts:?}");
    for h in houses() {
        let has = |t| h.rooms.iter().any(|r| r.room_type == t);
        assert!(
            has(RoomType::LivingRoom) && has(RoomType::Kitchen),
            "seed {}",
            h.seed
        );
        if h.rooms.len() >= 6 {
            assert!(has(RoomType::Hallway), "seed {}", h.seed);
        }
    }
}

#[test]
fn room_sizes_are_in_range() {
    let cfg = GenConfig::default();
    let eps = 1e-4;
    for h in houses() {
        for r in &h.rooms {
            let (w, d) = (r.rect.width(), r.rect.depth());
            let (short, long) = (w.min(d), w.max(d));
            let (lo, hi) = if r.room_type == RoomType::Hallway {
                (cfg.min_hallway_width_m, cfg.max_hallway_width_m)
            } else {
                assert!(long <= cfg.max_room_side_m + eps, "seed {} {r:?}", h.seed);
                (cfg.min_room_side_m, cfg.max_room_side_m)
            };
            assert!(
                short >= lo - eps && short <= hi + eps,
                "seed {} {r:?}",
                h.seed
            );
        }
    }
}

/// Room ids joined through doors form one connected set.
fn connected(h: &House) -> bool {
    let mut reached = vec![false; h.rooms.len()];
    let mut stack = vec![0];
    reached[0] = true;
    while let Some(r) = stack.pop() {
        for d in &h.doors {
            if let [Some(a), Some(b)] = d.rooms {
                for (from, to) in [(a, b), (b, a)] {
                    if from == r && !reached[to] {
                        reached[to] = true;
                        stack.push(to);
                    }
                }
            }
        }
    }
    reached.iter().all(|r| *r)
}

#[test]
fn every_room_is_reachable_through_doors() {
    for h in houses() {
        assert!(connected(h), "seed {}", h.seed);
    }
}

#[test]
fn doors_join_the_rooms_they_name() {
    let reach = wall_m() * 0.5 + 1e-3;
    for h in houses() {
        for d in &h.doors {
            for r in d.rooms.iter().flatten() {
                let rect = &h.rooms[*r].rect;
                let (x, z) = (d.center.x, d.center.z);
                assert!(
                    x >= rect.x0 - reach
                        && x <= rect.x1 + reach
                        && z >= rect.z0 - reach
                        && z <= rect.z1 + reach,
                    "seed {} {d:?} not at room {r}",
                    h.seed
                );
            }
        }
    }
}

/// The space a person walks through in a doorway: its opening, half a metre either side of a
/// wall `wall_m` thick, from just above the floor to head height (or the lintel, if lower).
fn doorway_box(d: &crate::Door, wall_m: f32) -> Aabb {
    let (along, across) = (d.width_m * 0.5 - 0.01, wall_m * 0.5 + 0.5);
    let top = (d.height_m - 0.01).min(1.9);
    let (ax, az) = if d.wall_along_x {
        (along, across)
    } else {
        (across, along)
    };
    Aabb::from_corners(
        d.center + glam::Vec3::new(-ax, 0.05, -az),
        d.center + glam::Vec3::new(ax, top, az),
    )
}

#[test]
fn doorways_are_open() {
    for h in houses() {
        for d in &h.doors {
            let gap = doorway_box(d, wall_m());
            let blocker = h.solids.iter().find(|s| s.aabb.overlaps(&gap));
            assert!(
                blocker.is_none(),
                "seed {} {d:?} blocked by {blocker:?}",
                h.seed
            );
        }
    }
}

fn assert_no_overlaps(h: &House) {
    for (i, a) in h.solids.iter().enumerate() {
        for b in &h.solids[i + 1..] {
            assert!(
                !a.aabb.overlaps(&b.aabb),
                "seed {}: {a:?} overlaps {b:?}",
                h.seed
            );
        }
    }
}

#[test]
fn no_two_solids_overlap() {
    houses().iter().for_each(assert_no_overlaps);
}

#[test]
fn shell_stands_on_the_floor_under_the_ceiling() {
    for h in houses() {
        let top = h.ceiling_height_m;
        for s in &h.solids {
            let (y0, y1) = (s.aabb.min.y, s.aabb.max.y);
            match s.class {
                Class::FLOOR => assert_eq!(y1, 0.0),
                Class::CEILING => assert_eq!(y0, top),
                _ => assert!(y0 >= 0.0 && y1 <= top, "seed {} {s:?}", h.seed),
            }
        }
    }
}

#[test]
fn objects_lie_inside_their_rooms() {
    let eps = 1e-4;
    for h in houses() {
        for o in &h.objects {
            let r = &h.rooms[o.room].rect;
            let b = &o.aabb;
            assert!(
                b.min.x >= r.x0 - eps
                    && b.max.x <= r.x1 + eps
                    && b.min.z >= r.z0 - eps
                    && b.max.z <= r.z1 + eps,
                "seed {} {o:?} outside {r:?}",
                h.seed
            );
        }
    }
}

/// The class every room of a type must hold.
fn essential(t: RoomType) -> Option<Class> {
    match t {
        RoomType::Bedroom => Some(Class::BED),
        RoomType::Bathroom => Some(Class::TOILET),
        RoomType::Kitchen => Some(Class::COUNTER),
        RoomType::LivingRoom => Some(Class::SOFA),
        RoomType::DiningRoom | RoomType::Office => Some(Class::TABLE),
        RoomType::Laundry => Some(Class::APPLIANCES),
        RoomType::Hallway => None,
    }
}

#[test]
fn rooms_hold_what_their_type_calls_for() {
    for h in houses() {
        for r in &h.rooms {
            let classes: BTreeSet<Class> = h
                .objects
                .iter()
                .filter(|o| o.room == r.id)
                .map(|o| o.class)
                .collect();
            if let Some(c) = essential(r.room_type) {
                assert!(
                    classes.contains(&c),
                    "seed {} {r:?} has {classes:?}",
                    h.seed
                );
            }
            if r.room_type == RoomType::Kitchen {
                assert!(classes.contains(&Class::SINK), "seed {} kitchen", h.seed);
            }
        }
    }
}

#[test]
fn instance_ids_are_unique_per_object() {
    for h in houses() {
        let mut seen = BTreeSet::new();
        for o in &h.objects {
            assert!(
                o.instance >= 1 && seen.insert(o.instance),
                "seed {}",
                h.seed
            );
            let solids: Vec<_> = h
                .solids
                .iter()
                .filter(|s| s.instance == o.instance)
                .collect();
            assert!(!solids.is_empty(), "seed {} {o:?} has no solids", h.seed);
            let around = solids.iter().fold(Aabb::empty(), |a, s| a.union(&s.aabb));
            assert_eq!(around, o.aabb, "seed {}", h.seed);
        }
        for w in &h.windows {
            assert!(seen.insert(w.instance), "seed {} window {w:?}", h.seed);
        }
        assert!(h.solids.iter().all(|s| s.instance >= 1));
    }
}

/// Share of the room's floor under furniture standing on it, counted on a 10 cm raster.
fn covered_fraction(h: &House, room: usize, rect: &Rect) -> f32 {
    let standing: Vec<&Aabb> = h
        .objects
        .iter()
        .filter(|o| o.room == room && o.aabb.min.y <= 0.01 && o.class != Class::DOOR)
        .map(|o| &o.aabb)
        .collect();
    let (nx, nz) = ((rect.width() / 0.1) as usize, (rect.depth() / 0.1) as usize);
    let mut covered = 0;
    for j in 0..nz {
        for i in 0..nx {
            let x = rect.x0 + (i as f32 + 0.5) * 0.1;
            let z = rect.z0 + (j as f32 + 0.5) * 0.1;
            let hit = |b: &&Aabb| b.min.x <= x && x <= b.max.x && b.min.z <= z && z <= b.max.z;
            covered += usize::from(standing.iter().any(hit));
        }
    }
    covered as f32 / (nx * nz).max(1) as f32
}

#[test]
fn furniture_leaves_most_of_the_floor_free() {
    for h in houses() {
        for r in &h.rooms {
            let f = covered_fraction(h, r.id, &r.rect);
            assert!(f <= 0.40, "seed {} room {} is {f:.2} covered", h.seed, r.id);
        }
    }
}

#[test]
fn windows_sit_in_outer_walls() {
    for h in houses() {
        assert!(!h.windows.is_empty(), "seed {} has no windows", h.seed);
        for w in &h.windows {
            let c = w.aabb.center();
            assert!(h.room_at(c.x, c.z).is_none(), "seed {} {w:?}", h.seed);
            let s = w.aabb.size();
            assert!(s.x.min(s.z) < wall_m(), "pane thinner than its wall: {w:?}");
        }
    }
}

/// Classes hung flat on walls, which must not stand out into the room.
const WALL_DECOR: [Class; 6] = [
    Class::PICTURE,
    Class::MIRROR,
    Class::TOWEL,
    Class::CURTAIN,
    Class::BOARD_PANEL,
    Class::DOOR,
];

#[test]
fn wall_decorations_hug_the_walls() {
    for h in houses() {
        for o in h.objects.iter().filter(|o| WALL_DECOR.contains(&o.class)) {
            let (r, b) = (&h.rooms[o.room].rect, &o.aabb);
            let reach = [
                b.max.z - r.z0,
                r.z1 - b.min.z,
                b.max.x - r.x0,
                r.x1 - b.min.x,
            ];
            let nearest = reach.into_iter().fold(f32::INFINITY, f32::min);
            assert!(
                nearest <= 0.05 + 1e-4,
                "seed {} {o:?} stands {nearest} m out",
                h.seed
            );
        }
    }
}

#[test]
fn triangle_counts_are_plausible() {
    for h in houses() {
        let n = h.mesh().len();
        assert!(
            (2_000..=20_000).contains(&n),
            "seed {}: {n} triangles",
            h.seed
        );
    }
}

#[test]
fn config_validates_and_round_trips() {
    let cfg = GenConfig::default();
    assert_eq!(cfg.validate(), Ok(()));
    let json = serde_json::to_string(&cfg).unwrap();
    assert_eq!(serde_json::from_str::<GenConfig>(&json).unwrap(), cfg);
    let partial: GenConfig = serde_json::from_str(r#"{"max_rooms": 5}"#).unwrap();
    assert_eq!(partial.max_rooms, 5);
    assert_eq!(partial.min_rooms, cfg.min_rooms);
    assert!(serde_json::from_str::<GenConfig>(r#"{"rooms": 5}"#).is_err());
}

#[test]
fn config_refuses_values_out_of_range() {
    let base = GenConfig::default();
    let bad = [
        GenConfig {
            max_rooms: 13,
            ..base.clone()
        },
        GenConfig {
            door_width_m: 2.4,
            ..base.clone()
        },
        GenConfig {
            window_top_m: 2.6,
            ..base.clone()
        },
        GenConfig {
            ceiling_height_m: f32::NAN,
            ..base.clone()
        },
        GenConfig {
            min_hallway_width_m: 1.0,
            ..base.clone()
        },
    ];
    for cfg in &bad {
        assert!(cfg.validate().is_err(), "{cfg:?}");
        assert_eq!(cfg.clamped().validate(), Ok(()), "{cfg:?}");
    }
}

#[test]
fn unusual_configs_still_give_sound_houses() {
    let configs = [
        GenConfig {
            min_rooms: 1,
            max_rooms: 2,
            ..GenConfig::default()
        },
        GenConfig {
            min_rooms: 12,
            max_rooms: 12,
            ..GenConfig::default()
        },
        GenConfig {
            wall_thickness_m: 0.2,
            ceiling_height_m: 3.0,
            door_leaves: false,
            ..GenConfig::default()
        },
        GenConfig {
            min_room_side_m: 3.5,
            max_room_side_m: 4.0,
            ..GenConfig::default()
        },
        GenConfig {
            ceiling_height_m: -1.0,
            door_width_m: f32::INFINITY,
            ..GenConfig::default()
        },
    ];
    for cfg in &configs {
        for seed in 0..4 {
            let h = generate(seed, cfg);
            assert!(!h.rooms.is_empty(), "{cfg:?}");
            assert!(connected(&h), "{cfg:?} seed {seed}");
            assert_no_overlaps(&h);
        }
    }
}

/// Seed 20, checked by eye: the living room across the top (sofa `S` facing a coffee table
/// `T`, a fireplace `F` on the wall between it and the dining room, an armchair `c`, windows `=`
/// in the outer wall), the dining room on the right (table and chairs), the kitchen below the
/// living room (counter `K` with the stove `A` in it, fridge `A`), a short hallway from the
/// kitchen down to a bedroom (bed `B`) and the bathroom (shower `H`, toilet `W`, vanity `C`).
/// Doorways `+` join every room; the bathroom has one.
#[test]
fn ascii_plan_snapshot() {
    let plan = ascii_plan(&generate(20, &GenConfig::default()), 0.5);
    let expected = [
        "     ###====#########",
        "     #........F#....#",
        "     #........F#....#",
        "     #...TT...F#....#",
        "     #.........+....#",
        "     #c.SSSS...+..c.#",
        "     ########+##.cTc#",
        "     #KKKAK....#.TT.#",
        "     =.........#.cTc#",
        "     =.........+..c.#",
        "     =.....AA..+....#",
        "#===###++########==##",
        "#.....#..#....HH#",
        "#.....#..#....HH#",
        "#.....+..#......#",
        "#.....#..+.....C=",
        "#BBB..#..+.....C=",
        "#BBB..#..#......#",
        "#.....#..#.W....#",
        "##==#############",
    ];
    assert_eq!(plan, expected.join("\n"), "\n{plan}");
}
