//! Figures with plotters (being written).
