//! The pinhole camera in Habitat's convention.
//!
//! The camera sits `CAMERA_HEIGHT_M` above the agent's floor position and turns with the agent:
//! it looks along its local -z, y up, x right. Pixels are square, so the vertical field of view
//! follows from the horizontal one and the aspect ratio. Rays go through pixel centres; row 0 is
//! the top of the image.
//!
//! Ray directions are not normalised: in the camera frame they are `(x, y, -1)`, so the hit
//! parameter along them is the depth along the optical axis (z-depth), which is what Habitat's
//! depth sensor reports.

use crate::RenderError;
use glam::{Mat3, Vec3};
use sasra_scene::Pose;

/// Size, field of view and depth range of one camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Horizontal field of view in degrees (VLN-CE: 90).
    pub hfov_deg: f32,
    /// Depth below this reads as this (Habitat's `MIN_DEPTH`, VLN-CE: 0).
    pub min_depth_m: f32,
    /// Depth beyond this reads as this (Habitat's `MAX_DEPTH`, VLN-CE: 10).
    pub max_depth_m: f32,
}

impl Default for CameraSpec {
    /// VLN-CE's depth sensor: 256 x 256, HFOV 90 deg, depth clipped to [0, 10] m.
    fn default() -> CameraSpec {
        CameraSpec {
            width: 256,
            height: 256,
            hfov_deg: 90.0,
            min_depth_m: 0.0,
            max_depth_m: 10.0,
        }
    }
}

impl CameraSpec {
    /// A square camera of `size_px` with the other values at VLN-CE's defaults.
    pub fn square(size_px: u32) -> CameraSpec {
        CameraSpec {
            width: size_px,
            height: size_px,
            ..CameraSpec::default()
        }
    }

    /// Refuses a camera that cannot be rendered: an empty image, a field of view outside
    /// (0, 180) degrees, or a depth range that is not `0 <= min < max` and finite.
    ///
    /// ```
    /// use sasra_render::CameraSpec;
    /// assert!(CameraSpec::default().check().is_ok());
    /// let wide = CameraSpec { hfov_deg: 180.0, ..CameraSpec::default() };
    /// assert!(wide.check().unwrap_err().to_string().contains("hfov_deg"));
    /// ```
    pub fn check(&self) -> Result<(), RenderError> {
        let bad = |field: &'static str, value: f64, expected: &'static str| {
            Err(RenderError::Camera {
                field,
                value,
                expected,
            })
        };
        if self.width == 0 || self.height == 0 {
            let value = self.width.min(self.height) as f64;
            return bad("width/height", value, "at least 1 pixel");
        }
        if !(self.hfov_deg > 0.0 && self.hfov_deg < 180.0) {
            return bad(
                "hfov_deg",
                self.hfov_deg as f64,
                "between 0 and 180 degrees",
            );
        }
        if !(self.min_depth_m >= 0.0 && self.min_depth_m.is_finite()) {
            return bad("min_depth_m", self.min_depth_m as f64, "finite and >= 0");
        }
        if !(self.max_depth_m > self.min_depth_m && self.max_depth_m.is_finite()) {
            return bad(
                "max_depth_m",
                self.max_depth_m as f64,
                "finite and > min_depth_m",
            );
        }
        Ok(())
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// `tan(hfov / 2)`: the half-width of the image plane at depth 1.
    pub fn tan_half_hfov(&self) -> f32 {
        (self.hfov_deg.to_radians() * 0.5).tan()
    }

    /// `tan(vfov / 2)`: the half-height of the image plane at depth 1 (square pixels).
    pub fn tan_half_vfov(&self) -> f32 {
        self.tan_half_hfov() * self.height as f32 / self.width as f32
    }

    /// The focal length in pixels, the same on both axes: `width / (2 tan(hfov / 2))`.
    pub fn focal_px(&self) -> f32 {
        self.width as f32 / (2.0 * self.tan_half_hfov())
    }

    /// The image-plane point at depth 1 for continuous pixel coordinates (`col`, `row` in
    /// pixels from the top-left corner; pixel centres are at `+ 0.5`).
    pub fn ndc(&self, col: f32, row: f32) -> (f32, f32) {
        let x = (col / self.width as f32 * 2.0 - 1.0) * self.tan_half_hfov();
        let y = (1.0 - row / self.height as f32 * 2.0) * self.tan_half_vfov();
        (x, y)
    }

    /// The direction through the centre of pixel (`col`, `row`) in the camera frame:
    /// `(x, y, -1)`, so a point at depth `z` along it is `z * ray_in_camera(..)`.
    ///
    /// ```
    /// use sasra_render::CameraSpec;
    /// let spec = CameraSpec { width: 2, height: 2, ..CameraSpec::default() };
    /// let d = spec.ray_in_camera(1, 0); // top right
    /// let half = spec.tan_half_hfov() / 2.0;
    /// assert_eq!((d.x, d.y, d.z), (half, half, -1.0));
    /// ```
    pub fn ray_in_camera(&self, col: u32, row: u32) -> Vec3 {
        let (x, y) = self.ndc(col as f32 + 0.5, row as f32 + 0.5);
        Vec3::new(x, y, -1.0)
    }

    /// The camera-frame point seen at pixel (`col`, `row`) with z-depth `depth_m` (the inverse
    /// of the depth sensor, for back-projecting depth into a map).
    pub fn point_in_camera(&self, col: u32, row: u32, depth_m: f32) -> Vec3 {
        self.ray_in_camera(col, row) * depth_m
    }
}

/// A camera placed in the world: its spec, its centre and its axes.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub spec: CameraSpec,
    /// The camera centre in the world: `pose.camera_position()`.
    pub origin: Vec3,
    /// Columns are the camera's x (right), y (up) and z (backwards) axes in the world.
    pub world_from_camera: Mat3,
    /// `tan(hfov / 2)` and `tan(vfov / 2)`, kept rather than recomputed per pixel.
    tan_half: (f32, f32),
}

