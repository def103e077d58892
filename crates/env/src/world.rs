use crate::EnvConfig;
use sasra_nav::{GeodesicCache, NavError, NavGrid};
use sasra_render::{CameraSpec, Frame, Outputs, Renderer};
use sasra_scene::Pose;
use sasra_scene::Scene;
use std::sync::Arc;

/// Distance fields kept per scene; a field of a 20 m house at 5 cm is about 0.6 MB.
const FIELDS_PER_SCENE: usize = 256;

/// One scene made ready for episodes: its renderer, its navigable space and a cache of
/// distance fields per goal. Build once per scene and share between environments (`Arc`).
#[derive(Debug)]
pub struct World {
    pub scene: Scene,
    pub renderer: Renderer,
    /// The semantic sensor's own renderer, when the scene has a semantic mesh of its own
    /// ([`Scene::semantic`]); `renderer` gives classes otherwise.
    pub semantic_renderer: Option<Renderer>,
    pub grid: Arc<NavGrid>,
    pub geodesic: GeodesicCache,
}

impl World {
    /// What the cameras see at `pose` through `camera`: colour and depth from the scene's
    /// mesh, classes and instances from its semantic mesh when it has one.
    pub fn render(&self, pose: &Pose, camera: &CameraSpec, outputs: Outputs) -> Frame {
        let Some(sem) = self.semantic_renderer.as_ref().filter(|_| outputs.semantic) else {
            return self.renderer.render(pose, camera, outputs);
        };
        let main = Outputs {
            semantic: false,
            ..outputs
        };
        let mut frame = self.renderer.render(pose, camera, main);
        let labels = sem.render(pose, camera, Outputs::SEMANTIC);
        frame.class = labels.class;
        frame.instance = labels.instance;
        frame
    }

    /// Builds the renderer and the navigable space: from the generator's solids for a
    /// procedural house, from the triangles for an imported mesh.
    pub fn build(scene: Scene, cfg: &EnvConfig) -> Result<World, NavError> {
        let grid = Arc::new(NavGrid::from_scene(&scene, &cfg.nav)?);
        let renderer = Renderer::with_textures(&scene.mesh, scene.textures.clone());
        let semantic_renderer = scene.semantic.as_ref().map(Renderer::new);
        Ok(World {
            scene,
            renderer,
            semantic_renderer,
            geodesic: GeodesicCache::new(Arc::clone(&grid), FIELDS_PER_SCENE),
            grid,
        })
    }
}
