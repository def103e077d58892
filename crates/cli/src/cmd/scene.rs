use crate::args::SceneCommand;
use anyhow::{Context, Result};
use sasra_scene::gen::{generate, GenConfig};
use std::path::Path;

pub fn run(cmd: SceneCommand) -> Result<()> {
    match cmd {
        SceneCommand::Gen { seed, out } => gen(seed, &out),
        SceneCommand::Export {
            scene,
            out,
            up,
            layout: None,
        } => export(&scene, &out, up),
        SceneCommand::Export {
            scene,
            out,
            up,
            layout: Some(crate::args::LayoutArg::Mp3d),
        } => export_mp3d(&scene, &out, up),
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

/// The scene as a Matterport3D scan directory in Habitat's layout.
fn export_mp3d(scene: &Path, dir: &Path, up: crate::args::UpArg) -> Result<()> {
    let scene = super::load_scene(scene, up)?;
    let scan = dir.file_name().and_then(|n| n.to_str()).with_context(|| {
        format!(
            "{}: --out names the scan directory, such as mp3d/scan0",
            dir.display()
        )
    })?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let z_up = scene.mesh.to_up(sasra_scene::UpAxis::Z);
    let glb = dir.join(format!("{scan}.glb"));
    let ply = dir.join(format!("{scan}_semantic.ply"));
    sasra_scene::io::export(&z_up, &glb)
        .with_context(|| format!("cannot export to {}", glb.display()))?;
    sasra_scene::io::mp3d::write_semantic(&z_up, &ply)
        .with_context(|| format!("cannot export to {}", ply.display()))?;
    for f in [glb, ply, dir.join(format!("{scan}.house"))] {
        say!("wrote {}", f.display());
    }
    Ok(())
}
