use sasra_nav::{ExpertConfig, MotionConfig, NavConfig};
use sasra_render::CameraSpec;
use serde::{Deserialize, Serialize};

/// Which sensors an agent reads; blind agents skip rendering altogether.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSet {
    /// The RGB camera.
    pub rgb: bool,
    /// The depth camera.
    pub depth: bool,
    /// The semantic camera (class and instance per pixel, same size as depth).
    pub semantic: bool,
}

impl Default for SensorSet {
    fn default() -> SensorSet {
        SensorSet::ALL
    }
}

impl SensorSet {
    pub const ALL: SensorSet = SensorSet {
        rgb: true,
        depth: true,
        semantic: true,
    };
    pub const NONE: SensorSet = SensorSet {
        rgb: false,
        depth: false,
        semantic: false,
    };
}

/// The task contract of VLN-CE's R2R configuration (SPEC section 2); the defaults are VLN-CE's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// Side of the square RGB image in pixels (VLN-CE: 224).
    pub rgb_size_px: u32,
    /// Side of the square depth and semantic images in pixels (VLN-CE: 256).
    pub depth_size_px: u32,
    /// Horizontal field of view of every camera in degrees (VLN-CE: 90).
    pub hfov_deg: f32,
    /// Depth beyond this is clipped to it, and the normalised depth divides by it (VLN-CE: 10).
    pub max_depth_m: f32,
    /// Actions after which the episode ends without STOP (VLN-CE: 500).
    pub max_steps: usize,
    /// STOP within this geodesic distance of the goal is a success (VLN-CE: 3.0, strict).
    pub success_distance_m: f32,
    /// Which sensors are rendered.
    pub sensors: SensorSet,
    /// Forward step and turn angle; the expert plans with these too (its own `motion` is
    /// replaced by this one).
    pub motion: MotionConfig,
    /// How the navigable space is built.
    pub nav: NavConfig,
    /// The expert's goal radius and costs.
    pub expert: ExpertConfig,
}

impl Default for EnvConfig {
    fn default() -> EnvConfig {
        EnvConfig {
            rgb_size_px: 224,
            depth_size_px: 256,
            hfov_deg: 90.0,
            max_depth_m: 10.0,
            max_steps: 500,
            success_distance_m: 3.0,
            sensors: SensorSet::ALL,
            motion: MotionConfig::default(),
            nav: NavConfig::default(),
            expert: ExpertConfig::default(),
        }
    }
}

impl EnvConfig {
    /// The RGB camera the environment renders with.
    pub fn rgb_camera(&self) -> CameraSpec {
        self.camera(self.rgb_size_px)
    }

    /// The depth and semantic camera the environment renders with.
    pub fn depth_camera(&self) -> CameraSpec {
        self.camera(self.depth_size_px)
    }

    fn camera(&self, size_px: u32) -> CameraSpec {
        CameraSpec {
            width: size_px,
            height: size_px,
            hfov_deg: self.hfov_deg,
            min_depth_m: 0.0,
            max_depth_m: self.max_depth_m,
        }
    }
}
