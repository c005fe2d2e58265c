//! Time and frequency responses (being written).
