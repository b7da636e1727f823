//! A collector of field problems, so that validation reports every bad field at once, and the
//! number formatting of every message. A leaf: the physics, the time stepping and the error
//! type all use it, and it uses none of them.

use crate::math::Vec3;
use std::fmt;

/// One bad field of a scene: where it is and what is allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// The field's path in the scene, such as `fluid.spacing` or `colliders[1].friction`.
    pub field: String,
    /// What is wrong and what would be allowed.
    pub message: String,
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// Every problem found in one scene, in field order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldErrors(pub Vec<FieldError>);

impl fmt::Display for FieldErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.0.len();
        write!(f, "{n} problem{}", if n == 1 { "" } else { "s" })?;
        for e in &self.0 {
            write!(f, "\n  - {e}")?;
        }
        Ok(())
    }
}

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

    /// `Ok` when nothing was recorded, else every problem recorded, in order.
    pub fn into_field_errors(self) -> Result<(), FieldErrors> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(FieldErrors(self.0))
        }
    }

    /// Whether nothing has been recorded yet.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}
