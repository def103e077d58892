//! CPU ray casting over a BVH: RGB, depth and semantic sensors in Habitat's conventions.
//!
//! - [`Bvh`]: binned-SAH hierarchy over a mesh's triangles with single-ray closest-hit and
//!   any-hit queries, watertight on shared edges and exact for axis-aligned rays.
//! - [`Renderer`]: the pinhole cameras of VLN-CE ([`CameraSpec`]: rays through pixel centres,
//!   HFOV 90 deg, square pixels, z-depth clipped to [0, 10] m, misses read 0), rendering shaded
//!   RGB, depth and per-pixel class and instance ([`Frame`]) tile by tile on every core; the
//!   same pose gives the same bytes whatever the thread count.
//! - PNG writers for each image, written atomically.
//! - [`bench()`] and [`testscene`]: the throughput measurement and the synthetic house it runs on.
//!
//! Only `sasra-scene` is below this crate; nothing here knows about navigation or models.

mod bench;
mod bvh;
mod camera;
mod error;
mod frame;
mod plucker;
mod png_out;
mod renderer;
mod shade;
pub mod testscene;
mod tile;

pub use bench::{bench, BenchReport};
pub use bvh::{Bvh, Hit};
pub use camera::{Camera, CameraSpec};
pub use error::RenderError;
pub use frame::{Frame, Outputs};
pub use png_out::{
    write_class_color_png, write_class_png, write_depth_png_mm, write_instance_png, write_rgb_png,
};
pub use renderer::{RayHit, Renderer};
