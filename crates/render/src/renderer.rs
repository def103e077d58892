//! The renderer: a BVH and what each face shows, rendering frames tile by tile over rayon.

use crate::bvh::Bvh;
use crate::camera::{Camera, CameraSpec};
use crate::frame::{Frame, Outputs};
use crate::shade::Face;
use crate::tile::{self, TileRect, LANES, MISS, TILE};
use glam::Vec3;
use rayon::prelude::*;
use sasra_scene::{Class, Mesh, Pose, TextureSet};
use std::sync::Arc;

/// A single ray's hit, with what the face carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Hit parameter in units of the direction's length (metres for a unit direction).
    pub t: f32,
    /// `origin + t * dir`.
    pub point: Vec3,
    /// Mesh index of the triangle hit.
    pub triangle: u32,
    pub class: Class,
    pub instance: u32,
}

/// Renders a mesh's RGB, depth and semantic images in Habitat's camera conventions.
/// Build once per scene and share (`&Renderer` is all rendering needs).
///
/// ```
/// use glam::Vec3;
/// use sasra_render::{CameraSpec, Outputs, Renderer};
/// use sasra_scene::{Aabb, BoxFaces, Class, Mesh, Pose};
/// let mut mesh = Mesh::new();
/// let wall = Aabb::from_corners(Vec3::new(-50.0, -50.0, -4.0), Vec3::new(50.0, 50.0, -3.0));
/// mesh.push_box(&wall, BoxFaces::ALL, Class::WALL, 1, [200; 3]);
/// let renderer = Renderer::new(&mesh);
/// let pose = Pose::from_yaw(Vec3::ZERO, 0.0); // the camera is at y = 1.25
/// let frame = renderer.render(&pose, &CameraSpec::square(16), Outputs::ALL);
/// assert!(frame.depth_m.iter().all(|&d| d == 3.0));
/// assert!(frame.class.iter().all(|&c| c == Class::WALL.0));
/// ```
pub struct Renderer {
    bvh: Bvh,
    /// Per mesh triangle, in mesh order.
    faces: Vec<Face>,
    /// Base colour textures and, per triangle, the one it samples.
    textures: Option<Textured>,
}

/// A textured mesh's sampling data: the set, and per textured triangle its corners and
/// `0.5 log2(texel area / world area)`, the base of its mip level (ray cones: Akenine-Moller et
/// al., "Texture Level of Detail Strategies for Real-Time Ray Tracing", 2019).
struct Textured {
    set: Arc<TextureSet>,
    corners: Vec<[Vec3; 3]>,
    lod_base: Vec<f32>,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer").field("bvh", &self.bvh).finish()
    }
}

/// The part of a frame's buffers that one band of `TILE` rows writes.
struct Band<'a> {
    row0: u32,
    rows: u32,
    min_depth_m: f32,
    max_depth_m: f32,
    rgb: &'a mut [[u8; 3]],
    depth_m: &'a mut [f32],
    class: &'a mut [u8],
    instance: &'a mut [u32],
}

impl Renderer {
    /// Builds the BVH over `mesh` and keeps each face's colour, class and instance (meshes of
    /// up to 2^31 - 1 triangles, far beyond what fits in memory).
    pub fn new(mesh: &Mesh) -> Renderer {
        Renderer {
            bvh: Bvh::new(mesh),
            faces: mesh.triangles.iter().map(Face::new).collect(),
            textures: None,
        }
    }

    /// [`Renderer::new`] with the base colour textures `textures` gives per triangle (in mesh
    /// order). A textured face shows its texture unlit (Habitat renders Matterport's scans
    /// without lighting), at the mip level its pixel's footprint asks for; the others are
    /// shaded as before.
    pub fn with_textures(mesh: &Mesh, textures: Option<Arc<TextureSet>>) -> Renderer {
        let mut r = Renderer::new(mesh);
        r.textures = textures.map(|set| {
            let corners = mesh.triangles.iter().map(|t| t.v).collect();
            let lod_base = mesh
                .triangles
                .iter()
                .enumerate()
                .map(|(i, t)| lod_base(t.v, set.face(i)))
                .collect();
            Textured {
                set,
                corners,
                lod_base,
            }
        });
        r
    }

