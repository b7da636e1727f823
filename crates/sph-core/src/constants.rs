//! Physical constants and the experiment the presets reproduce, named once for the whole
//! workspace.

/// Gravity as the scenes use it, m/s² (the 9.80665 of the standard, rounded as SPH codes and
/// experiments' papers do). Scenes take it as `f32`: `GRAVITY as f32` is the `f32` nearest 9.81.
pub const GRAVITY: f64 = 9.81;

/// Water's surface tension against air at 20 °C, N/m.
pub const WATER_SURFACE_TENSION: f32 = 0.0728;

/// Water's dynamic viscosity at 20 °C, Pa·s.
pub const WATER_VISCOSITY: f32 = 1e-3;

/// The width `a` of Martin & Moyce's (1952) water column, m (2.25 in); the column of their
/// `n² = 2` runs stands twice as high.
pub const MARTIN_MOYCE_WIDTH: f32 = 0.05715;

#[cfg(test)]
mod tests {
    #[test]
    fn gravity_as_f32_is_the_f32_nearest_its_value() {
        assert_eq!(super::GRAVITY as f32, 9.81f32);
    }
}
