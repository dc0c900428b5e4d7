//! `vigil.sweep`: `vigil sweep` from Python, a study's runs on a worker
//! thread (Ctrl-C stops it, see [`crate::signals`]), and runs.csv handed
//! back as a dict of NumPy arrays (numbers as float64, the rest as str), or
//! a pandas DataFrame when pandas is installed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use vigil::cli::sweep_workers::ControllerSpec;

use crate::errors::{guarded, run_error, world_error};
use crate::signals::on_worker_watching_signals;

/// `vigil sweep`: runs.csv as a dict of NumPy arrays (a DataFrame with
/// pandas); with `controller`, every run driven by it on `jobs` worker
/// processes (`vigil sweep --controller`).
#[pyfunction]
#[pyo3(signature = (study, out = None, jobs = None, controller = None, resume = false, shard = None))]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    study: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    controller: Option<Py<PyAny>>,
    resume: bool,
    shard: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let temp = match &out {
        Some(_) => None,
        None => Some(tempfile::Builder::new().prefix("vigil-sweep").tempdir().map_err(|e| run_error(e.to_string()))?),
    };
    let dir = out.clone().unwrap_or_else(|| temp.as_ref().map(|t| t.path().to_owned()).unwrap_or_default());
    // Study files name their base relative to themselves: loaded first, so
    // that a bad study is a WorldError like a bad world.
    vigil::study::load(&study).map_err(|e| world_error(py, &e))?;
    // A controller reaches the workers by name or as a pickle (kept in a
    // folder that lives as long as the sweep).
    let pickles =
        tempfile::Builder::new().prefix("vigil-controller").tempdir().map_err(|e| run_error(e.to_string()))?;
    let controller = match controller {
        None => None,
        Some(c) => {
            let folder = pickles.path().display().to_string();
            let (spec, identity): (String, String) =
                py.import("vigil.worker")?.call_method1("spec_for", (c, folder))?.extract()?;
            let sys = py.import("sys")?;
            let python: PathBuf = sys.getattr("executable")?.extract()?;
            let path: Vec<String> = sys.getattr("path")?.extract()?;
            let joined = std::env::join_paths(path.iter().filter(|p| !p.is_empty()))
                .map_err(|e| run_error(e.to_string()))?
                .to_string_lossy()
                .into_owned();
            Some(ControllerSpec { spec, identity, python, env: vec![("PYTHONPATH".to_owned(), joined)] })
        }
    };
    let args = vigil::cli::sweep::SweepArgs {
        study: study.clone(),
        out: dir.clone(),
        jobs,
        shard,
        resume,
        quiet: true,
        strict: false,
        controller,
    };
    // On a worker, Ctrl-C raising the sweep's stop flag (not the CLI's
    // signal handlers, see `crate::signals`): runs in flight end at their
    // next check, the journal keeps what finished, and KeyboardInterrupt
    // follows.
    let (result, interrupted) = on_worker_watching_signals(py, |stop| vigil::cli::sweep::sweep_until(&args, stop));
    if let Some(e) = interrupted {
        return Err(e);
    }
    py.check_signals()?;
    match result {
        Ok(Ok(_)) => {}
        Ok(Err(vigil::cli::CliError::Input(m))) => return Err(PyValueError::new_err(m)),
        Ok(Err(e)) => return Err(run_error(format!("{e:?}"))),
        Err(m) => return Err(run_error(m)),
    }
    if args.shard.is_some() {
        // A shard writes its journal only (`vigil sweep merge` joins them).
        return Ok(py.None().into_bound(py));
    }
    guarded(|| read_runs(py, &dir.join("runs.csv")))
}

/// runs.csv as a dict of arrays (numbers as float64, the rest as str), or a
/// DataFrame when pandas is installed.
fn read_runs<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyAny>> {
    let text = std::fs::read_to_string(path).map_err(|e| run_error(format!("cannot read {}: {e}", path.display())))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap_or("").split(',').map(str::to_owned).collect();
    let mut cols: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for line in lines {
        for (k, cell) in split_csv(line).into_iter().enumerate() {
            cols.entry(k).or_default().push(cell);
        }
    }
    let d = PyDict::new(py);
    for (k, name) in header.iter().enumerate() {
        let cells = cols.remove(&k).unwrap_or_default();
        let numbers: Option<Vec<f64>> =
            cells.iter().map(|c| if c.is_empty() { Some(f64::NAN) } else { c.parse().ok() }).collect();
        match numbers {
            Some(v) => d.set_item(name, v.into_pyarray(py))?,
            None => d.set_item(name, py.import("numpy")?.call_method1("asarray", (PyList::new(py, cells)?,))?)?,
        }
    }
    match py.import("pandas") {
        Ok(pandas) => pandas.call_method1("DataFrame", (d,)),
        Err(_) => Ok(d.into_any()),
    }
}

/// One CSV line's cells (quoted cells may hold commas and "").
fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cell)),
            (c, _) => cell.push(c),
        }
    }
    out.push(cell);
    out
}
