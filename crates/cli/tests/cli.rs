//! The real binary on tiny inputs, as a user runs it.

mod common;

use common::{read_png_u16, read_png_u8, sasra, sasra_fails, temp_dir};

#[test]
fn scene_gen_is_deterministic_and_exports_every_format() {
    let dir = temp_dir("scene_gen");
    let (a, b) = (dir.join("a"), dir.join("b"));
    sasra(&["scene", "gen", "--seed", "5", "--out", a.to_str().unwrap()]);
    sasra(&["scene", "gen", "--seed", "5", "--out", b.to_str().unwrap()]);
    for f in ["house.json", "house.glb"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between two runs with one seed"
        );
    }
    for ext in ["glb", "gltf", "obj", "ply"] {
        let out = dir.join(format!("house.{ext}"));
        let said = sasra(&[
            "scene",
            "export",
            a.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(said.contains("triangles"), "{said}");
        // The exported mesh is itself a scene the tools accept.
        let map = dir.join(format!("map_{ext}.png"));
        sasra(&["map", out.to_str().unwrap(), "--out", map.to_str().unwrap()]);
        assert!(map.exists());
    }

    // The same house written z up, as raw Matterport meshes are: read with --up z it is the
    // same scene; a generated house given an up axis is refused.
    let glb = dir.join("house.glb");
    let mut mesh = sasra_scene::io::import(&glb).unwrap();
    for t in &mut mesh.triangles {
        t.v = t.v.map(|p| glam::Vec3::new(p.x, -p.z, p.y));
    }
    let z_up = dir.join("house_z_up.ply");
    sasra_scene::io::export(&mesh, &z_up).unwrap();
    let (map_y, map_z) = (dir.join("map_y.png"), dir.join("map_z.png"));
    sasra(&[
        "map",
        glb.to_str().unwrap(),
        "--out",
        map_y.to_str().unwrap(),
    ]);
    let z = z_up.to_str().unwrap();
    sasra(&["map", z, "--up", "z", "--out", map_z.to_str().unwrap()]);
    assert_eq!(
        std::fs::read(&map_y).unwrap(),
        std::fs::read(&map_z).unwrap()
    );
    let err = sasra_fails(&["map", a.to_str().unwrap(), "--up", "z", "--out", z]);
    assert!(err.contains("up axis applies to mesh files only"), "{err}");
}

#[test]
fn render_writes_the_four_images() {
    let dir = temp_dir("render_four");
    let house = dir.join("house");
    sasra(&[
        "scene",
        "gen",
        "--seed",
        "3",
        "--out",
        house.to_str().unwrap(),
    ]);
    let out = dir.join("frame");
    // Any navigable point: the demo's map is not needed, ask the nav grid through --anywhere
    // being absent and a point the error suggests.
    let err = sasra_fails(&[
        "render",
        house.to_str().unwrap(),
        "--position",
        "-100,0,-100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(err.contains("not on the navigable space"), "{err}");
    let nearest = err
        .split("nearest navigable point is ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .expect("the error names the nearest navigable point")
        .trim_end_matches(';');
    sasra(&[
        "render",
        house.to_str().unwrap(),
        "--position",
        nearest,
        "--rotation",
        "0,0.3826834,0,0.9238795",
        "--size",
        "32",
        "--out",
        out.to_str().unwrap(),
    ]);
    let depth = read_png_u16(&out.join("depth.png"));
    let class = read_png_u8(&out.join("semantic.png"));
    assert_eq!((depth.len(), class.len()), (32 * 32, 32 * 32));
    assert!(
        depth.iter().all(|d| *d <= 10_000),
        "depth is clipped to 10 m"
    );
    assert!(depth.iter().any(|d| *d > 0), "something is in view");
    assert!(class.iter().all(|c| *c <= 40));
    assert!(out.join("rgb.png").exists() && out.join("semantic_color.png").exists());
    let instance = read_png_u16(&out.join("instance.png"));
    // Every pixel that shows a class shows an object instance, and only those.
    assert!(class
        .iter()
        .zip(&instance)
        .all(|(c, i)| (*c == 0) == (*i == 0)));
}

#[test]
fn bad_input_is_a_clear_error_not_a_panic() {
    let dir = temp_dir("bad_input");
    let house = dir.join("house");
    sasra(&[
        "scene",
        "gen",
        "--seed",
        "1",
        "--out",
        house.to_str().unwrap(),
    ]);
    let h = house.to_str().unwrap();
    let out = dir.join("o");
    let o = out.to_str().unwrap();

    let missing = dir.join("missing.glb");
    let err = sasra_fails(&[
        "render",
        missing.to_str().unwrap(),
        "--position",
        "0,0,0",
        "--out",
        o,
    ]);
    assert!(err.contains("missing.glb"), "{err}");

    let corrupt = dir.join("corrupt.glb");
    std::fs::write(&corrupt, b"glTF\x02\x00\x00\x00garbage").unwrap();
    let err = sasra_fails(&["map", corrupt.to_str().unwrap(), "--out", o]);
    assert!(err.contains("corrupt.glb"), "{err}");

    let err = sasra_fails(&[
        "render",
        h,
        "--position",
        "0,0,0",
        "--rotation",
        "0,0,0,0",
        "--out",
        o,
    ]);
    assert!(err.contains("zero norm"), "{err}");

    let err = sasra_fails(&["render", h, "--position", "0,0", "--out", o]);
    assert!(err.contains("expected 3"), "{err}");

    let err = sasra_fails(&["render", h, "--position", "0,0,0", "--out", o, "--colour"]);
    assert!(err.contains("--colour"), "{err}");

    let not_a_scene = dir.join("notes.txt");
    std::fs::write(&not_a_scene, "hello").unwrap();
    let err = sasra_fails(&["map", not_a_scene.to_str().unwrap(), "--out", o]);
    assert!(err.contains("unsupported scene format"), "{err}");

    let bad_json = dir.join("bad");
    std::fs::create_dir_all(&bad_json).unwrap();
    std::fs::write(bad_json.join("house.json"), "{\"seed\": 1}").unwrap();
    let err = sasra_fails(&["map", bad_json.to_str().unwrap(), "--out", o]);
    assert!(err.contains("house.json"), "{err}");
}

#[test]
fn eval_batch_is_for_learned_agents_and_at_least_one() {
    let dir = temp_dir("eval_batch");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    let eval = |agent: &str, batch: &str| {
        sasra_fails(&[
            "eval",
            "--agent",
            agent,
            "--split",
            &d("none"),
            "--scenes",
            &d("none"),
            "--out",
            &d("o"),
            "--batch",
            batch,
        ])
    };
    let err = eval("random", "4");
    assert!(err.contains("--batch is for learned agents"), "{err}");
    let err = eval("sasra", "0");
    assert!(err.contains("--batch") && err.contains('0'), "{err}");
    let help = sasra(&["eval", "--help"]);
    assert!(
        help.contains("--batch") && help.contains("side by side"),
        "{help}"
    );
}

#[test]
fn bench_prints_one_json_line_each() {
    let dir = temp_dir("bench");
    let house = dir.join("house");
    sasra(&[
        "scene",
        "gen",
        "--seed",
        "2",
        "--out",
        house.to_str().unwrap(),
    ]);
    for (target, key) in [
        ("render", "frames_per_s"),
        ("nav", "queries_per_s"),
        ("expert", "actions_per_s"),
    ] {
        let out = sasra(&[
            "bench",
            target,
            house.to_str().unwrap(),
            "--seconds",
            "0",
            "--size",
            "16",
        ]);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 1, "{out}");
        let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
        assert!(v[key].as_f64().unwrap() > 0.0, "{out}");
    }
}

#[test]
fn demo_writes_frames_and_a_map() {
    let dir = temp_dir("demo");
    let out = dir.join("demo");
    let said = sasra(&[
        "demo",
        "--seed",
        "4",
        "--size",
        "24",
        "--epochs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(said.contains("map.png"), "{said}");
    assert!(out.join("map.png").exists());
    assert!(out.join("frames").join("000.png").exists());
    assert!(out.join("house").join("house.json").exists());
    // The small SASRA: trained by the protocol, evaluated beside the blind agents, drawn.
    assert!(out
        .join("train/sasra/best/checkpoint.safetensors")
        .is_file());
    let stats = out.join("eval/sasra/stats.json");
    let stats: serde_json::Value = serde_json::from_slice(&std::fs::read(stats).unwrap()).unwrap();
    assert_eq!(stats["num_episodes"], 18, "{stats}");
    assert!(said.contains("\nsasra "), "{said}");
    assert!(out.join("show/overview.png").is_file() && out.join("show/episode.gif").is_file());

    // Again in the same directory with another seed: the rerun replaces what the first made
    // (its evaluations included, which would otherwise be refused as changed options).
    let frames = |d: &std::path::Path| std::fs::read_dir(d.join("frames")).unwrap().count();
    let house = std::fs::read(out.join("house/house.json")).unwrap();
    let again = sasra(&[
        "demo",
        "--seed",
        "5",
        "--size",
        "24",
        "--epochs",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(again.contains("house 5"), "{again}");
    assert!(
        !out.join("train").exists() && !out.join("show").exists(),
        "the first run's SASRA was left"
    );
    assert!(std::fs::read(out.join("house/house.json")).unwrap() != house);
    let fresh = dir.join("fresh");
    sasra(&[
        "demo",
        "--seed",
        "5",
        "--size",
        "24",
        "--epochs",
        "0",
        "--out",
        fresh.to_str().unwrap(),
    ]);
    assert_eq!(
        frames(&out),
        frames(&fresh),
        "frames of the first run were left"
    );

    // A directory that is not a demo's is not emptied.
    let other = dir.join("other");
    std::fs::create_dir_all(other.join("eval")).unwrap();
    let err = sasra_fails(&["demo", "--size", "24", "--out", other.to_str().unwrap()]);
    assert!(err.contains("demo.json") && err.contains("eval"), "{err}");
    assert!(other.join("eval").is_dir());
}
