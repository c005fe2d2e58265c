//! cefas-sysid (being written).
