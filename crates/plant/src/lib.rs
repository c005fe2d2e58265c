//! cefas-plant (being written).