impl Camera {
    /// The camera of an agent standing at `pose`.
    pub fn new(pose: &Pose, spec: &CameraSpec) -> Camera {
        Camera {
            spec: *spec,
            origin: pose.camera_position(),
            world_from_camera: Mat3::from_quat(pose.rotation),
            tan_half: (spec.tan_half_hfov(), spec.tan_half_vfov()),
        }
    }

    /// [`CameraSpec::ndc`] with the tangents computed once (the same bits).
    pub fn ndc(&self, col: f32, row: f32) -> (f32, f32) {
        let x = (col / self.spec.width as f32 * 2.0 - 1.0) * self.tan_half.0;
        let y = (1.0 - row / self.spec.height as f32 * 2.0) * self.tan_half.1;
        (x, y)
    }

    /// The image-plane x of column `col`'s centre: the x of [`Camera::ray`] before rotation.
    pub(crate) fn ndc_x(&self, col: u32) -> f32 {
        self.ndc(col as f32 + 0.5, 0.0).0
    }

    /// The image-plane y of row `row`'s centre.
    pub(crate) fn ndc_y(&self, row: u32) -> f32 {
        self.ndc(0.0, row as f32 + 0.5).1
    }

    /// The world direction for a camera-frame one, summed in a fixed order so that every path
    /// that builds a pixel's ray gets the same bits.
    pub fn to_world(&self, d_in_camera: Vec3) -> Vec3 {
        let m = &self.world_from_camera;
        (m.x_axis * d_in_camera.x + m.y_axis * d_in_camera.y) + m.z_axis * d_in_camera.z
    }

    /// The world direction through the centre of pixel (`col`, `row`); its component along the
    /// optical axis is 1, so the hit parameter along it is the z-depth.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_render::{Camera, CameraSpec};
    /// use sasra_scene::Pose;
    /// let cam = Camera::new(&Pose::from_yaw(Vec3::ZERO, 0.0), &CameraSpec::square(2));
    /// assert_eq!(cam.ray(0, 1).z, -1.0);
    /// ```
    /// The angle one pixel spans at the image centre (radians, small-angle): a ray cone's
    /// spread, for texture level of detail.
    pub fn pixel_spread(&self) -> f32 {
        2.0 * self.tan_half.0 / self.spec.width as f32
    }

    pub fn ray(&self, col: u32, row: u32) -> Vec3 {
        let (x, y) = self.ndc(col as f32 + 0.5, row as f32 + 0.5);
        self.to_world(Vec3::new(x, y, -1.0))
    }

    /// The unit optical axis (the camera's -z) in the world.
    pub fn forward(&self) -> Vec3 {
        -self.world_from_camera.z_axis
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_by_two_rays_pass_through_pixel_centres() {
        let spec = CameraSpec::square(2);
        let h = (45.0f32).to_radians().tan() / 2.0;
        let expect = [(-h, h), (h, h), (-h, -h), (h, -h)];
        for (i, (x, y)) in expect.into_iter().enumerate() {
            let d = spec.ray_in_camera(i as u32 % 2, i as u32 / 2);
            assert!(
                (d.x - x).abs() < 1e-7 && (d.y - y).abs() < 1e-7,
                "pixel {i}: {d}"
            );
            assert_eq!(d.z, -1.0);
        }
    }

    #[test]
    fn vfov_follows_from_square_pixels() {
        let spec = CameraSpec {
            width: 200,
            height: 100,
            ..CameraSpec::default()
        };
        let top = spec.ndc(0.0, 0.0);
        assert!(
            (top.0 + 1.0).abs() < 1e-6 && (top.1 - 0.5).abs() < 1e-6,
            "{top:?}"
        );
        assert!((spec.focal_px() - 100.0).abs() < 1e-4);
    }

    #[test]
    fn the_placed_camera_builds_the_spec_rays() {
        let spec = CameraSpec::square(7);
        let cam = Camera::new(&Pose::from_yaw(Vec3::ZERO, 0.0), &spec);
        for (col, row) in [(0, 0), (3, 3), (6, 2)] {
            assert_eq!(cam.ray(col, row), spec.ray_in_camera(col, row));
        }
    }

    #[test]
    fn turning_left_looks_along_negative_x() {
        let pose = Pose::from_yaw(Vec3::ZERO, std::f32::consts::FRAC_PI_2);
        let cam = Camera::new(&pose, &CameraSpec::default());
        assert!((cam.forward() - Vec3::NEG_X).length() < 1e-6);
        assert_eq!(cam.origin, Vec3::new(0.0, 1.25, 0.0));
    }
}
