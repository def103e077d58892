//! Scenes for sasra: the mpcat40 classes, labelled triangle meshes, procedural houses, and
//! mesh import and export.
//!
//! Nothing here depends on rendering, navigation or any tensor framework; every later stage
//! depends on this crate.

pub mod class;
mod error;
pub mod gen;
pub mod geom;
mod house;
pub mod io;
mod mesh;
mod rng;
mod scene;
mod texture;

pub use class::Class;
pub use error::SceneError;
pub use geom::{Aabb, Pose};
pub use house::{Door, House, Object, Rect, Room, RoomType, Solid, Window};
pub use mesh::{BoxFaces, Mesh, Triangle, UpAxis};
pub use rng::Rng;
pub use scene::{save_house, write_atomic, Scene, HOUSE_FILE};
pub use texture::{Texture, TextureSet, TexturedFace, Wrap};
