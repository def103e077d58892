//! Text pictures of a small hand-built map, drawn by hand: a wall across the top, a table
//! and a chair in front of it, a floor strip, a sofa to the left, an unlabelled obstacle, and
//! a lamp above the agent's height that must not show.

use glam::Vec3;
use sasra_map::{MapConfig, SemanticMap};
use sasra_scene::{Class, Pose};

/// A 10 x 10 crop (r = 5) at 0.1 m, 5 x 5 tokens.
fn small() -> MapConfig {
    MapConfig {
        radius_cells: 5,
        tokens_per_side: 5,
        size_cells: 64,
        ..MapConfig::default()
    }
}

/// The world point at the centre of crop cell (`row`, `col`) of an agent at the origin
/// facing -z: `col + 0.5 - r` cells right (+x), `r - row - 0.5` cells ahead (-z).
fn at(row: usize, col: usize, height_m: f32) -> Vec3 {
    Vec3::new(
        0.1 * (col as f32 - 4.5),
        height_m,
        -0.1 * (4.5 - row as f32),
    )
}

fn map() -> SemanticMap {
    let mut m = SemanticMap::new(small()).unwrap();
    m.reset(&Pose::from_yaw(Vec3::ZERO, 0.0));
    let mut put = |row, col, h, class: Class| assert!(m.add_point(at(row, col, h), 0.0, class.0));
    for col in 0..10 {
        put(0, col, 1.0, Class::WALL);
        put(1, col, 0.0, Class::FLOOR);
        put(2, col, 0.02, Class::FLOOR);
    }
    put(1, 2, 0.7, Class::TABLE);
    put(1, 7, 0.4, Class::CHAIR);
    put(6, 0, 0.5, Class::SOFA);
    put(8, 8, 0.3, Class::VOID);
    assert!(!m.add_point(at(3, 3, 2.0), 0.0, Class::LIGHTING.0));
    m
}

#[test]
fn facing_ahead() {
    let expect = "\
+----------+
|##########|
|..e....c..|
|..........|
|          |
|     ^    |
|          |
|j         |
|          |
|        # |
|          |
+----------+
";
    assert_eq!(map().to_ascii(&Pose::from_yaw(Vec3::ZERO, 0.0)), expect);
}

#[test]
fn turned_left_what_was_ahead_is_on_the_right() {
    let expect = "\
+----------+
|   j   ..#|
|       ..#|
|       .e#|
|       ..#|
|     ^ ..#|
|       ..#|
|       ..#|
|       .c#|
| #     ..#|
|       ..#|
+----------+
";
    let pose = Pose::from_yaw(Vec3::ZERO, std::f32::consts::FRAC_PI_2);
    assert_eq!(map().to_ascii(&pose), expect);
}

#[test]
fn the_rgb_picture_uses_the_palette() {
    let m = map();
    let (w, h, rgb) = m.to_rgb();
    assert_eq!((w, h, rgb.len()), (64, 64, 64 * 64 * 3));
    let px = |p: Vec3| {
        let (c, r) = m.cell_of(p).unwrap();
        let i = (r * 64 + c) * 3;
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    assert_eq!(px(at(1, 2, 0.0)), Class::TABLE.color());
    assert_eq!(px(at(0, 5, 0.0)), Class::WALL.color());
    assert_eq!(px(at(2, 5, 0.0)), Class::FLOOR.color());
    assert_eq!(px(at(8, 8, 0.0)), [64; 3]);
    assert_eq!(px(at(9, 9, 0.0)), [255; 3]);
}

/// The egocentric crop in colour has the text picture's orientation (row 0 ahead, column 0
/// left) and the global picture's palette: the table drawn `e` at crop cell (1, 2) is the
/// table's colour there, and an unseen cell is white.
#[test]
fn the_egocentric_rgb_crop_is_the_text_crop_in_colour() {
    let m = map();
    let pose = Pose::from_yaw(Vec3::ZERO, 0.0);
    let (w, h, rgb) = m.egocentric_rgb(&pose);
    assert_eq!((w, h, rgb.len()), (10, 10, 10 * 10 * 3));
    let text: Vec<Vec<char>> = m
        .to_ascii(&pose)
        .lines()
        .skip(1)
        .take(10)
        .map(|l| l.chars().skip(1).take(10).collect())
        .collect();
    let px = |row: usize, col: usize| {
        let i = (row * 10 + col) * 3;
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    for (row, line) in text.iter().enumerate() {
        for (col, &c) in line.iter().enumerate() {
            match c {
                ' ' => assert_eq!(px(row, col), [255; 3], "({row}, {col}) unseen"),
                '.' => assert_eq!(px(row, col), Class::FLOOR.color(), "({row}, {col}) free"),
                _ => {}
            }
        }
    }
    assert_eq!(text[1][2], 'e', "the table's letter");
    assert_eq!(px(1, 2), Class::TABLE.color());
}
