use crate::args::SceneCommand;
use anyhow::{Context, Result};
use sasra_scene::gen::{generate, GenConfig};
use std::path::Path;

pub fn run(cmd: SceneCommand) -> Result<()> {
    match cmd {
        SceneCommand::Gen { seed, out } => gen(seed, &out),
        SceneCommand::Export { scene, out, up } => export(&scene, &out, up),
    }
}

fn gen(seed: u64, out: &Path) -> Result<()> {
    let house = generate(seed, &GenConfig::default());
    let json = sasra_scene::save_house(&house, out)?;
    let glb = out.join("house.glb");
    let mesh = house.mesh();
    sasra_scene::io::export(&mesh, &glb)?;
    say!(
        "house {seed}: {} rooms, {} objects, {} triangles",
        house.rooms.len(),
        house.objects.len(),
        mesh.len()
    );
    say!("wrote {}", json.display());
    say!("wrote {}", glb.display());
    Ok(())
}

fn export(scene: &Path, out: &Path, up: crate::args::UpArg) -> Result<()> {
    let scene = super::load_scene(scene, up)?;
    sasra_scene::io::export(&scene.mesh, out)
        .with_context(|| format!("cannot export to {}", out.display()))?;
    say!("wrote {} ({} triangles)", out.display(), scene.mesh.len());
    Ok(())
}
