//! Thesis plants for the tests (not a test target of its own; included with `mod`).
#![allow(dead_code)]

use cefas_lti::{convert::tf2ss, SsPlant, Tf};

/// tf21_sys = (7.5e6 s + 4.6e6) / (s² + 0.75 s + 7.4e-8), output in Pa.
pub fn tf21() -> SsPlant {
    SsPlant::new(tf2ss(&Tf::new(&[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8]).unwrap()).unwrap())
}

/// tf71 = (1625 s − 1295) / (s⁷ + 1.47 s⁶ + 2.3 s⁵ + 2.7 s⁴ + 0.95 s³ + 0.54 s² + 0.04 s + 2.02e-4).
pub fn tf71() -> SsPlant {
    SsPlant::new(
        tf2ss(&Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]).unwrap()).unwrap(),
    )
}
