//! Habitat's `.navmesh` read as it ships: RecastDemo's "MSET" tile set (habitat-sim's version
//! 1; version 2 adds the 56-byte `NavMeshSettings` after the parameters), each tile Detour's
//! version-7 data (`dtMeshHeader`, vertices, `dtPoly`s, links, detail meshes, detail vertices
//! and triangles, BV tree, off-mesh connections), read without Detour. On it: the polygon graph,
//! its islands, Detour's nearest-polygon rule, and Detour's geodesic path (`findPath`'s A* over
//! edge midpoints, then `findStraightPath`'s funnel), whose 3-D length is habitat-sim's
//! `geodesic_distance`.
//!
//! Not yet: links across tiles (every shipped MP3D navmesh is one tile; a border edge reads as a
//! wall), off-mesh connections, and the forward step along the surface; the environment still
//! walks on [`crate::NavGrid`].

use glam::Vec3;
use std::collections::BinaryHeap;
use std::path::Path;

/// `'M' << 24 | 'S' << 16 | 'E' << 8 | 'T'`, little-endian on disk ("TESM").
const MSET_MAGIC: i32 = i32::from_be_bytes(*b"MSET");
/// `'D' << 24 | 'N' << 16 | 'A' << 8 | 'V'`.
const DNAV_MAGIC: i32 = i32::from_be_bytes(*b"DNAV");
const DT_NAVMESH_VERSION: i32 = 7;
/// `DT_VERTS_PER_POLYGON`.
const VERTS_PER_POLY: usize = 6;
/// A `neis` entry with this bit is a tile-border edge.
const EXT_LINK: u16 = 0x8000;
/// Detour's `H_SCALE`: the A* heuristic, a hair under the distance.
const H_SCALE: f32 = 0.999;
/// Bytes of habitat-sim's `NavMeshSettings` in a version-2 file.
const SETTINGS_BYTES: usize = 56;

/// One Detour polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    /// Indices into the tile's vertices.
    pub verts: Vec<u16>,
    /// Per edge: 0 a wall, `1 + p` the tile's polygon `p`, with `0x8000` a tile border.
    pub neis: Vec<u16>,
    pub flags: u16,
    /// The area id (low 6 bits of `areaAndtype`).
    pub area: u8,
    /// An off-mesh connection rather than a ground polygon.
    pub off_mesh: bool,
    /// This polygon's detail triangles, as `[a, b, c]` positions.
    pub detail: Vec<[Vec3; 3]>,
}

/// One tile's geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Tile {
    pub verts: Vec<Vec3>,
    pub polys: Vec<Poly>,
    pub walkable_climb: f32,
    /// Each polygon's box (its corners and detail triangles), for the nearest-polygon query.
    bounds: Vec<(Vec3, Vec3)>,
}

/// A navmesh as habitat-sim writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct NavMesh {
    /// 1 or 2.
    pub version: i32,
    pub tiles: Vec<Tile>,
}

/// A point on the navmesh: tile, polygon and position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolyPoint {
    pub tile: usize,
    pub poly: usize,
    pub point: Vec3,
}

