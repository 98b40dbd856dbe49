//! Conversions to the engineering units shown at the edges (logs, CSV for
//! people, CLI output). Everything inside the core is SI.

use std::f64::consts::PI;

/// Pascal per bar.
pub const PA_PER_BAR: f64 = 1e5;
/// m^3/s per l/min.
pub const M3S_PER_LPM: f64 = 1e-3 / 60.0;
/// Standard gravity, m/s^2 (the thesis' 9.81).
pub const GRAVITY: f64 = 9.81;

pub fn bar(pa: f64) -> f64 {
    pa / PA_PER_BAR
}
pub fn from_bar(bar: f64) -> f64 {
    bar * PA_PER_BAR
}
pub fn lpm(m3s: f64) -> f64 {
    m3s / M3S_PER_LPM
}
pub fn from_lpm(lpm: f64) -> f64 {
    lpm * M3S_PER_LPM
}
pub fn rpm(rad_s: f64) -> f64 {
    rad_s * 60.0 / (2.0 * PI)
}
pub fn from_rpm(rpm: f64) -> f64 {
    rpm * 2.0 * PI / 60.0
}
