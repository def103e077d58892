//! Navigable space, geodesic distance fields, shortest paths, Habitat-style motion and the greedy geodesic expert.