/// Little-endian cursor over the file, errors naming the offset.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(format!(
                "cut short at byte {}: {what} needs {n} bytes, {} remain",
                self.at,
                self.bytes.len() - self.at
            ));
        };
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn i32(&mut self, what: &str) -> Result<i32, String> {
        Ok(i32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }
    fn u16(&mut self, what: &str) -> Result<u16, String> {
        Ok(u16::from_le_bytes(
            self.take(2, what)?.try_into().expect("2 bytes"),
        ))
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn f32(&mut self, what: &str) -> Result<f32, String> {
        Ok(f32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }
    fn vec3(&mut self, what: &str) -> Result<Vec3, String> {
        Ok(Vec3::new(self.f32(what)?, self.f32(what)?, self.f32(what)?))
    }
    fn count(&mut self, what: &str) -> Result<usize, String> {
        let n = self.i32(what)?;
        usize::try_from(n).map_err(|_| format!("{what} is {n}; expected a count from 0"))
    }
}

impl NavMesh {
    /// Reads a `.navmesh` file.
    ///
    /// # Errors
    /// A message naming the file, the byte offset and the field that is wrong.
    pub fn read(path: &Path) -> Result<NavMesh, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        NavMesh::parse(&bytes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parses the bytes of a `.navmesh`.
    pub fn parse(bytes: &[u8]) -> Result<NavMesh, String> {
        let mut r = Reader { bytes, at: 0 };
        let magic = r.i32("the magic number")?;
        if magic != MSET_MAGIC {
            return Err(format!(
                "not a navmesh: magic {magic:#010x}, expected \"MSET\" ({MSET_MAGIC:#010x})"
            ));
        }
        let version = r.i32("the version")?;
        if version != 1 && version != 2 {
            return Err(format!(
                "navmesh version {version}; habitat-sim writes 1 (before 2022) or 2"
            ));
        }
        let tiles = r.count("numTiles")?;
        // dtNavMeshParams: orig[3], tileWidth, tileHeight, maxTiles, maxPolys.
        r.take(28, "dtNavMeshParams")?;
        if version == 2 {
            r.take(SETTINGS_BYTES, "NavMeshSettings")?;
        }
        let mut out = Vec::with_capacity(tiles.min(1024));
        for t in 0..tiles {
            let _tile_ref = r.u32("tileRef")?;
            let size = r.count("dataSize")?;
            let data = r.take(size, "the tile's data")?;
            out.push(parse_tile(data).map_err(|e| format!("tile {t}: {e}"))?);
        }
        Ok(NavMesh {
            version,
            tiles: out,
        })
    }

    /// The polygons' islands: connected components over shared edges, each polygon's label
    /// per tile (labels from 0, in order of first polygon).
    pub fn islands(&self) -> Vec<Vec<usize>> {
        let mut labels: Vec<Vec<usize>> = self
            .tiles
            .iter()
            .map(|t| vec![usize::MAX; t.polys.len()])
            .collect();
        let mut next = 0;
        for (t, tile) in self.tiles.iter().enumerate() {
            for start in 0..tile.polys.len() {
                if labels[t][start] != usize::MAX || tile.polys[start].off_mesh {
                    continue;
                }
                let mut stack = vec![start];
                labels[t][start] = next;
                while let Some(p) = stack.pop() {
                    for n in tile.neighbours(p) {
                        if labels[t][n] == usize::MAX {
                            labels[t][n] = next;
                            stack.push(n);
                        }
                    }
                }
                next += 1;
            }
        }
        labels
    }

    /// Area of each island on the ground plane (m²), by the labels of [`NavMesh::islands`].
    pub fn island_areas_m2(&self) -> Vec<f32> {
        let labels = self.islands();
        let n = labels
            .iter()
            .flatten()
            .filter(|&&l| l != usize::MAX)
            .max()
            .map_or(0, |m| m + 1);
        let mut area = vec![0.0; n];
        for (t, tile) in self.tiles.iter().enumerate() {
            for (p, poly) in tile.polys.iter().enumerate() {
                if labels[t][p] != usize::MAX {
                    area[labels[t][p]] += tile.poly_area_xz(poly);
                }
            }
        }
        area
    }

    /// Detour's `findNearestPoly` with habitat-sim's half extents (2, 4, 2) m: the polygon
    /// nearest to `p` among those whose box meets the query box, a polygon under or over `p`
    /// counting only the height beyond the climb; and the nearest point on it.
    pub fn nearest(&self, p: Vec3, half_extents: Vec3) -> Option<PolyPoint> {
        let mut best: Option<(f32, PolyPoint)> = None;
        for (t, tile) in self.tiles.iter().enumerate() {
            for (i, poly) in tile.polys.iter().enumerate() {
                if poly.off_mesh || !tile.box_meets(i, p - half_extents, p + half_extents) {
                    continue;
                }
                let (closest, over) = tile.closest_point(poly, p);
                let diff = p - closest;
                let d = if over {
                    let d = diff.y.abs() - tile.walkable_climb;
                    if d > 0.0 {
                        d * d
                    } else {
                        0.0
                    }
                } else {
                    diff.length_squared()
                };
                if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
                    let point = PolyPoint {
                        tile: t,
                        poly: i,
                        point: closest,
                    };
                    best = Some((d, point));
                }
            }
        }
        best.map(|(_, p)| p)
    }

    /// Detour's straight path from `start` to `end` (each a point on its polygon, as
    /// [`NavMesh::nearest`] gives), or `None` when the goal's polygon cannot be reached.
    pub fn straight_path(&self, start: PolyPoint, end: PolyPoint) -> Option<Vec<Vec3>> {
        if start.tile != end.tile {
            return None;
        }
        let tile = &self.tiles[start.tile];
        let corridor = tile.find_path(start.poly, end.poly, start.point, end.point)?;
        Some(tile.funnel(&corridor, start.point, end.point))
    }

    /// habitat-sim's geodesic distance: the 3-D length of the straight path (infinite when
    /// unreachable).
    pub fn geodesic_distance(&self, start: PolyPoint, end: PolyPoint) -> f32 {
        self.straight_path(start, end)
            .map_or(f32::INFINITY, |path| {
                path.windows(2).map(|w| w[0].distance(w[1])).sum()
            })
    }
}

fn parse_tile(data: &[u8]) -> Result<Tile, String> {
    let mut r = Reader { bytes: data, at: 0 };
    let magic = r.i32("the tile magic")?;
    if magic != DNAV_MAGIC {
        return Err(format!("magic {magic:#010x}, expected \"DNAV\""));
    }
    let version = r.i32("the tile version")?;
    if version != DT_NAVMESH_VERSION {
        return Err(format!(
            "Detour tile version {version}; expected {DT_NAVMESH_VERSION}"
        ));
    }
    for what in ["x", "y", "layer", "userId"] {
        r.i32(what)?;
    }
    let poly_count = r.count("polyCount")?;
    let vert_count = r.count("vertCount")?;
    let max_link_count = r.count("maxLinkCount")?;
    let detail_mesh_count = r.count("detailMeshCount")?;
    let detail_vert_count = r.count("detailVertCount")?;
    let detail_tri_count = r.count("detailTriCount")?;
    let bv_node_count = r.count("bvNodeCount")?;
    let off_mesh_con_count = r.count("offMeshConCount")?;
    let _off_mesh_base = r.i32("offMeshBase")?;
    let _walkable_height = r.f32("walkableHeight")?;
    let _walkable_radius = r.f32("walkableRadius")?;
    let walkable_climb = r.f32("walkableClimb")?;
    r.take(28, "bmin, bmax, bvQuantFactor")?;
    let verts = (0..vert_count)
        .map(|_| r.vec3("a vertex"))
        .collect::<Result<Vec<_>, _>>()?;
    let mut polys = Vec::with_capacity(poly_count);
    for _ in 0..poly_count {
        let _first_link = r.u32("firstLink")?;
        let v: Vec<u16> = (0..VERTS_PER_POLY)
            .map(|_| r.u16("verts"))
            .collect::<Result<_, _>>()?;
        let n: Vec<u16> = (0..VERTS_PER_POLY)
            .map(|_| r.u16("neis"))
            .collect::<Result<_, _>>()?;
        let flags = r.u16("flags")?;
        let count = usize::from(r.u8("vertCount")?);
        let area_and_type = r.u8("areaAndtype")?;
        if !(3..=VERTS_PER_POLY).contains(&count) && area_and_type >> 6 == 0 {
            return Err(format!("a polygon with {count} vertices"));
        }
        let count = count.min(VERTS_PER_POLY);
        if let Some(&bad) = v[..count].iter().find(|&&i| usize::from(i) >= vert_count) {
            return Err(format!(
                "a polygon's vertex {bad} is past the {vert_count} vertices"
            ));
        }
        polys.push(Poly {
            verts: v[..count].to_vec(),
            neis: n[..count].to_vec(),
            flags,
            area: area_and_type & 0x3f,
            off_mesh: area_and_type >> 6 == 1,
            detail: Vec::new(),
        });
    }
    r.take(12 * max_link_count, "links")?;
    let detail_meshes = (0..detail_mesh_count)
        .map(|_| {
            let vert_base = r.u32("vertBase")? as usize;
            let tri_base = r.u32("triBase")? as usize;
            let vcount = usize::from(r.u8("vertCount")?);
            let tcount = usize::from(r.u8("triCount")?);
            r.take(2, "padding")?;
            Ok((vert_base, tri_base, vcount, tcount))
        })
        .collect::<Result<Vec<_>, String>>()?;
    let detail_verts = (0..detail_vert_count)
        .map(|_| r.vec3("a detail vertex"))
        .collect::<Result<Vec<_>, _>>()?;
    let detail_tris = (0..detail_tri_count)
        .map(|_| r.take(4, "a detail triangle").map(|t| [t[0], t[1], t[2]]))
        .collect::<Result<Vec<_>, _>>()?;
    r.take(16 * bv_node_count, "the BV tree")?;
    r.take(36 * off_mesh_con_count, "off-mesh connections")?;
    for (p, &(vert_base, tri_base, _, tcount)) in detail_meshes.iter().enumerate() {
        let Some(poly) = polys.get_mut(p) else { break };
        for k in 0..tcount {
            let tri = detail_tris
                .get(tri_base + k)
                .ok_or_else(|| format!("polygon {p}'s detail triangle {k} is past the end"))?;
            let corner = |i: u8| -> Result<Vec3, String> {
                let i = usize::from(i);
                if i < poly.verts.len() {
                    Ok(verts[usize::from(poly.verts[i])])
                } else {
                    detail_verts
                        .get(vert_base + i - poly.verts.len())
                        .copied()
                        .ok_or_else(|| format!("polygon {p}'s detail vertex {i} is past the end"))
                }
            };
            poly.detail
                .push([corner(tri[0])?, corner(tri[1])?, corner(tri[2])?]);
        }
    }
    let mut tile = Tile {
        verts,
        polys,
        walkable_climb,
        bounds: Vec::new(),
    };
    tile.bounds = tile.polys.iter().map(|p| tile.poly_bounds(p)).collect();
    Ok(tile)
}

/// Detour's `dtTriArea2D`: twice the signed area on the ground plane.
fn tri_area_2d(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (abx, abz) = (b.x - a.x, b.z - a.z);
    let (acx, acz) = (c.x - a.x, c.z - a.z);
    acx * abz - abx * acz
}

/// Detour's `dtVequal`: within 1/16384 m.
fn vequal(a: Vec3, b: Vec3) -> bool {
    a.distance_squared(b) < (1.0 / 16384.0f32).powi(2)
}

/// A node of the A* search: its polygon, position (fixed the first time it is reached, as
/// Detour's), costs and parent.
#[derive(Debug, Clone, Copy)]
struct Node {
    pos: Vec3,
    cost: f32,
    total: f32,
    parent: Option<usize>,
    open: bool,
    closed: bool,
    seen: bool,
}

#[derive(Debug, PartialEq)]
struct Open(f32, usize);
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Open) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Open) -> std::cmp::Ordering {
        // Smallest total first; ties by polygon index so the order is fixed.
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

impl Tile {
    /// Polygons across this polygon's internal edges, in Detour's link order (the last edge
    /// first: links are prepended as they are made).
    fn neighbours(&self, p: usize) -> impl Iterator<Item = usize> + '_ {
        let poly = &self.polys[p];
        poly.neis
            .iter()
            .rev()
            .filter(|&&n| n != 0 && n & EXT_LINK == 0)
            .map(|&n| usize::from(n - 1))
            .filter(|&n| n < self.polys.len())
    }

    fn corner(&self, poly: &Poly, i: usize) -> Vec3 {
        self.verts[usize::from(poly.verts[i % poly.verts.len()])]
    }

    fn poly_area_xz(&self, poly: &Poly) -> f32 {
        let a = self.corner(poly, 0);
        (1..poly.verts.len() - 1)
            .map(|i| 0.5 * tri_area_2d(a, self.corner(poly, i), self.corner(poly, i + 1)).abs())
            .sum()
    }

    fn box_meets(&self, poly: usize, lo: Vec3, hi: Vec3) -> bool {
        let (a, b) = self.bounds[poly];
        a.x <= hi.x && b.x >= lo.x && a.y <= hi.y && b.y >= lo.y && a.z <= hi.z && b.z >= lo.z
    }

    fn poly_bounds(&self, poly: &Poly) -> (Vec3, Vec3) {
        let mut a = Vec3::splat(f32::INFINITY);
        let mut b = Vec3::splat(f32::NEG_INFINITY);
        for i in 0..poly.verts.len() {
            let v = self.corner(poly, i);
            a = a.min(v);
            b = b.max(v);
        }
        for t in &poly.detail {
            for v in t {
                a = a.min(*v);
                b = b.max(*v);
            }
        }
        (a, b)
    }

    /// The surface height over `(x, z)` from the polygon's detail triangles.
    fn height(&self, poly: &Poly, x: f32, z: f32) -> Option<f32> {
        let p = Vec3::new(x, 0.0, z);
        for [a, b, c] in &poly.detail {
            let d = tri_area_2d(*a, *b, *c);
            if d.abs() < 1e-12 {
                continue;
            }
            let u = tri_area_2d(p, *b, *c) / d;
            let v = tri_area_2d(*a, p, *c) / d;
            let w = 1.0 - u - v;
            const EPS: f32 = 1e-4;
            if u >= -EPS && v >= -EPS && w >= -EPS {
                return Some(u * a.y + v * b.y + w * c.y);
            }
        }
        None
    }

    /// Detour's `closestPointOnPoly`: `p` moved onto the polygon's surface when it is over it
    /// (`true`), else the nearest point of its boundary.
    fn closest_point(&self, poly: &Poly, p: Vec3) -> (Vec3, bool) {
        if let Some(y) = self.height(poly, p.x, p.z) {
            return (Vec3::new(p.x, y, p.z), true);
        }
        let mut best = (f32::INFINITY, p);
        for i in 0..poly.verts.len() {
            let (a, b) = (self.corner(poly, i), self.corner(poly, i + 1));
            let ab = Vec3::new(b.x - a.x, 0.0, b.z - a.z);
            let ap = Vec3::new(p.x - a.x, 0.0, p.z - a.z);
            let t = (ap.dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
            let q = a + (b - a) * t;
            let d = (q.x - p.x).powi(2) + (q.z - p.z).powi(2);
            if d < best.0 {
                best = (d, q);
            }
        }
        (best.1, false)
    }

    /// The edge of `from` that leads to `to`: Detour's `getPortalPoints` (left, right).
    fn portal(&self, from: usize, to: usize) -> Option<(Vec3, Vec3)> {
        let poly = &self.polys[from];
        let j = poly
            .neis
            .iter()
            .position(|&n| n & EXT_LINK == 0 && n != 0 && usize::from(n - 1) == to)?;
        Some((self.corner(poly, j), self.corner(poly, j + 1)))
    }

    /// Detour's `findPath`: A* over polygons, a node's position the midpoint of the edge it
    /// was first reached through; the corridor of polygons, or `None` if `end` is not reached.
    fn find_path(&self, start: usize, end: usize, sp: Vec3, ep: Vec3) -> Option<Vec<usize>> {
        let n = self.polys.len();
        let blank = Node {
            pos: Vec3::ZERO,
            cost: 0.0,
            total: 0.0,
            parent: None,
            open: false,
            closed: false,
            seen: false,
        };
        let mut nodes = vec![blank; n];
        nodes[start] = Node {
            pos: sp,
            total: sp.distance(ep) * H_SCALE,
            open: true,
            seen: true,
            ..blank
        };
        let mut heap = BinaryHeap::new();
        heap.push(Open(nodes[start].total, start));
        while let Some(Open(total, best)) = heap.pop() {
            if !nodes[best].open || total != nodes[best].total {
                continue;
            }
            nodes[best].open = false;
            nodes[best].closed = true;
            if best == end {
                break;
            }
            let parent = nodes[best].parent;
            for nb in self.neighbours(best) {
                if Some(nb) == parent {
                    continue;
                }
                if !nodes[nb].seen {
                    let (l, r) = self.portal(best, nb)?;
                    nodes[nb].pos = (l + r) * 0.5;
                    nodes[nb].seen = true;
                }
                let here = nodes[best];
                let pos = nodes[nb].pos;
                let (cost, heuristic) = if nb == end {
                    (here.cost + here.pos.distance(pos) + pos.distance(ep), 0.0)
                } else {
                    (
                        here.cost + here.pos.distance(pos),
                        pos.distance(ep) * H_SCALE,
                    )
                };
                let total = cost + heuristic;
                let node = &mut nodes[nb];
                if (node.open || node.closed) && total >= node.total {
                    continue;
                }
                node.parent = Some(best);
                node.closed = false;
                node.cost = cost;
                node.total = total;
                node.open = true;
                heap.push(Open(total, nb));
            }
        }
        if !nodes[end].closed {
            return None;
        }
        let mut path = vec![end];
        while let Some(p) = nodes[*path.last().expect("non-empty")].parent {
            path.push(p);
        }
        path.reverse();
        Some(path)
    }

    /// Detour's `findStraightPath` (no area or all crossings): the funnel through the
    /// corridor's portals, start and end included.
    fn funnel(&self, path: &[usize], start: Vec3, end: Vec3) -> Vec<Vec3> {
        let mut out = vec![start];
        let (mut apex, mut left, mut right) = (start, start, start);
        let (mut left_i, mut right_i) = (0usize, 0usize);
        let mut i = 0;
        while i < path.len() {
            let (l, r) = if i + 1 < path.len() {
                match self.portal(path[i], path[i + 1]) {
                    Some(lr) => lr,
                    None => return out,
                }
            } else {
                (end, end)
            };
            if i == 0 && i + 1 < path.len() && point_segment_dist2_2d(apex, l, r) < 0.001 * 0.001 {
                i += 1;
                continue;
            }
            // The right side.
            if tri_area_2d(apex, right, r) <= 0.0 {
                if vequal(apex, right) || tri_area_2d(apex, left, r) > 0.0 {
                    right = r;
                    right_i = i;
                } else {
                    apex = left;
                    push_point(&mut out, apex);
                    (right, right_i) = (left, left_i);
                    i = left_i + 1;
                    continue;
                }
            }
            // The left side.
            if tri_area_2d(apex, left, l) >= 0.0 {
                if vequal(apex, left) || tri_area_2d(apex, right, l) < 0.0 {
                    left = l;
                    left_i = i;
                } else {
                    apex = right;
                    push_point(&mut out, apex);
                    (left, left_i) = (right, right_i);
                    i = right_i + 1;
                    continue;
                }
            }
            i += 1;
        }
        push_point(&mut out, end);
        out
    }
}

/// Detour appends a point only when it differs from the last (`appendVertex`).
fn push_point(out: &mut Vec<Vec3>, p: Vec3) {
    if out.last().is_none_or(|&q| !vequal(p, q)) {
        out.push(p);
    }
}

/// Squared distance on the ground plane from `p` to the segment `a b` (`dtDistancePtSegSqr2D`).
fn point_segment_dist2_2d(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let (dx, dz) = (b.x - a.x, b.z - a.z);
    let d = dx * dx + dz * dz;
    let t = if d > 0.0 {
        (((p.x - a.x) * dx + (p.z - a.z) * dz) / d).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a.x + t * dx - p.x).powi(2) + (a.z + t * dz - p.z).powi(2)
}
