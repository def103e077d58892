//! What a render returns: the sensor images of one frame.

use crate::camera::CameraSpec;

/// Which images to fill. The agent's RGB (224) and depth (256) cameras differ in size, so each
/// is rendered on its own with only what it needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Shaded colour.
    pub rgb: bool,
    /// Z-depth in metres.
    pub depth: bool,
    /// Class and instance id per pixel.
    pub semantic: bool,
}

impl Outputs {
    pub const ALL: Outputs = Outputs {
        rgb: true,
        depth: true,
        semantic: true,
    };
    pub const RGB: Outputs = Outputs {
        rgb: true,
        depth: false,
        semantic: false,
    };
    pub const DEPTH: Outputs = Outputs {
        rgb: false,
        depth: true,
        semantic: false,
    };
    pub const SEMANTIC: Outputs = Outputs {
        rgb: false,
        depth: false,
        semantic: true,
    };
    pub const DEPTH_SEMANTIC: Outputs = Outputs {
        rgb: false,
        depth: true,
        semantic: true,
    };

    /// True when nothing is asked for.
    pub fn is_empty(&self) -> bool {
        !(self.rgb || self.depth || self.semantic)
    }
}

/// One frame of the sensors. Images are row-major, row 0 at the top; a buffer that was not
/// asked for is empty.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// sRGB colour per pixel.
    pub rgb: Vec<[u8; 3]>,
    /// Z-depth (distance along the optical axis) in metres, clipped to
    /// `[min_depth_m, max_depth_m]`. A pixel that hits nothing reads 0 before clipping, as
    /// Habitat's holes do, so `min_depth_m` (0 by default) after it.
    pub depth_m: Vec<f32>,
    /// mpcat40 class id per pixel, 0 (void) where nothing is hit.
    pub class: Vec<u8>,
    /// Instance id per pixel, 0 where nothing is hit.
    pub instance: Vec<u32>,
    /// The depth range the frame was clipped to.
    pub min_depth_m: f32,
    pub max_depth_m: f32,
}

impl Frame {
    /// A frame of `spec`'s size with zeroed buffers for `outputs`.
    pub fn blank(spec: &CameraSpec, outputs: Outputs) -> Frame {
        let n = spec.pixel_count();
        let sized = |on: bool| if on { n } else { 0 };
        Frame {
            width: spec.width,
            height: spec.height,
            rgb: vec![[0; 3]; sized(outputs.rgb)],
            depth_m: vec![0.0; sized(outputs.depth)],
            class: vec![0; sized(outputs.semantic)],
            instance: vec![0; sized(outputs.semantic)],
            min_depth_m: spec.min_depth_m,
            max_depth_m: spec.max_depth_m,
        }
    }

    /// Depth normalised to [0, 1] as VLN-CE's agents read it:
    /// `(depth - min_depth) / (max_depth - min_depth)`.
    ///
    /// ```
    /// use sasra_render::{CameraSpec, Frame, Outputs};
    /// let mut f = Frame::blank(&CameraSpec::square(1), Outputs::DEPTH);
    /// f.depth_m[0] = 2.5;
    /// assert_eq!(f.depth_normalized(), vec![0.25]);
    /// ```
    pub fn depth_normalized(&self) -> Vec<f32> {
        let range = (self.max_depth_m - self.min_depth_m).max(f32::MIN_POSITIVE);
        self.depth_m
            .iter()
            .map(|d| ((d - self.min_depth_m) / range).clamp(0.0, 1.0))
            .collect()
    }

    /// The index of pixel (`col`, `row`) in the buffers.
    pub fn index(&self, col: u32, row: u32) -> usize {
        row as usize * self.width as usize + col as usize
    }
}
