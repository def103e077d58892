use crate::EnvConfig;
use sasra_nav::{GeodesicCache, NavError, NavGrid};
use sasra_render::Renderer;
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
    pub grid: Arc<NavGrid>,
    pub geodesic: GeodesicCache,
}

impl World {
    /// Builds the renderer and the navigable space: from the generator's solids for a
    /// procedural house, from the triangles for an imported mesh.
    pub fn build(scene: Scene, cfg: &EnvConfig) -> Result<World, NavError> {
        let grid = Arc::new(NavGrid::from_scene(&scene, &cfg.nav)?);
        let renderer = Renderer::with_textures(&scene.mesh, scene.textures.clone());
        Ok(World {
            scene,
            renderer,
            geodesic: GeodesicCache::new(Arc::clone(&grid), FIELDS_PER_SCENE),
            grid,
        })
    }
}
