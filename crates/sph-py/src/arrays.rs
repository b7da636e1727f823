//! numpy arrays in and out. Inputs may be any array-like; they are checked for element type,
//! shape and layout, then copied. Outputs are fresh arrays (one copy), never views of memory the
//! simulation may reallocate.

use crate::errors::exceptions;
use glam::Vec3;
use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// An `(N, 3)` array of float32 or float64 as vectors.
pub(crate) fn vec3s(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vec3>> {
    let floats = float_array(name, obj)?;
    Ok(floats
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect())
}

/// One vector from any sequence of three numbers.
pub(crate) fn vec3(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec3> {
    let [x, y, z]: [f64; 3] = obj.extract().map_err(|_| {
        exceptions::ArrayTypeError::new_err(format!(
            "{name} must be three numbers (x, y, z), got {}",
            describe(obj)
        ))
    })?;
    Ok(Vec3::new(x as f32, y as f32, z as f32))
}

fn describe(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "an unprintable object".into())
}

/// Checks type, shape `(N, 3)` and layout, and copies out as f32.
fn float_array(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
    let py = obj.py();
    let array = as_ndarray(name, obj, Some("float64"))?;
    let dtype = array.dtype();
    let (kind, size) = (dtype.kind(), dtype.itemsize());
    if kind != b'f' || !(size == 4 || size == 8) {
        return Err(exceptions::ArrayTypeError::new_err(format!(
            "{name} must hold float32 or float64 values, got dtype {dtype}"
        )));
    }
    let shape = array.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(exceptions::ArgumentError::new_err(format!(
            "{name} must have shape (N, 3), got {shape:?}"
        )));
    }
    // Native-endian, aligned, C-ordered float32: the array itself when it already is, else one
    // converted copy (float64, byte-swapped, misaligned, Fortran-ordered or strided input).
    let native = py
        .import("numpy")?
        .call_method1("require", (&array, "float32", ["C", "A"]))?;
    let typed = native.cast::<numpy::PyArray2<f32>>()?;
    Ok(typed.readonly().as_slice()?.to_vec())
}

/// An ndarray as it is, or an array-like converted (to `dtype` when given); masked arrays are
/// refused rather than have their mask ignored.
fn as_ndarray<'py>(
    name: &str,
    obj: &Bound<'py, PyAny>,
    dtype: Option<&str>,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = obj.py();
    let numpy = py.import("numpy")?;
    if obj.is_instance(&numpy.getattr("ma")?.getattr("MaskedArray")?)? {
        return Err(exceptions::ArrayTypeError::new_err(format!(
            "{name} is a masked array: pass {name}.filled(...) or a plain array"
        )));
    }
    if let Ok(array) = obj.cast::<PyUntypedArray>() {
        return Ok(array.clone());
    }
    let converted = numpy.call_method1("asarray", (obj, dtype)).map_err(|e| {
        exceptions::ArrayTypeError::new_err(format!("{name} cannot be read as an array ({e})"))
    })?;
    Ok(converted.cast_into::<PyUntypedArray>()?)
}

/// A fresh `(N, 3)` float32 array holding `values` (one copy).
pub(crate) fn vec3_array<'py>(
    py: Python<'py>,
    values: &[Vec3],
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let flat: &[f32] = bytemuck::cast_slice(values);
    PyArray1::from_slice(py, flat).reshape([values.len(), 3])
}

/// An `(H, W, 4)` uint8 RGBA image as its size and bytes.
pub(crate) fn rgba_image(obj: &Bound<'_, PyAny>) -> PyResult<(u32, u32, Vec<u8>)> {
    let py = obj.py();
    let array = as_ndarray("image", obj, None)?;
    let dtype = array.dtype();
    if dtype.kind() != b'u' || dtype.itemsize() != 1 {
        return Err(exceptions::ArrayTypeError::new_err(format!(
            "image must hold uint8 values, got dtype {dtype}"
        )));
    }
    let shape = array.shape().to_vec();
    let [h, w, 4] = shape[..] else {
        return Err(exceptions::ArgumentError::new_err(format!(
            "image must have shape (H, W, 4), got {shape:?}"
        )));
    };
    let (Ok(w), Ok(h)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(exceptions::ArgumentError::new_err("image is too large"));
    };
    let native = py
        .import("numpy")?
        .call_method1("require", (&array, "uint8", ["C", "A"]))?;
    let typed = native.cast::<numpy::PyArrayDyn<u8>>()?;
    let bytes = typed.readonly().as_slice()?.to_vec();
    Ok((w, h, bytes))
}
