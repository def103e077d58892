use crate::args::MapArgs;
use crate::picture::TopDown;
use anyhow::{bail, Context, Result};
use sasra_env::{EnvConfig, World};
use sasra_render::write_rgb_png;

pub fn run(a: &MapArgs) -> Result<()> {
    if a.scale == 0 || a.scale > 400 {
        bail!("--scale {}: expected 1 to 400 pixels per metre", a.scale);
    }
    let scene = super::load_scene(&a.scene, a.up)?;
    let source = scene.source.clone();
    let world = World::build(scene, &EnvConfig::default())
        .with_context(|| format!("cannot build the navigable space of {}", source.display()))?;
    let map = TopDown::new(&world.renderer, &world.grid, a.scale);
    let img = &map.image;
    write_rgb_png(&a.out, img.width, img.height, &img.rgb)?;
    say!(
        "wrote {} ({} x {} px, {:.1} m2 navigable)",
        a.out.display(),
        img.width,
        img.height,
        world.grid.navigable_area_m2()
    );
    Ok(())
}
