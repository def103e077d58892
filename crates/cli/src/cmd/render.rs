use crate::args::RenderArgs;
use anyhow::{bail, Context, Result};
use glam::Vec3;
use sasra_nav::{NavConfig, NavGrid};
use sasra_render::{
    write_class_color_png, write_class_png, write_depth_png_mm, write_instance_png, write_rgb_png,
    CameraSpec, Outputs, Renderer,
};
use sasra_scene::{geom::quat_from_xyzw, Pose, Scene};

pub fn run(a: &RenderArgs) -> Result<()> {
    let position = Vec3::from(super::parse_floats::<3>(&a.position, "position")?);
    let rotation = quat_from_xyzw(super::parse_floats::<4>(&a.rotation, "rotation")?)
        .with_context(|| format!("--rotation {:?}", a.rotation))?;
    if a.size == 0 || a.size > 8192 {
        bail!("--size {}: expected 1 to 8192 pixels", a.size);
    }
    let scene = super::load_scene(&a.scene, a.up)?;
    if !a.anywhere {
        check_navigable(&scene, position)?;
    }
    let pose = Pose { position, rotation };
    let spec = CameraSpec::square(a.size);
    let frame = Renderer::with_textures(&scene.mesh, scene.textures.clone()).render(
        &pose,
        &spec,
        Outputs::ALL,
    );
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let (w, h) = (frame.width, frame.height);
    let files = [
        "rgb.png",
        "depth.png",
        "semantic.png",
        "semantic_color.png",
        "instance.png",
    ];
    write_rgb_png(&a.out.join(files[0]), w, h, &frame.rgb)?;
    write_depth_png_mm(&a.out.join(files[1]), w, h, &frame.depth_m)?;
    write_class_png(&a.out.join(files[2]), w, h, &frame.class)?;
    write_class_color_png(&a.out.join(files[3]), w, h, &frame.class)?;
    write_instance_png(&a.out.join(files[4]), w, h, &frame.instance)?;
    for f in files {
        say!("wrote {}", a.out.join(f).display());
    }
    Ok(())
}

/// Refuses a position off the navigable space, naming the nearest point that is on it.
fn check_navigable(scene: &Scene, position: Vec3) -> Result<()> {
    let cfg = NavConfig::default();
    let grid = NavGrid::from_scene(scene, &cfg).with_context(|| {
        format!(
            "cannot build the navigable space of {}",
            scene.source.display()
        )
    })?;
    if grid.is_navigable(position) {
        return Ok(());
    }
    let hint = match grid.snap(position) {
        Some(p) => format!(
            "; the nearest navigable point is {:.3},{:.3},{:.3}",
            p.x, p.y, p.z
        ),
        None => String::new(),
    };
    bail!(
        "--position {:.3},{:.3},{:.3} is not on the navigable space of {}{hint} \
         (pass --anywhere to render from any point)",
        position.x,
        position.y,
        position.z,
        scene.source.display()
    )
}
