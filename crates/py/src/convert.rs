//! numpy arrays in and out: matrices (`faer::Mat<f64>`), vectors, complex vectors, nested channel data.

use cefas_lti::{Mat, C64};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// A 2-D float64 array as a matrix.
pub fn mat_in(a: &PyReadonlyArray2<'_, f64>) -> Mat {
    let v = a.as_array();
    Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
}

/// An optional 2-D array as an optional matrix.
pub fn mat_opt(a: &Option<PyReadonlyArray2<'_, f64>>) -> Option<Mat> {
    a.as_ref().map(mat_in)
}

/// A 1-D float64 array as a vector.
pub fn vec_in(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().to_vec()
}

/// Rows of a 2-D array (`rows[i][k]`).
pub fn rows_in(a: &PyReadonlyArray2<'_, f64>) -> Vec<Vec<f64>> {
    a.as_array().rows().into_iter().map(|r| r.to_vec()).collect()
}

/// A matrix as a 2-D array.
pub fn mat_out<'py>(py: Python<'py>, m: &Mat) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A vector as a 1-D array.
pub fn vec_out<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    v.into_pyarray(py)
}

/// Complex values as a 1-D complex128 array.
pub fn cvec_out<'py>(py: Python<'py>, v: &[C64]) -> Bound<'py, PyArray1<Complex64>> {
    v.iter()
        .map(|z| Complex64::new(z.re, z.im))
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// Rows of equal length as a 2-D array (`rows[i][k]`); an empty list is `0 x 0`.
pub fn rows_out<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> Bound<'py, PyArray2<f64>> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    Array2::from_shape_fn((r, c), |(i, j)| rows[i][j]).into_pyarray(py)
}

/// Complex rows as a 2-D array.
pub fn crows_out<'py>(py: Python<'py>, rows: &[Vec<C64>]) -> Bound<'py, PyArray2<Complex64>> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    Array2::from_shape_fn((r, c), |(i, j)| Complex64::new(rows[i][j].re, rows[i][j].im)).into_pyarray(py)
}

/// Channel data `y[i][j][k]` as a 3-D array.
pub fn cube_out<'py>(py: Python<'py>, y: &[Vec<Vec<f64>>]) -> Bound<'py, PyArray3<f64>> {
    let p = y.len();
    let m = y.first().map_or(0, |r| r.len());
    let n = y.first().and_then(|r| r.first()).map_or(0, |c| c.len());
    Array3::from_shape_fn((p, m, n), |(i, j, k)| y[i][j][k]).into_pyarray(py)
}

/// Complex channel data `h[i][j][k]` as a 3-D array.
pub fn ccube_out<'py>(py: Python<'py>, y: &[Vec<Vec<C64>>]) -> Bound<'py, PyArray3<Complex64>> {
    let p = y.len();
    let m = y.first().map_or(0, |r| r.len());
    let n = y.first().and_then(|r| r.first()).map_or(0, |c| c.len());
    Array3::from_shape_fn((p, m, n), |(i, j, k)| Complex64::new(y[i][j][k].re, y[i][j][k].im)).into_pyarray(py)
}

/// A 1-D complex array in.
pub fn cvec_in(a: &PyReadonlyArray1<'_, Complex64>) -> Vec<C64> {
    a.as_array().iter().map(|z| C64::new(z.re, z.im)).collect()
}

/// An empty 1-D array (for absent optional vectors in tuples).
#[allow(dead_code)]
pub fn empty<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
    Array1::<f64>::zeros(0).into_pyarray(py)
}
