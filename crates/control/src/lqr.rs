//! lqr (being written).
