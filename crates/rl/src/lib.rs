//! cefas-rl (being written).
