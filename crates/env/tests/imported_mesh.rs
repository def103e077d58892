//! A house exported as a mesh and read back is a scene like any user's: the navigable space
//! is built from its triangles, and the expert still reaches every goal.

use sasra_env::{rollout, Env, EnvConfig, EpisodeSpec, ExpertPolicy, World};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{io, Pose, Rng, Scene};
use std::sync::Arc;

#[test]
fn expert_reaches_goals_in_an_imported_mesh() {
    let dir = std::env::temp_dir().join(format!("sasra-env-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("house.glb");
    let house = generate(21, &GenConfig::default());
    io::export(&house.mesh(), &path).unwrap();
    let scene = Scene::load(&path).unwrap();
    assert!(scene.house.is_none(), "a mesh file carries no layout");

    let cfg = EnvConfig::default();
    let mesh_world = Arc::new(World::build(scene, &cfg).unwrap());
    let house_world = World::build(Scene::from_house(house, "mem"), &cfg).unwrap();
    // The two builders see nearly the same navigable space: the mesh builder rasterises
    // triangles conservatively, so it loses up to a cell along the obstacles' edges (a ring of
    // 5 cm cells along ~100 m of edge is 5 m2).
    let (a, b) = (
        mesh_world.grid.navigable_area_m2(),
        house_world.grid.navigable_area_m2(),
    );
    assert!(a <= b && b - a < 0.1 * b, "mesh {a} m2 vs house {b} m2");

    let mut env = Env::new(Arc::clone(&mesh_world), cfg.clone());
    let mut rng = Rng::new(5);
    for k in 0..20 {
        let spec = EpisodeSpec {
            episode_id: k,
            scene_id: "house.glb".into(),
            start: Pose::from_yaw(mesh_world.grid.sample_navigable(&mut rng), k as f32),
            goal: mesh_world.grid.sample_navigable(&mut rng),
            instruction_tokens: vec![],
            instruction_text: String::new(),
        };
        let rec = rollout(&mut env, &mut ExpertPolicy, &spec).unwrap();
        assert!(rec.stopped, "episode {k}");
        assert!(*rec.distance_to_goal_m.last().unwrap() < cfg.expert.goal_radius_m);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A Matterport scan as Habitat ships it: colour and depth come from the stage (`.glb`), classes
/// from the semantic mesh and its `.house`. Here the `.house` calls every object a plant, so
/// every pixel that sees something reads plant while colour and depth stay the stage's.
#[test]
fn a_scan_takes_colour_from_its_stage_and_classes_from_its_semantic_mesh() {
    use sasra_render::{CameraSpec, Outputs, Renderer};
    use sasra_scene::{io::mp3d, Class, UpAxis};
    let dir = std::env::temp_dir().join(format!("sasra-env-scan-{}", std::process::id()));
    let scan = dir.join("scan21");
    std::fs::create_dir_all(&scan).unwrap();
    let mesh = generate(21, &GenConfig::default()).mesh().to_up(UpAxis::Z);
    io::export(&mesh, &scan.join("scan21.glb")).unwrap();
    mp3d::write_semantic(&mesh, &scan.join("scan21_semantic.ply")).unwrap();
    let house = scan.join("scan21.house");
    let text = std::fs::read_to_string(&house).unwrap();
    let planted: String = text
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(' ').collect();
            if f[0] == "C" {
                format!("C {} {} plant 14 plant 0 0 0 0 0\n", f[1], f[2])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(&house, planted).unwrap();

    let scene = Scene::load_dataset(&scan.join("scan21.glb")).unwrap();
    assert!(
        scene.semantic.is_some(),
        "the semantic PLY and .house are found"
    );
    let stage = Renderer::new(&scene.mesh);
    let cfg = EnvConfig::default();
    let world = World::build(scene, &cfg).unwrap();
    let mut rng = Rng::new(3);
    let pose = Pose::from_yaw(world.grid.sample_navigable(&mut rng), 0.7);
    let cam = CameraSpec::square(32);
    let seen = world.render(&pose, &cam, Outputs::ALL);
    let alone = stage.render(&pose, &cam, Outputs::ALL);
    assert_eq!(seen.rgb, alone.rgb);
    assert_eq!(seen.depth_m, alone.depth_m);
    for (depth, class) in seen.depth_m.iter().zip(&seen.class) {
        if *depth > 0.0 && *depth < 10.0 {
            assert_eq!(*class, Class::PLANT.0);
        }
    }
    assert!(alone.class.iter().any(|&c| c != Class::PLANT.0));
    let _ = std::fs::remove_dir_all(&dir);
}
