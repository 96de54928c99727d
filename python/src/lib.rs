//! `perinet._perinet`: the compiled half of the Python package. It only converts between
//! Python and the plain Rust of [`engine`] (which holds every call into perinet), and owns how
//! a run meets the interpreter: the run goes on a thread of its own while the calling thread
//! gives up the GIL, waking every 50 ms, or at each history row, to call the progress callback
//! and to check for signals. Ctrl-C (or a callback that raises) asks the engine to stop at its
//! next history row; the engine writes what it has, and the exception then reaches Python.
//!
//! Arrays cross as `bytearray`s of native-endian f64/i64 that the Python side wraps with
//! `numpy.frombuffer`, so this crate needs no NumPy C API and builds one abi3 wheel.

mod engine;

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict, PyList, PyTuple};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

create_exception!(
    _perinet,
    SceneError,
    PyValueError,
    "A scene perinet refuses: the message names the file, the field and the allowed values, as the CLI does."
);
create_exception!(
    _perinet,
    RunError,
    PyRuntimeError,
    "A run or a file operation that failed (e.g. a run that went non-finite)."
);

fn to_py(e: engine::Error) -> PyErr {
    let msg = engine::message(&e);
    match engine::error_kind(&e) {
        engine::ErrorKind::Scene => SceneError::new_err(msg),
        engine::ErrorKind::Stopped | engine::ErrorKind::Run => RunError::new_err(msg),
    }
}

/// Errors while loading a scene are all scene errors, a missing file included.
fn scene_err(e: engine::Error) -> PyErr {
    SceneError::new_err(engine::message(&e))
}

fn f64_bytes<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyByteArray> {
    let b: Vec<u8> = v.iter().flat_map(|x| x.to_ne_bytes()).collect();
    PyByteArray::new(py, &b)
}

fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A validated perinet scene.
#[pyclass(frozen, module = "perinet._perinet")]
struct Scene {
    inner: engine::Scene,
}

#[pymethods]
impl Scene {
    /// The file the scene came from (or the name it was given).
    #[getter]
    fn path(&self) -> String {
        self.inner.path()
    }

    #[getter]
    fn title(&self) -> String {
        self.inner.title()
    }

    /// Every field of the scene, defaults filled in.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.inner.to_json())
    }

    /// The derived quantities `perinet check` prints.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = py.detach(|| engine::check(&self.inner)).map_err(to_py)?;
        json(py, &text)
    }

    /// Forces at a uniform strain: (forces as bytes, fibre ids, everything else as a dict).
    fn forces<'py>(&self, py: Python<'py>, exx: f64, eyy: f64) -> PyResult<Bound<'py, PyTuple>> {
        let f = py
            .detach(|| engine::forces(&self.inner, (exx, eyy)))
            .map_err(to_py)?;
        let fibre: Vec<i64> = f.fibre.iter().map(|&k| i64::from(k)).collect();
        let fibre_b: Vec<u8> = fibre.iter().flat_map(|x| x.to_ne_bytes()).collect();
        (
            f64_bytes(py, &f.forces),
            PyByteArray::new(py, &fibre_b),
            json(py, &f.json)?,
        )
            .into_pyobject(py)
    }

    /// Exports to LAMMPS into `out`; returns the sizes, file paths and warnings.
    #[pyo3(signature = (out, deck, strain, drop))]
    fn export_lammps<'py>(
        &self,
        py: Python<'py>,
        out: PathBuf,
        deck: String,
        strain: Option<(f64, f64)>,
        drop: Vec<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let text = py
            .detach(|| engine::export_lammps(&self.inner, &out, &deck, strain, &drop))
            .map_err(to_py)?;
        json(py, &text)
    }
}

#[pyfunction]
fn load_file(py: Python<'_>, path: PathBuf) -> PyResult<Scene> {
    let inner = py.detach(|| engine::load_file(&path)).map_err(scene_err)?;
    Ok(Scene { inner })
}

#[pyfunction]
fn load_toml(text: &str, name: PathBuf) -> PyResult<Scene> {
    let inner = engine::load_str(text, &name).map_err(scene_err)?;
    Ok(Scene { inner })
}

#[pyfunction]
fn default_scene() -> Scene {
    Scene {
        inner: engine::default_scene(),
    }
}

