//! Distance fields cached per goal, shared between threads: episodes, metrics and the expert
//! ask for the same few goals over and over, and a field costs milliseconds while a query
//! costs nanoseconds.

use crate::{DistanceField, NavGrid};
use glam::Vec3;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};

/// Thread-safe cache of distance fields for one grid, keyed by the exact snapped goal and
/// bounded to `capacity` fields (the least recently used goes first).
#[derive(Debug)]
pub struct GeodesicCache {
    grid: Arc<NavGrid>,
    capacity: usize,
    inner: Mutex<Inner>,
}

#[derive(Debug, Default)]
struct Inner {
    fields: BTreeMap<(u32, u32), Entry>,
    tick: u64,
    hits: u64,
    misses: u64,
}

#[derive(Debug)]
struct Entry {
    field: Arc<DistanceField>,
    last_used: u64,
}

/// How the cache has been used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CacheStats {
    pub hits: u64,
    pub misses: u64,
    pub fields: usize,
}

impl GeodesicCache {
    /// A cache over `grid` holding at most `capacity` fields (at least one).
    pub fn new(grid: Arc<NavGrid>, capacity: usize) -> GeodesicCache {
        GeodesicCache {
            grid,
            capacity: capacity.max(1),
            inner: Mutex::new(Inner::default()),
        }
    }

    /// The grid the fields are built on.
    pub fn grid(&self) -> &Arc<NavGrid> {
        &self.grid
    }

    /// The field to `goal`, built on first use. Built outside the lock, so threads building
    /// different goals do not wait for each other (two building the same goal both build it
    /// and keep one).
    pub fn field(&self, goal: Vec3) -> Arc<DistanceField> {
        let Some(snapped) = self.grid.snap(goal) else {
            return Arc::new(self.grid.distance_field(goal));
        };
        let key = (snapped.x.to_bits(), snapped.z.to_bits());
        if let Some(f) = self.lookup(key) {
            return f;
        }
        let field = Arc::new(self.grid.distance_field(snapped));
        self.insert(key, field)
    }

    /// Geodesic distance from `a` to `b` (m), both snapped to the navigable space; infinite
    /// when unreachable or not finite.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, GeodesicCache, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::open_room(6.0, 4.0), &NavConfig::default()).unwrap();
    /// let cache = GeodesicCache::new(Arc::new(grid), 8);
    /// let d = cache.geodesic_distance(Vec3::new(1.0, 0.0, 1.0), Vec3::new(4.0, 0.0, 1.0));
    /// assert!((d - 3.0).abs() < 1e-4);
    /// ```
    pub fn geodesic_distance(&self, a: Vec3, b: Vec3) -> f32 {
        match self.grid.snap(a) {
            Some(a) => self.field(b).distance(a),
            None => f32::INFINITY,
        }
    }

    /// The shortest path from `a` to `b` as points, start and goal included.
    pub fn shortest_path(&self, a: Vec3, b: Vec3) -> Option<Vec<Vec3>> {
        self.field(b).path_from(&self.grid, a)
    }

    /// Builds the fields of `goals` in parallel (up to the capacity).
    pub fn warm(&self, goals: &[Vec3]) {
        goals.par_iter().take(self.capacity).for_each(|g| {
            self.field(*g);
        });
    }

    /// Hits, misses and fields held.
    pub fn stats(&self) -> CacheStats {
        let inner = self.lock();
        CacheStats {
            hits: inner.hits,
            misses: inner.misses,
            fields: inner.fields.len(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A panic elsewhere cannot leave the map inconsistent (every update is one insert or
        // remove), so a poisoned lock is still good.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn lookup(&self, key: (u32, u32)) -> Option<Arc<DistanceField>> {
        let mut inner = self.lock();
        inner.tick += 1;
        let tick = inner.tick;
        let found = inner.fields.get_mut(&key).map(|e| {
            e.last_used = tick;
            e.field.clone()
        });
        match found {
            Some(_) => inner.hits += 1,
            None => inner.misses += 1,
        }
        found
    }

    fn insert(&self, key: (u32, u32), field: Arc<DistanceField>) -> Arc<DistanceField> {
        let mut inner = self.lock();
        inner.tick += 1;
        let tick = inner.tick;
        if let Some(e) = inner.fields.get_mut(&key) {
            e.last_used = tick;
            return e.field.clone();
        }
        while inner.fields.len() >= self.capacity {
            let oldest = inner
                .fields
                .iter()
                .min_by_key(|(_, e)| e.last_used)
                .map(|(k, _)| *k);
            match oldest {
                Some(k) => inner.fields.remove(&k),
                None => break,
            };
        }
        inner.fields.insert(
            key,
            Entry {
                field: field.clone(),
                last_used: tick,
            },
        );
        field
    }
}
