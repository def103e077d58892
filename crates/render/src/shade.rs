//! Flat shading for the RGB sensor: enough light and shade that walls, floors and objects read
//! apart, with no shadows and nothing random, so the same pose gives the same bytes.

use crate::plucker::dot;
use glam::Vec3;
use sasra_scene::Triangle;

/// Direction towards the key light (unit; up and a little to +x and +z), so floors are bright,
/// ceilings dim and walls facing different ways get different shades.
const KEY_LIGHT: Vec3 = Vec3::new(0.303_046, 0.808_122, 0.505_076);
/// Light reaching a face turned fully away from the key light.
const AMBIENT: f32 = 0.35;
/// Darkening with distance: brightness is divided by `1 + FALLOFF_PER_M * t`.
const FALLOFF_PER_M: f32 = 0.04;

/// What the sensors read from a hit triangle, kept in mesh order.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Face {
    /// Unit normal (zero for a degenerate triangle).
    pub normal: Vec3,
    /// Light on the side the normal points to and on the other side, before distance.
    light: [f32; 2],
    pub color: [u8; 3],
    pub class: u8,
    pub instance: u32,
}

impl Face {
    pub fn new(t: &Triangle) -> Face {
        let normal = t.normal().normalize_or_zero();
        Face {
            normal,
            light: [light_on(normal), light_on(-normal)],
            color: t.color,
            class: t.class.0,
            instance: t.instance,
        }
    }

    /// The colour seen along `dir` at hit parameter `t_m` (z-depth): the light on the side
    /// facing the viewer, dimmed with distance.
    pub fn shade(&self, dir: Vec3, t_m: f32) -> [u8; 3] {
        let side = usize::from(dot(self.normal, dir) > 0.0);
        let light = self.light[side] / (1.0 + FALLOFF_PER_M * t_m);
        // One float-to-integer conversion per pixel, not three: light in 1/256ths.
        let light_256 = (light * 256.0) as u32;
        self.color
            .map(|c| ((c as u32 * light_256 + 128) >> 8).min(255) as u8)
    }
}

/// Half-Lambert from the key light plus ambient, for a face whose outward normal is `n`.
fn light_on(n: Vec3) -> f32 {
    let lambert = 0.5 + 0.5 * dot(n, KEY_LIGHT);
    AMBIENT + (1.0 - AMBIENT) * lambert
}

#[cfg(test)]
mod tests {
    use super::*;
    use sasra_scene::Class;

    /// A face whose normal is `normal`: `u x (n x u) = n` for a unit `u` across `n`.
    fn face(normal: Vec3) -> Face {
        let u = normal.any_orthonormal_vector();
        let v = [Vec3::ZERO, u, normal.cross(u)];
        Face::new(&Triangle {
            v,
            class: Class::WALL,
            instance: 0,
            color: [200, 200, 200],
        })
    }

    #[test]
    fn key_light_is_unit() {
        assert!((KEY_LIGHT.length() - 1.0).abs() < 1e-4);
    }

    #[test]
    fn floor_ceiling_and_walls_differ() {
        let down = Vec3::NEG_Y;
        let floor = face(Vec3::Y).shade(down, 1.0);
        let ceiling = face(Vec3::NEG_Y).shade(-down, 1.0);
        let walls: Vec<_> = [Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::NEG_Z]
            .map(|n| face(n).shade(-n, 1.0))
            .into_iter()
            .collect();
        assert!(floor[0] > walls.iter().map(|w| w[0]).max().unwrap());
        assert!(ceiling[0] < walls.iter().map(|w| w[0]).min().unwrap());
        for (i, a) in walls.iter().enumerate() {
            assert!(walls[i + 1..].iter().all(|b| a != b), "{walls:?}");
        }
    }

    #[test]
    fn either_side_of_a_face_shades_the_same() {
        let f = face(Vec3::X);
        assert_eq!(
            f.shade(Vec3::NEG_X, 2.0),
            face(Vec3::NEG_X).shade(Vec3::NEG_X, 2.0)
        );
    }
}
