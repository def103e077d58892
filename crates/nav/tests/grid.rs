//! The navigable space: what blocks, what is walked on, erosion, the two builders' agreement,
//! and the point queries.

use glam::Vec3;
use sasra_nav::testhouse::{self, Furniture, FurnitureKind, Plan, PlanDoor, PlanRoom};
use sasra_nav::{CellKind, NavConfig, NavError, NavGrid};
use sasra_scene::{House, Mesh, Rng, RoomType};

fn grid(house: &House) -> NavGrid {
    NavGrid::from_house(house, &NavConfig::default()).unwrap()
}

fn p(x: f32, z: f32) -> Vec3 {
    Vec3::new(x, 0.0, z)
}

#[test]
fn an_open_room_is_shrunk_by_the_radius() {
    let g = grid(&testhouse::open_room(4.0, 3.0));
    // Walls end exactly on cell edges, so the shrunk floor is exact: [0.1, 3.9] x [0.1, 2.9].
    assert!(
        (g.navigable_area_m2() - 3.8 * 2.8).abs() < 1e-3,
        "{}",
        g.navigable_area_m2()
    );
    assert!(g.is_navigable(p(0.101, 0.101)) && g.is_navigable(p(3.899, 2.899)));
    assert!(!g.is_navigable(p(0.099, 1.0)) && !g.is_navigable(p(2.0, 2.901)));
    assert_eq!(g.cell_kind(p(0.05, 1.0)), CellKind::TooClose);
    assert_eq!(g.cell_kind(p(-0.05, 1.0)), CellKind::Blocked);
    assert_eq!(g.cell_kind(p(-5.0, 1.0)), CellKind::NoFloor);
}

#[test]
fn height_classes_of_furniture() {
    let g = grid(&testhouse::five_rooms());
    // Blocking: bed (0.55 m), table top on legs (0.7-0.75 m), cabinet, sofa, plant.
    for q in [
        p(1.3, 1.1),
        p(6.25, 1.7),
        p(3.9, 0.5),
        p(6.5, 8.8),
        p(8.5, 4.5),
    ] {
        assert_eq!(g.cell_kind(q), CellKind::Blocked, "{q}");
    }
    // Walked on or under: the rug (0.01 m), the low step (0.15 m), the wall shelf (1.6 m up).
    for q in [p(2.0, 2.8), p(6.5, 6.6), p(8.7, 2.0)] {
        assert!(g.is_navigable(q), "{q}");
    }
    // Doorways are open under their lintels.
    for q in [
        p(2.7, 4.0),
        p(5.85, 4.0),
        p(2.25, 5.5),
        p(7.65, 5.5),
        p(4.5, 7.1),
    ] {
        assert!(g.is_navigable(q), "{q}");
    }
    assert_eq!(g.island_count(), 1);
}

#[test]
fn clearance_is_the_distance_to_the_walls() {
    let g = grid(&testhouse::open_room(4.0, 3.0));
    let mut rng = Rng::new(1);
    for _ in 0..500 {
        let q = g.sample_navigable(&mut rng);
        let want = q.x.min(4.0 - q.x).min(q.z).min(3.0 - q.z);
        assert!(
            (g.clearance_m(q) - want).abs() < 1e-4,
            "{q}: {} vs {want}",
            g.clearance_m(q)
        );
        // The navigable space's edge is the radius further in.
        assert!((g.distance_to_edge_m(q) - (want - 0.1)).abs() < 1e-4);
    }
    assert_eq!(g.clearance_m(p(-3.0, 1.0)), 0.0);
    assert_eq!(g.clearance_m(Vec3::NAN), 0.0);
}

#[test]
fn snap_finds_the_nearest_navigable_point() {
    let g = grid(&testhouse::five_rooms());
    let mut rng = Rng::new(2);
    for _ in 0..300 {
        let q = p(rng.range_f32(-2.0, 11.0), rng.range_f32(-2.0, 11.0));
        let s = g.snap(q).unwrap();
        assert!(g.is_navigable(s) && s.y == g.floor_y_m());
        if g.is_navigable(q) {
            assert_eq!((s.x, s.z), (q.x, q.z));
            continue;
        }
        // Brute force over the navigable cells' squares.
        let geom = g.geom();
        let best = g
            .navigable_cells()
            .iter()
            .map(|c| geom.distance_to_cell(q.x, q.z, *c as usize))
            .fold(f32::INFINITY, f32::min);
        let got = (s - q).with_y(0.0).length();
        assert!(got <= best + 0.6 * geom.cell_size_m, "{q}: {got} vs {best}");
    }
    assert_eq!(g.snap(Vec3::new(f32::NAN, 0.0, 1.0)), None);
    assert!(g.snap(Vec3::new(1e30, 0.0, -1e30)).is_some());
}

