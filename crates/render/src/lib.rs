//! CPU ray casting over a BVH: RGB, depth and semantic sensors in Habitat's conventions.