fn progress_dict<'py>(py: Python<'py>, p: &engine::Progress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("step", p.step)?;
    d.set_item("steps", p.steps)?;
    d.set_item("time_ns", p.time_ns)?;
    d.set_item("strain", p.strain)?;
    d.set_item("force_x_pN", p.force_x_pN)?;
    d.set_item("force_y_pN", p.force_y_pN)?;
    d.set_item("broken_bonds", p.broken_bonds)?;
    Ok(d)
}

/// Why the caller stopped a run, for `summary.json`. Ctrl-C is an interruption wherever
/// Python noticed it (between two checks, or inside the callback).
fn reason(py: Python<'_>, e: &PyErr, what: &str) -> String {
    if e.is_instance_of::<PyKeyboardInterrupt>(py) {
        return "interrupted by KeyboardInterrupt".into();
    }
    let name = e
        .get_type(py)
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an exception".into());
    format!("{what} {name}")
}

/// Runs `scene` into the folder `out`; returns (summary JSON, history columns, frames).
#[pyfunction]
#[pyo3(signature = (scene, out, threads, progress=None))]
fn run<'py>(
    py: Python<'py>,
    scene: &Scene,
    out: PathBuf,
    threads: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let stop: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
    let (tx, mut rx) = mpsc::channel::<engine::Progress>();
    // With a callback the run waits at each row until the callback has returned, so that a
    // callback that raises stops the run at that very row.
    let (ack_tx, ack_rx) = mpsc::channel::<()>();
    let wait = progress.is_some();
    let handle = {
        let (scene, out, stop) = (scene.inner.clone(), out.clone(), stop.clone());
        std::thread::Builder::new()
            .name("perinet-run".into())
            .spawn(move || {
                let mut on_row = move |p| {
                    if tx.send(p).is_ok() && wait {
                        let _ = ack_rx.recv();
                    }
                    match stop.lock().map(|s| s.clone()) {
                        Ok(Some(r)) => ControlFlow::Break(r),
                        _ => ControlFlow::Continue(()),
                    }
                };
                engine::run(&scene, &out, threads, &mut on_row)
            })
            .map_err(|e| RunError::new_err(format!("cannot start the run thread: {e}")))?
    };
    // The exception to raise once the run has wound down.
    let mut pending: Option<PyErr> = None;
    let ask_stop = |why: String| {
        if let Ok(mut s) = stop.lock() {
            s.get_or_insert(why);
        }
    };
    loop {
        let (r, msg) = py.detach(move || {
            let m = rx.recv_timeout(Duration::from_millis(50));
            (rx, m)
        });
        rx = r;
        match msg {
            Ok(p) => {
                if let (Some(cb), None) = (&progress, &pending) {
                    let called = progress_dict(py, &p).and_then(|d| cb.call1(py, (d,)));
                    if let Err(e) = called {
                        ask_stop(reason(py, &e, "stopped: the progress callback raised"));
                        pending = Some(e);
                    }
                }
                let _ = ack_tx.send(());
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        if pending.is_none() {
            if let Err(e) = py.check_signals() {
                ask_stop(reason(py, &e, "interrupted by"));
                pending = Some(e);
            }
        }
    }
    let result = py
        .detach(move || handle.join())
        .map_err(|_| RunError::new_err("the run thread panicked"))?;
    if let Some(e) = pending {
        return Err(e);
    }
    result.map_err(to_py)?;
    let o = py.detach(|| engine::read_outputs(&out)).map_err(to_py)?;
    let history = PyList::empty(py);
    for (name, col) in &o.history {
        let (kind, bytes): (&str, Vec<u8>) = match col {
            engine::Column::Int(v) => ("i", v.iter().flat_map(|x| x.to_ne_bytes()).collect()),
            engine::Column::Float(v) => ("f", v.iter().flat_map(|x| x.to_ne_bytes()).collect()),
        };
        history.append((name, kind, PyByteArray::new(py, &bytes)))?;
    }
    let frames = PyList::empty(py);
    for f in &o.frames {
        frames.append((
            f.time,
            f.step,
            f64_bytes(py, &f.positions),
            f64_bytes(py, &f.velocities),
            f64_bytes(py, &f.damage),
        ))?;
    }
    (o.summary_json, history, frames).into_pyobject(py)
}

#[pymodule]
fn _perinet(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scene>()?;
    m.add_function(wrap_pyfunction!(load_file, m)?)?;
    m.add_function(wrap_pyfunction!(load_toml, m)?)?;
    m.add_function(wrap_pyfunction!(default_scene, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("DEFAULT_SCENE_TOML", engine::default_scene_text())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
