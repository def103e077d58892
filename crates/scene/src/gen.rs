//! The procedural house generator.