#[test]
fn sampling_is_deterministic_and_uniform() {
    let g = grid(&testhouse::open_room(4.0, 2.0));
    let draw = |seed| {
        let mut rng = Rng::new(seed);
        (0..20_000)
            .map(|_| g.sample_navigable(&mut rng))
            .collect::<Vec<_>>()
    };
    let a = draw(9);
    assert_eq!(a, draw(9));
    assert!(a.iter().all(|q| g.is_navigable(*q)));
    // The navigable floor is [0.1, 3.9] x [0.1, 1.9]; a quarter of it lies left of x = 1.05.
    let left = a.iter().filter(|q| q.x < 1.05).count() as f32 / a.len() as f32;
    assert!((left - 0.25).abs() < 0.015, "{left}");
}

/// A small house drawn at 0.1 m cells: two rooms, a door, a table, a cabinet, a rug.
fn small_house() -> House {
    let mut plan = Plan::new(
        vec![0.0, 2.5, 4.0],
        vec![0.0, 2.0],
        vec![
            PlanRoom::new(RoomType::Bedroom, [0, 0, 1, 1]),
            PlanRoom::new(RoomType::Bathroom, [1, 0, 2, 1]),
        ],
        vec![PlanDoor::new(0, 1, 0.8, 0.5)],
    );
    plan.furniture = vec![
        Furniture::new(FurnitureKind::Table, 0.5, 0.4, 1.2, 0.9),
        Furniture::new(FurnitureKind::Cabinet, 3.2, 1.3, 3.9, 1.9),
        Furniture::new(FurnitureKind::Rug, 0.5, 1.2, 2.0, 1.8),
    ];
    plan.build()
}

#[test]
fn ascii_snapshot() {
    let cfg = NavConfig {
        cell_size_m: 0.1,
        margin_cells: 1,
        ..NavConfig::default()
    };
    let g = NavGrid::from_house(&small_house(), &cfg).unwrap();
    // Checked by eye: outer walls in rows 1 and 20, the 0.8 m door gap in rows 7-14 of
    // column 25, the table in rows 5-9, the cabinet against the east wall, the rug invisible.
    // The first line is the empty margin row; the picture starts after the opening newline.
    let want = r#"

 ########################################
 #:::::::::::::::::::::::#::::::::::::::#
 #:.....................:#:............:#
 #:..:::::::::..........:#:............:#
 #:..:#######:..........:#:............:#
 #:..:#######:..........:#:............:#
 #:..:#######:..........:::............:#
 #:..:#######:.........................:#
 #:..:#######:.........................:#
 #:..:::::::::.........................:#
 #:....................................:#
 #:....................................:#
 #:.............................::::::::#
 #:.....................:::.....:########
 #:.....................:#:.....:########
 #:.....................:#:.....:########
 #:.....................:#:.....:########
 #:.....................:#:.....:########
 #:::::::::::::::::::::::#:::::::########
 ########################################

"#;
    assert_eq!(format!("\n{}", g.to_ascii()), want, "\n{}", g.to_ascii());
}

/// Cells navigable in only one of the grids: `(only in a, only in b, deepest)`, the last the
/// largest distance from the edge (m) of such a cell in the grid that calls it navigable.
fn disagreement(a: &NavGrid, b: &NavGrid) -> (usize, usize, f32) {
    assert_eq!(a.geom(), b.geom());
    let geom = a.geom();
    let (mut only_a, mut only_b, mut deepest) = (0, 0, 0.0f32);
    for idx in 0..geom.len() {
        let (x, z) = geom.center(idx);
        let q = p(x, z);
        match (a.is_navigable(q), b.is_navigable(q)) {
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            _ => continue,
        }
        deepest = deepest.max(a.distance_to_edge_m(q).max(b.distance_to_edge_m(q)));
    }
    (only_a, only_b, deepest)
}

#[test]
fn house_and_mesh_builders_agree() {
    let cfg = NavConfig::default();
    let mut houses = vec![
        testhouse::five_rooms(),
        testhouse::corridor_house(),
        testhouse::wall_room(),
    ];
    houses.extend((1..=6).map(testhouse::random_house));
    for (k, house) in houses.iter().enumerate() {
        let a = NavGrid::from_house(house, &cfg).unwrap();
        let b = NavGrid::from_mesh(&house.mesh(), &cfg).unwrap();
        let (only_house, only_mesh, deepest) = disagreement(&a, &b);
        // The mesh's faces are rasterised conservatively, so it blocks a superset and its
        // boundary sits up to a cell further in; they differ nowhere else.
        assert_eq!(only_mesh, 0, "house {k}");
        assert!(deepest <= 2.0 * cfg.cell_size_m, "house {k}: {deepest}");
        let ratio = b.navigable_area_m2() / a.navigable_area_m2();
        assert!(
            (0.9..=1.0).contains(&ratio),
            "house {k}: {only_house} cells, {ratio}"
        );
    }
}

