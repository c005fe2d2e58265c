//! balance: see the module list in lib.rs (being written).
