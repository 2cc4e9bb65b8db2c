//! Columns of numbers as a Python dict of NumPy arrays (a table without pandas: `pandas.DataFrame(d)`
//! takes it as it is).

use numpy::ndarray::Array2;
use numpy::{Element, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A dict being filled with columns.
pub struct Columns<'py> {
    py: Python<'py>,
    dict: Bound<'py, PyDict>,
}

impl<'py> Columns<'py> {
    pub fn new(py: Python<'py>) -> Columns<'py> {
        Columns {
            py,
            dict: PyDict::new(py),
        }
    }

    /// A column of numbers (moved into NumPy: no copy).
    pub fn put<T: Element>(&mut self, name: &str, values: Vec<T>) -> PyResult<()> {
        self.dict
            .set_item(name, PyArray1::from_vec(self.py, values))
    }

    /// A column of pairs, as an `(n, 2)` array.
    pub fn put_pairs(&mut self, name: &str, values: Vec<[f64; 2]>) -> PyResult<()> {
        self.dict.set_item(name, pairs(self.py, values))
    }

    /// A column of anything else (a list of strings, say).
    pub fn put_any(&mut self, name: &str, value: impl IntoPyObject<'py>) -> PyResult<()> {
        self.dict.set_item(name, value)
    }

    pub fn finish(self) -> Bound<'py, PyDict> {
        self.dict
    }
}

/// `values` as an `(n, 2)` float64 array (moved, not copied again).
pub fn pairs(py: Python<'_>, values: Vec<[f64; 2]>) -> Bound<'_, PyArray2<f64>> {
    let n = values.len();
    let flat: Vec<f64> = values.into_iter().flatten().collect();
    // n × 2 numbers for shape (n, 2): the shape always fits.
    let array = Array2::from_shape_vec((n, 2), flat).unwrap_or_else(|_| Array2::zeros((0, 2)));
    PyArray2::from_owned_array(py, array)
}