#[test]
fn mesh_floor_level_and_multiple_storeys() {
    // Two storeys of the same room: the lower one is the floor level.
    let house = testhouse::open_room(4.0, 3.0);
    let mut mesh = house.mesh();
    let upper: Vec<_> = house
        .mesh()
        .triangles
        .into_iter()
        .map(|mut t| {
            t.v.iter_mut().for_each(|v| v.y += 3.0);
            t
        })
        .collect();
    mesh.triangles.extend(upper);
    let g = NavGrid::from_mesh(&mesh, &NavConfig::default()).unwrap();
    assert_eq!(g.floor_y_m(), 0.0);
    assert!(g.is_navigable(p(2.0, 1.5)));
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let cfg = NavConfig::default();
    let bad = NavConfig {
        cell_size_m: -1.0,
        ..cfg.clone()
    };
    assert!(matches!(
        NavGrid::from_house(&testhouse::five_rooms(), &bad),
        Err(NavError::InvalidConfig {
            field: "cell_size_m",
            ..
        })
    ));
    assert_eq!(
        NavGrid::from_mesh(&Mesh::new(), &cfg).unwrap_err(),
        NavError::NoFloor
    );
    let mut no_floor = testhouse::open_room(3.0, 3.0);
    no_floor
        .solids
        .retain(|s| s.class != sasra_scene::Class::FLOOR);
    assert_eq!(
        NavGrid::from_house(&no_floor, &cfg).unwrap_err(),
        NavError::NoFloor
    );
    assert!(matches!(
        NavGrid::from_house(&testhouse::open_room(0.15, 3.0), &cfg),
        Err(NavError::EmptyNavigableSpace { .. })
    ));
    let tiny = NavConfig {
        cell_size_m: 1e-4,
        ..cfg.clone()
    };
    assert!(matches!(
        NavGrid::from_house(&testhouse::five_rooms(), &tiny),
        Err(NavError::GridTooLarge { .. })
    ));
    let g = grid(&testhouse::open_room(3.0, 3.0));
    for q in [Vec3::NAN, Vec3::INFINITY, Vec3::splat(-1e38)] {
        assert!(!g.is_navigable(q));
        let _ = (
            g.clearance_m(q),
            g.distance_to_edge_m(q),
            g.line_of_sight(q, p(1.0, 1.0)),
        );
    }
}

/// `t` wound the other way: the same face, facing the other side.
fn flipped(mut t: sasra_scene::Triangle) -> sasra_scene::Triangle {
    t.v.swap(1, 2);
    t
}

#[test]
fn floor_faces_that_face_down_are_turned_or_reported() {
    let cfg = NavConfig::default();
    // Without its ceiling, as a scan often is (its top would otherwise outweigh a floor with
    // half its faces turned over, and be taken for the floor level).
    let mut mesh = testhouse::open_room(4.0, 3.0).mesh();
    mesh.triangles
        .retain(|t| t.class != sasra_scene::Class::CEILING);
    let reference = NavGrid::from_mesh(&mesh, &cfg).unwrap();
    // Every other upward floor face wound the other way, as scans often leave them.
    let mut mixed = mesh.clone();
    let mut k = 0;
    for t in mixed.triangles.iter_mut() {
        if t.class == sasra_scene::Class::FLOOR && t.normal().y > 0.0 {
            if k % 2 == 1 {
                *t = flipped(*t);
            }
            k += 1;
        }
    }
    assert!(k >= 2);
    let g = NavGrid::from_mesh(&mixed, &cfg).unwrap();
    assert_eq!(g.navigable_area_m2(), reference.navigable_area_m2());

    // Nothing faces up: the error says what faces down and how to read the mesh.
    let mut down = Mesh::new();
    let q = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 0.0),
    ];
    down.push_quad(q, sasra_scene::Class::FLOOR, 0, [9, 9, 9]);
    let flipped_quad: Vec<_> = down.triangles.iter().map(|t| flipped(*t)).collect();
    let upward = down.triangles[0].normal().y > 0.0;
    down.triangles = if upward { flipped_quad } else { down.triangles };
    let err = NavGrid::from_mesh(&down, &cfg).unwrap_err();
    assert_eq!(
        err,
        NavError::FloorFacesDown {
            triangles: 2,
            area_m2: 16.0
        }
    );
    assert!(err.to_string().contains("--up z"), "{err}");
}
