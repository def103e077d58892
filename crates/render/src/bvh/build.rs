//! Binned SAH construction (Wald, "On fast construction of SAH-based bounding volume
//! hierarchies", 2007): centroids binned along each axis, the cheapest plane by the surface
//! area heuristic, a leaf when splitting does not pay.

use super::{Bvh, Node, MAX_DEPTH};
use glam::Vec3;
use sasra_scene::Aabb;

const BINS: usize = 16;
/// A node with this many triangles or fewer is always a leaf.
const MIN_SPLIT: usize = 2;
/// A node with more triangles is split even when SAH prefers a leaf.
const MAX_LEAF: usize = 8;
/// Cost of visiting a node relative to one triangle test.
const TRAVERSAL_COST: f32 = 1.0;

/// What the builder keeps per triangle while partitioning.
struct Prim {
    bounds: Aabb,
    centroid: Vec3,
    index: u32,
}

pub(super) fn build(tris: &[[Vec3; 3]]) -> Bvh {
    let mut prims: Vec<Prim> = tris.iter().enumerate().map(|(i, v)| prim(i, v)).collect();
    let mut nodes = Vec::with_capacity(2 * tris.len().max(1));
    build_node(&mut prims, 0, 0, &mut nodes);
    let ids: Vec<u32> = prims.iter().map(|p| p.index).collect();
    let tris = ids.iter().map(|&i| tris[i as usize]).collect();
    Bvh { nodes, tris, ids }
}

fn prim(i: usize, v: &[Vec3; 3]) -> Prim {
    let mut bounds = Aabb::empty();
    v.iter().for_each(|p| bounds.grow(*p));
    Prim {
        bounds,
        centroid: bounds.center(),
        index: i as u32,
    }
}

/// Appends the subtree over `prims` (which start at leaf-order index `first`) and returns its
/// node index.
fn build_node(prims: &mut [Prim], first: usize, depth: usize, nodes: &mut Vec<Node>) -> usize {
    let bounds = prims.iter().fold(Aabb::empty(), |b, p| b.union(&p.bounds));
    let (lo, hi) = if prims.is_empty() {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (bounds.min, bounds.max)
    };
    let at = nodes.len();
    let leaf = Node::leaf(lo, hi, first as u32, prims.len() as u32);
    nodes.push(leaf);
    let Some((axis, mid)) = choose_split(prims, &bounds, depth) else {
        return at;
    };
    build_node(&mut prims[..mid], first, depth + 1, nodes);
    let second = build_node(&mut prims[mid..], first + mid, depth + 1, nodes);
    nodes[at] = Node::inner(lo, hi, second as u32, axis);
    at
}

/// The axis and the partition point of the split, with `prims` already partitioned; `None`
/// makes a leaf.
fn choose_split(prims: &mut [Prim], bounds: &Aabb, depth: usize) -> Option<(usize, usize)> {
    if prims.len() <= MIN_SPLIT || depth >= MAX_DEPTH {
        return None;
    }
    let centroids = prims.iter().fold(Aabb::empty(), |b, p| {
        let mut b = b;
        b.grow(p.centroid);
        b
    });
    let best = (0..3)
        .filter_map(|axis| best_plane(prims, &centroids, axis).map(|(cost, bin)| (cost, axis, bin)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let leaf_cost = prims.len() as f32;
    match best {
        Some((cost, axis, bin)) => {
            let split_cost = TRAVERSAL_COST + cost / area(bounds).max(f32::MIN_POSITIVE);
            if split_cost >= leaf_cost && prims.len() <= MAX_LEAF {
                return None;
            }
            let mid = partition(prims, |p| bin_of(p.centroid, &centroids, axis) <= bin);
            Some((axis, mid))
        }
        // Every centroid is the same point: split the list in half.
        None if prims.len() > MAX_LEAF => Some((0, prims.len() / 2)),
        None => None,
    }
}

/// The cheapest plane on `axis`: its SAH cost (areas times counts, not yet divided by the
/// parent's area) and the last bin on its left side.
fn best_plane(prims: &[Prim], centroids: &Aabb, axis: usize) -> Option<(f32, usize)> {
    if centroids.size()[axis] <= 0.0 {
        return None;
    }
    let mut counts = [0usize; BINS];
    let mut boxes = [Aabb::empty(); BINS];
    for p in prims {
        let b = bin_of(p.centroid, centroids, axis);
        counts[b] += 1;
        boxes[b] = boxes[b].union(&p.bounds);
    }
    let left = sweep(&counts, &boxes, false);
    let right = sweep(&counts, &boxes, true);
    (0..BINS - 1)
        .filter(|&i| left[i].0 > 0 && right[i + 1].0 > 0)
        .map(|i| {
            (
                left[i].1 * left[i].0 as f32 + right[i + 1].1 * right[i + 1].0 as f32,
                i,
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Running (count, area) of bins `0..=i` (or `i..BINS` when `from_right`).
fn sweep(counts: &[usize; BINS], boxes: &[Aabb; BINS], from_right: bool) -> [(usize, f32); BINS] {
    let mut out = [(0, 0.0); BINS];
    let (mut n, mut b) = (0, Aabb::empty());
    for k in 0..BINS {
        let i = if from_right { BINS - 1 - k } else { k };
        n += counts[i];
        b = b.union(&boxes[i]);
        out[i] = (n, area(&b));
    }
    out
}

fn bin_of(c: Vec3, centroids: &Aabb, axis: usize) -> usize {
    let extent = centroids.size()[axis];
    let f = (c[axis] - centroids.min[axis]) / extent * BINS as f32;
    (f as usize).min(BINS - 1)
}

fn area(b: &Aabb) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    let s = b.size();
    2.0 * (s.x * s.y + s.y * s.z + s.z * s.x)
}

/// Moves the elements satisfying `left` to the front (keeping the order deterministic) and
/// returns how many there are.
fn partition(prims: &mut [Prim], left: impl Fn(&Prim) -> bool) -> usize {
    let mut mid = 0;
    for i in 0..prims.len() {
        if left(&prims[i]) {
            prims.swap(i, mid);
            mid += 1;
        }
    }
    mid
}
