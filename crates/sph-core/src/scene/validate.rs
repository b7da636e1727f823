//! A collector of field problems, so that validation reports every bad field at once.

use crate::error::{FieldError, FieldErrors, SphError};
use crate::math::Vec3;

/// A whole number in `0..=u32::MAX` read from any number, with an error that names `field`:
/// inside a tagged table (`[pressure]`, a collider's `shape`) the parser's own error loses the
/// field's name and place.
pub(crate) fn whole_number<'de, D: serde::Deserializer<'de>>(
    d: D,
    field: &str,
) -> Result<u32, D::Error> {
    use serde::Deserialize;
    let v = f64::deserialize(d)?;
    if v.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&v) {
        Ok(v as u32)
    } else {
        Err(serde::de::Error::custom(format!(
            "{field}: must be a whole number in 0..={}, got {v}",
            u32::MAX
        )))
    }
}

/// A number as messages show it: the shortest digits that read back as it, in exponent form
/// when it is very large or very small (`{}` prints 1e38 with all of its 39 digits).
pub fn show(v: f32) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// [`show`] for an f64 (times in seconds).
pub fn show64(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An estimated count as messages show it: whole, in scientific notation from 10⁹.
pub fn show_count(v: f64) -> String {
    if v.is_finite() && v < 1e9 {
        format!("{}", v.round())
    } else {
        format!("{v:.3e}")
    }
}

/// A vector as messages show it: `[x, y, z]` with [`show`]'s digits.
pub fn show_vec(v: Vec3) -> String {
    format!("[{}, {}, {}]", show(v.x), show(v.y), show(v.z))
}

/// Gathers the problems of a scene with their field paths.
#[derive(Debug, Default)]
pub struct Problems(Vec<FieldError>);

/// Values above this are refused as absurd for any length, speed or coefficient (SI units).
pub const ABSURD: f32 = 1e12;

impl Problems {
    /// Records a problem.
    pub fn push(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.push(FieldError {
            field: field.into(),
            message: message.into(),
        });
    }

    /// `value` must be finite and in `lo..=hi`.
    pub fn in_range(&mut self, field: &str, value: f32, lo: f32, hi: f32) {
        if !(value.is_finite() && (lo..=hi).contains(&value)) {
            self.push(
                field,
                format!(
                    "must be a finite number in [{}, {}], got {}",
                    show(lo),
                    show(hi),
                    show(value)
                ),
            );
        }
    }

    /// `value` must be finite and strictly positive (and not absurdly large).
    pub fn positive(&mut self, field: &str, value: f32) {
        if !(value.is_finite() && value > 0.0 && value <= ABSURD) {
            self.push(
                field,
                format!(
                    "must be a finite number in (0, {ABSURD:e}], got {}",
                    show(value)
                ),
            );
        }
    }

    /// `value` must be finite and at least zero (and not absurdly large).
    pub fn non_negative(&mut self, field: &str, value: f32) {
        self.in_range(field, value, 0.0, ABSURD);
    }

    /// Every component of `value` must be finite and within ±[`ABSURD`].
    pub fn finite_vec(&mut self, field: &str, value: Vec3) {
        if !(value.is_finite() && value.abs().max_element() <= ABSURD) {
            self.push(
                field,
                format!(
                    "must have finite components within ±{ABSURD:e}, got {}",
                    show_vec(value)
                ),
            );
        }
    }

    /// The scene is valid if nothing was recorded.
    pub fn into_result(self) -> Result<(), SphError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(SphError::InvalidScene(FieldErrors(self.0)))
        }
    }

    /// Whether nothing has been recorded yet.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}
