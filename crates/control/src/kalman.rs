//! kalman (being written).
