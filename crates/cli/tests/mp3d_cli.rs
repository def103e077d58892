//! `sasra scene export --layout mp3d`: a generated house written as a Matterport3D scan in
//! Habitat's layout (z-up glb, a semantic PLY with object ids only, the `.house` that classes
//! them) renders, read back with `--up z`, the same RGB, depth and semantic images as the house.

mod common;

use common::{sasra, temp_dir};

#[test]
fn a_house_exported_as_an_mp3d_scan_renders_the_same_images() {
    let dir = temp_dir("mp3d");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    sasra(&["scene", "gen", "--seed", "4", "--out", &d("house")]);
    let said = sasra(&[
        "scene",
        "export",
        &d("house"),
        "--out",
        &d("mp3d/scan4"),
        "--layout",
        "mp3d",
    ]);
    for f in ["scan4.glb", "scan4_semantic.ply", "scan4.house"] {
        assert!(said.contains(f), "{said}");
        assert!(dir.join("mp3d/scan4").join(f).is_file(), "{f}");
    }
    let render = |scene: &str, up: &str, out: &str| {
        sasra(&[
            "render",
            &d(scene),
            "--up",
            up,
            "--position",
            "2.1,0,3.4",
            "--size",
            "64",
            "--out",
            &d(out),
        ])
    };
    render("house", "y", "house-frame");
    render("mp3d/scan4/scan4_semantic.ply", "z", "ply-frame");
    render("mp3d/scan4/scan4.glb", "z", "glb-frame");
    for f in ["rgb.png", "depth.png", "semantic.png"] {
        let house = std::fs::read(dir.join("house-frame").join(f)).unwrap();
        assert_eq!(
            house,
            std::fs::read(dir.join("ply-frame").join(f)).unwrap(),
            "{f}"
        );
        assert_eq!(
            house,
            std::fs::read(dir.join("glb-frame").join(f)).unwrap(),
            "{f}"
        );
    }
}
