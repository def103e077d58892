use glam::Vec3;

/// Why a navigation query or build failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NavError {
    #[error("invalid navigation setting {field} = {value}: {reason}")]
    InvalidConfig {
        field: &'static str,
        value: f32,
        reason: &'static str,
    },
    #[error(
        "the scene has no floor: no FLOOR solid with its top near y = 0 (house) or no \
         upward-facing triangles (mesh); check the mesh's winding and up axis (+y)"
    )]
    NoFloor,
    #[error(
        "the mesh has no upward-facing floor, but {triangles} level triangles ({area_m2} m^2) \
         face down: its faces are wound clockwise, or its up axis is not +y (a z-up mesh, as \
         raw Matterport ones are, reads with --up z)"
    )]
    FloorFacesDown { triangles: usize, area_m2: f64 },
    #[error(
        "the navigable space is empty: no floor cell is {agent_radius_m} m away from every \
         obstacle at {cell_size_m} m cells"
    )]
    EmptyNavigableSpace {
        agent_radius_m: f32,
        cell_size_m: f32,
    },
    #[error(
        "the grid would have {nx} x {nz} cells, more than max_cells = {max_cells}; use a \
         larger cell_size_m or check the scene's units (metres expected)"
    )]
    GridTooLarge {
        nx: usize,
        nz: usize,
        max_cells: usize,
    },
    #[error("position {position} is not in the navigable space")]
    NotNavigable { position: Vec3 },
    #[error("the goal cannot be reached from {position} (geodesic distance is infinite)")]
    Unreachable { position: Vec3 },
    #[error(
        "no motion primitive at {position} does better than colliding; habitat-sim's greedy \
         follower raises GreedyFollowerError here (VLN-CE's sensor then says STOP)"
    )]
    NoPrimitive { position: Vec3 },
}
