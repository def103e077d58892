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
