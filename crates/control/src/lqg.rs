//! lqg (being written).
