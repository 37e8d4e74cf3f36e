//! `Fis`: a compiled fuzzy inference system (load, save, evaluate, batches, memberships).

use std::path::PathBuf;
use std::sync::Arc;

use fuzzypilot_fuzzy::{Engine, Format, Mode};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::*;

/// A compiled fuzzy inference system.
#[pyclass(module = "fuzzypilot._core", frozen)]
pub(crate) struct Fis {
    engine: Arc<Engine>,
}

pub(crate) fn format_of(path: &str) -> PyResult<Format> {
    Format::from_path(std::path::Path::new(path)).ok_or_else(|| {
        FisFileError::new_err(format!(
            "{path}: unknown format (expected .fll, .fis or .json)"
        ))
    })
}

/// A format by name (`fll`, `fis`, `json`).
pub(crate) fn format_named(format: &str) -> PyResult<Format> {
    Format::from_name(format).ok_or_else(|| {
        ParameterError::new_err(format!("format `{format}`: expected fll, fis or json"))
    })
}

#[pymethods]
impl Fis {
    /// The paper's controller.
    #[staticmethod]
    fn paper() -> Self {
        Fis {
            engine: Arc::new(fuzzypilot_sim::paper_engine()),
        }
    }

    /// Loads a .fll, .fis or .json file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| Fis::compile(fuzzypilot_fuzzy::load(&path).map_err(fis_err)?))
    }

    /// Parses text in a format (`fll`, `fis`, `json`).
    #[staticmethod]
    fn from_string(text: &str, format: &str) -> PyResult<Self> {
        guard(|| {
            let fis = fuzzypilot_fuzzy::load_str(text, format_named(format)?, "<string>")
                .map_err(fis_err)?;
            Fis::compile(fis)
        })
    }

    /// Writes the system to a file, the format by extension.
    fn save(&self, path: &str) -> PyResult<()> {
        guard(|| {
            format_of(path)?;
            fuzzypilot_fuzzy::save(self.engine.fis(), path).map_err(fis_err)
        })
    }

    /// The system as text in a format.
    fn to_string(&self, format: &str) -> PyResult<String> {
        guard(|| {
            fuzzypilot_fuzzy::to_string(self.engine.fis(), format_named(format)?).map_err(fis_err)
        })
    }

    /// Input names.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.engine
            .input_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// Output names.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.engine
            .output_names()
            .into_iter()
            .map(String::from)
            .collect()
    }

    /// The description as JSON text (variables, terms, rules).
    fn to_json(&self) -> PyResult<String> {
        guard(|| self.to_string("json"))
    }

    /// Evaluates one row given as `{input name: value}`; returns `{output name: value}`.
    /// `mode` is `exact` (resolution-free) or `fuzzylite` (fuzzylite's sampling).
    #[pyo3(signature = (inputs, mode="exact"))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        inputs: &Bound<'py, PyDict>,
        mode: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let mode = Mode::parse(mode).map_err(|e| ParameterError::new_err(e.to_string()))?;
            let x = self.row(inputs)?;
            let mut ws = self.engine.workspace();
            let mut out = vec![0.0; self.engine.n_outputs()];
            self.engine.process_mode(&x, &mut ws, &mut out, mode);
            let d = PyDict::new(py);
            for (n, v) in self.engine.output_names().iter().zip(out) {
                d.set_item(n, v)?;
            }
            Ok(d)
        })
    }

    /// Activation degree of every rule for one row.
    fn rule_activations(&self, inputs: &Bound<'_, PyDict>) -> PyResult<Vec<f64>> {
        guard(|| {
            let x = self.row(inputs)?;
            let mut ws = self.engine.workspace();
            let mut out = vec![0.0; self.engine.n_outputs()];
            self.engine.process(&x, &mut ws, &mut out);
            Ok(ws.rule_activations().to_vec())
        })
    }

    /// Rule texts in order.
    #[getter]
    fn rules(&self) -> Vec<String> {
        self.engine
            .fis()
            .rule_blocks
            .iter()
            .flat_map(|b| b.rules.clone())
            .collect()
    }

    /// Evaluates an `(n, inputs)` float64 array into an `(n, outputs)` array, without the GIL.
    /// `mode` as for `evaluate`.
    #[pyo3(signature = (x, mode="exact"))]
    fn evaluate_batch<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        mode: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let mode = Mode::parse(mode).map_err(|e| ParameterError::new_err(e.to_string()))?;
            let shape = x.shape();
            let (n, ni) = (shape[0], shape[1]);
            if ni != self.engine.n_inputs() {
                return Err(ParameterError::new_err(format!(
                    "expected an array with {} columns (inputs {}), got {ni}",
                    self.engine.n_inputs(),
                    self.engine.input_names().join(", ")
                )));
            }
            let data: Vec<f64> = x.as_array().iter().copied().collect();
            let engine = self.engine.clone();
            let no = engine.n_outputs();
            let out = py
                .detach(move || {
                    let mut out = vec![0.0; n * no];
                    let mut ws = engine.workspace();
                    engine
                        .evaluate_batch_mode(&data, &mut ws, &mut out, mode)
                        .map(|_| out)
                })
                .map_err(fis_err)?;
            Ok(numpy::ndarray::Array2::from_shape_vec((n, no), out)
                .expect("shape matches")
                .into_pyarray(py))
        })
    }

    /// Membership of every `x` in term `term` of variable `variable`.
    fn membership<'py>(
        &self,
        py: Python<'py>,
        variable: &str,
        term: &str,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let fis = self.engine.fis();
            let terms = fis
                .inputs
                .iter()
                .find(|v| v.name == variable)
                .map(|v| &v.terms)
                .or_else(|| {
                    fis.outputs
                        .iter()
                        .find(|v| v.name == variable)
                        .map(|v| &v.terms)
                })
                .ok_or_else(|| ParameterError::new_err(format!("no variable `{variable}`")))?;
            let t = terms.iter().find(|t| t.name == term).ok_or_else(|| {
                ParameterError::new_err(format!("variable `{variable}` has no term `{term}`"))
            })?;
            Ok(x.as_array()
                .iter()
                .map(|v| t.membership(*v, &[]))
                .collect::<Vec<_>>()
                .into_pyarray(py))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Fis({:?}, inputs={:?}, outputs={:?}, rules={})",
            self.engine.fis().name,
            self.engine.input_names(),
            self.engine.output_names(),
            self.engine.n_rules()
        )
    }
}

impl Fis {
    /// Compiles a description.
    fn compile(fis: fuzzypilot_fuzzy::Fis) -> PyResult<Self> {
        Ok(Fis {
            engine: Arc::new(Engine::new(fis).map_err(fis_err)?),
        })
    }

    /// The input vector of a `{name: value}` dict; unknown, missing and non-numeric inputs named.
    fn row(&self, inputs: &Bound<'_, PyDict>) -> PyResult<Vec<f64>> {
        let names = self.engine.input_names();
        for k in inputs.keys() {
            let k: String = k.extract()?;
            if !names.contains(&k.as_str()) {
                return Err(ParameterError::new_err(format!(
                    "`{k}` is not an input (inputs: {})",
                    names.join(", ")
                )));
            }
        }
        let x = names
            .iter()
            .map(|n| match inputs.get_item(n)? {
                Some(v) => v
                    .extract::<f64>()
                    .map_err(|_| ParameterError::new_err(format!("input `{n}` must be a number"))),
                None => Err(ParameterError::new_err(format!("missing input `{n}`"))),
            })
            .collect::<PyResult<Vec<f64>>>()?;
        Ok(x)
    }
}