    /// The BVH, for queries of its own.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The closest hit along `dir` within `0 < t <= t_max` (units of `dir`'s length).
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_render::Renderer;
    /// use sasra_scene::{Aabb, BoxFaces, Class, Mesh};
    /// let mut mesh = Mesh::new();
    /// let floor = Aabb::from_corners(Vec3::new(-5.0, -0.1, -5.0), Vec3::new(5.0, 0.0, 5.0));
    /// mesh.push_box(&floor, BoxFaces::ALL, Class::FLOOR, 2, [0; 3]);
    /// let r = Renderer::new(&mesh);
    /// let hit = r.cast(Vec3::new(1.0, 2.0, 1.0), Vec3::NEG_Y, 3.0).unwrap();
    /// assert_eq!((hit.t, hit.class, hit.instance), (2.0, Class::FLOOR, 2));
    /// assert!(r.cast(Vec3::new(1.0, 2.0, 1.0), Vec3::NEG_Y, 1.0).is_none());
    /// ```
    pub fn cast(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<RayHit> {
        let hit = self.bvh.intersect(origin, dir, t_max)?;
        let face = &self.faces[hit.triangle as usize];
        Some(RayHit {
            t: hit.t,
            point: origin + dir * hit.t,
            triangle: hit.triangle,
            class: Class(face.class),
            instance: face.instance,
        })
    }

    /// Renders the camera of an agent at `pose`, filling the buffers `outputs` asks for.
    /// Tiles run in parallel; the result does not depend on the number of threads. A camera
    /// that fails [`CameraSpec::check`] gives an unspecified image, not a panic.
    pub fn render(&self, pose: &Pose, spec: &CameraSpec, outputs: Outputs) -> Frame {
        let cam = Camera::new(pose, spec);
        let mut frame = Frame::blank(spec, outputs);
        if outputs.is_empty() || spec.pixel_count() == 0 {
            return frame;
        }
        bands(&mut frame)
            .into_par_iter()
            .for_each(|band| self.render_band(&cam, band));
        frame
    }

    /// Renders one frame per pose, in parallel over frames (and tiles within them).
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_render::{CameraSpec, Outputs, Renderer};
    /// use sasra_scene::{Mesh, Pose};
    /// let r = Renderer::new(&Mesh::new());
    /// let poses = [Pose::from_yaw(Vec3::ZERO, 0.0), Pose::from_yaw(Vec3::ZERO, 1.0)];
    /// let frames = r.render_batch(&poses, &CameraSpec::square(8), Outputs::DEPTH);
    /// assert_eq!(frames.len(), 2);
    /// assert!(frames[1].depth_m.iter().all(|&d| d == 0.0)); // nothing to hit
    /// ```
    pub fn render_batch(&self, poses: &[Pose], spec: &CameraSpec, outputs: Outputs) -> Vec<Frame> {
        poses
            .par_iter()
            .map(|pose| self.render(pose, spec, outputs))
            .collect()
    }

    /// The same frame as [`Renderer::render`], one [`Bvh::intersect`] per pixel on one
    /// thread: the reference the tile path is tested against, and much slower.
    pub fn render_reference(&self, pose: &Pose, spec: &CameraSpec, outputs: Outputs) -> Frame {
        let cam = Camera::new(pose, spec);
        let mut frame = Frame::blank(spec, outputs);
        if outputs.is_empty() {
            return frame;
        }
        let mut band = whole(&mut frame);
        for row in 0..spec.height {
            for col in 0..spec.width {
                let d = cam.ray(col, row);
                let hit = self.bvh.intersect(cam.origin, d, f32::INFINITY);
                let hit = hit.map_or((f32::INFINITY, MISS), |h| (h.t, h.triangle));
                let at = row as usize * spec.width as usize + col as usize;
                self.write_pixel(&cam, &mut band, at, d, hit);
            }
        }
        frame
    }

    fn render_band(&self, cam: &Camera, mut band: Band<'_>) {
        let width = cam.spec.width;
        for col0 in (0..width).step_by(TILE) {
            let rect = TileRect {
                col0,
                row0: band.row0,
                cols: (width - col0).min(TILE as u32),
                rows: band.rows,
            };
            let packet = tile::trace(&self.bvh, cam, &rect);
            for lane in (0..LANES).filter(|&lane| rect.holds(lane)) {
                let (col, row) = rect.pixel(lane);
                let at = (row - band.row0) as usize * width as usize + col as usize;
                self.write_pixel(cam, &mut band, at, packet.dir(lane), packet.hit(lane));
            }
        }
    }

    /// Writes pixel `at` of `band` from the hit `(t, mesh index)` along `dir` ([`MISS`] for
    /// none); both render paths end here, so they shade identically.
    fn write_pixel(
        &self,
        cam: &Camera,
        band: &mut Band<'_>,
        at: usize,
        dir: Vec3,
        (t, id): (f32, u32),
    ) {
        let face = self.faces.get(id as usize);
        if let Some(px) = band.depth_m.get_mut(at) {
            let depth = face.map_or(0.0, |_| t);
            // max-then-min rather than `clamp`, which panics on a reversed range.
            *px = depth.max(band.min_depth_m).min(band.max_depth_m);
        }
        if let Some(px) = band.rgb.get_mut(at) {
            *px = match (face, &self.textures) {
                (None, _) => [0; 3],
                (Some(f), None) => f.shade(dir, t),
                (Some(f), Some(tex)) => {
                    Self::texel(tex, cam, dir, t, id).unwrap_or_else(|| f.shade(dir, t))
                }
            };
        }
        if let Some(px) = band.class.get_mut(at) {
            *px = face.map_or(0, |f| f.class);
        }
        if let Some(px) = band.instance.get_mut(at) {
            *px = face.map_or(0, |f| f.instance);
        }
    }
}

impl Renderer {
    /// The texture colour of triangle `id` where the ray `origin + t dir` meets it, if it is
    /// textured: the hit's barycentric coordinates give its (u, v); the footprint of one pixel
    /// there (the ray cone's width over the cosine of incidence) picks the mip level.
    #[inline(never)]
    fn texel(tex: &Textured, cam: &Camera, dir: Vec3, t: f32, id: u32) -> Option<[u8; 3]> {
        let i = id as usize;
        let (texture, face) = tex.set.face(i)?;
        let [a, b, c] = *tex.corners.get(i)?;
        let p = cam.origin + dir * t;
        let n = (b - a).cross(c - a);
        let area2 = n.length_squared();
        if area2 <= 0.0 {
            return None;
        }
        let wb = (p - a).cross(c - a).dot(n) / area2;
        let wc = (b - a).cross(p - a).dot(n) / area2;
        let wa = 1.0 - wb - wc;
        let uv = face.uv[0] * wa + face.uv[1] * wb + face.uv[2] * wc;
        let dist = dir.length() * t;
        let cos = (n.dot(dir).abs() / (area2.sqrt() * dir.length())).max(1e-3);
        let spread = cam.pixel_spread();
        let lambda = tex.lod_base[i] + (dist * spread / cos).log2();
        let level = if lambda.is_finite() {
            lambda.max(0.0).round() as usize
        } else {
            0
        };
        Some(texture.sample(uv, level))
    }
}

/// `0.5 log2(texel area / world area)` of a textured triangle (0 for others).
fn lod_base(
    v: [Vec3; 3],
    face: Option<(&sasra_scene::Texture, &sasra_scene::TexturedFace)>,
) -> f32 {
    let Some((texture, f)) = face else {
        return 0.0;
    };
    let world = (v[1] - v[0]).cross(v[2] - v[0]).length();
    let (du, dv) = (f.uv[1] - f.uv[0], f.uv[2] - f.uv[0]);
    let texels = (du.x * dv.y - du.y * dv.x).abs() * (texture.width() * texture.height()) as f32;
    if world > 0.0 && texels > 0.0 {
        0.5 * (texels / world).log2()
    } else {
        0.0
    }
}

/// Splits the frame's buffers into bands of `TILE` rows (empty slices for buffers not asked
/// for), which the tiles of one band fill.
fn bands(frame: &mut Frame) -> Vec<Band<'_>> {
    let (width, height) = (frame.width as usize, frame.height as usize);
    let count = height.div_ceil(TILE);
    let band_px = width * TILE;
    let mut rgb = split(&mut frame.rgb, band_px, count).into_iter();
    let mut depth = split(&mut frame.depth_m, band_px, count).into_iter();
    let mut class = split(&mut frame.class, band_px, count).into_iter();
    let mut instance = split(&mut frame.instance, band_px, count).into_iter();
    (0..count)
        .map(|b| Band {
            row0: (b * TILE) as u32,
            rows: (height - b * TILE).min(TILE) as u32,
            min_depth_m: frame.min_depth_m,
            max_depth_m: frame.max_depth_m,
            rgb: rgb.next().unwrap_or_default(),
            depth_m: depth.next().unwrap_or_default(),
            class: class.next().unwrap_or_default(),
            instance: instance.next().unwrap_or_default(),
        })
        .collect()
}

/// The whole frame as one band.
fn whole(frame: &mut Frame) -> Band<'_> {
    Band {
        row0: 0,
        rows: frame.height,
        min_depth_m: frame.min_depth_m,
        max_depth_m: frame.max_depth_m,
        rgb: &mut frame.rgb,
        depth_m: &mut frame.depth_m,
        class: &mut frame.class,
        instance: &mut frame.instance,
    }
}

fn split<T>(buf: &mut [T], chunk: usize, count: usize) -> Vec<&mut [T]> {
    if buf.is_empty() {
        (0..count).map(|_| Default::default()).collect()
    } else {
        buf.chunks_mut(chunk).collect()
    }
}
