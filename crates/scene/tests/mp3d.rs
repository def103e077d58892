//! Matterport3D's semantics as Habitat ships them: a `_semantic.ply` with object ids only and
//! the `.house` that classes them, written from a generated house in those layouts and read
//! back to the same classes; a hand-written `.house` read by Habitat's rules; refusals by line.

use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::io::{self, mp3d};
use sasra_scene::Class;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sasra-mp3d-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_house_written_in_habitats_layout_reads_back_with_its_classes() {
    let mesh = generate(3, &GenConfig::default()).mesh();
    let dir = temp_dir("layout").join("scan1");
    std::fs::create_dir_all(&dir).unwrap();
    let ply = dir.join("scan1_semantic.ply");
    mp3d::write_semantic(&mesh, &ply).unwrap();

    // The header is the one habitat-sim's saveSemMeshPLY writes: no class on the faces.
    let bytes = std::fs::read(&ply).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let expected = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\n\
         property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n\
         property uchar blue\nelement face {}\nproperty list uchar int vertex_indices\n\
         property int object_id\nend_header\n",
        mesh.len() * 3,
        mesh.len()
    );
    assert_eq!(std::str::from_utf8(&bytes[..end]).unwrap(), expected);

    let (read, warnings) = io::import_with_warnings(&ply).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    // Every face keeps its class and colour; the objects are the (instance, class) pairs.
    let mesh = mp3d::as_objects(&mesh);
    let differ: Vec<_> = read
        .triangles
        .iter()
        .zip(&mesh.triangles)
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.instance, a.class, b.class))
        .collect();
    assert!(
        differ.is_empty(),
        "{} faces differ, first {:?}",
        differ.len(),
        &differ[..differ.len().min(5)]
    );
    assert_eq!(read.len(), mesh.len());

    // Without its .house the faces have instances but no class, and a warning says why.
    std::fs::remove_file(dir.join("scan1.house")).unwrap();
    let (bare, warnings) = io::import_with_warnings(&ply).unwrap();
    assert!(bare.triangles.iter().all(|t| t.class == Class::VOID));
    assert!(
        warnings[0].contains("scan1.house beside it"),
        "{warnings:?}"
    );
}

const HOUSE: &str = "ASCII 1.1
H 17DRP5sb8fy none 0 0 0 0 0 4 3 2 0 1  0 0 0 0 0  -1 -1 -1 1 1 1  0 0 0 0 0
L 0 2 - 0 0 0  -1 -1 -1 1 1 1  0 0 0 0 0
R 0 0 0 0 b  0 0 0  -1 -1 -1 1 1 1  0 0 0 0 0
R 1 0 0 0 -  0 0 0  -1 -1 -1 1 1 1  0 0 0 0 0
C 0 3 kitchen#chair 3 chair 0 0 0 0 0
C 1 120 unknown#thing 41 unlabeled 0 0 0 0 0
C 2 5 table 5 table 0 0 0 0 0
O 0 0 0 0 0 0  1 0 0  0 1 0  1 1 1 0 0 0 0 0 0 0 0
O 1 1 1 0 0 0  1 0 0  0 1 0  1 1 1 0 0 0 0 0 0 0 0
O 2 0 -1 0 0 0  1 0 0  0 1 0  1 1 1 0 0 0 0 0 0 0 0
O 3 1 2 0 0 0  1 0 0  0 1 0  1 1 1 0 0 0 0 0 0 0 0
E 0 0 1000000 0.5 0 0 0 -1 -1 -1 1 1 1  0 0 0 0 0
";

#[test]
fn habitats_rules_for_classes_and_regions() {
    let house = mp3d::House::parse(HOUSE).unwrap();
    assert_eq!(house.class_of(0), Class::CHAIR);
    assert_eq!(
        house.class_of(1),
        Class::VOID,
        "mpcat40 41 (unlabeled) is void"
    );
    assert_eq!(house.class_of(2), Class::VOID, "no category");
    assert_eq!(house.class_of(3), Class::TABLE);
    assert_eq!(house.class_of(-1), Class::VOID, "no object");
    assert_eq!(
        house.class_of(99),
        Class::VOID,
        "an object the house does not list"
    );
    assert_eq!(house.categories[&0].label_name, "kitchen chair");
    assert_eq!(house.region_label_of(0), Some('b'));
    assert_eq!(house.region_label_of(1), None, "`-` is no label");
    assert_eq!(house.levels, vec![0]);
}

#[test]
fn bad_house_files_are_refused_naming_the_line() {
    let cases: [(&str, &str); 5] = [
        ("ply\n", "1: not a Matterport .house file"),
        (
            "ASCII 1.1\nC 0 3 chair 44 x 0 0 0 0 0\n",
            "2: C record: mpcat40_id 44 is not",
        ),
        (
            "ASCII 1.1\nO 0 0\n",
            "2: O record: no field 3 (category_index)",
        ),
        (
            "ASCII 1.1\nO 0 0 x\n",
            "2: O record: category_index \"x\" is not an integer",
        ),
        (
            "ASCII 1.1\nO 0 0 1\n\nO 0 0 2\n",
            "4: object 0 is defined twice",
        ),
    ];
    let dir = temp_dir("bad");
    for (text, want) in cases {
        let path = dir.join("x.house");
        std::fs::write(&path, text).unwrap();
        let err = mp3d::House::read(&path).unwrap_err().to_string();
        assert!(err.contains(want), "{text:?}: {err}");
        assert!(err.starts_with(&path.display().to_string()), "{err}");
    }
}
