//! Bindings of the GHO observer: a streaming observer class, the batch
//! observer, and the Table 1/2 protocol. Arrays in and out as numpy.

use crate::{guarded, to_py, CoreScenario};
use numpy::{PyArray1, PyReadonlyArray1};
use pushcore::mechanics::FingerMotion;
use pushcore::observe::tables::{run_tests, TableConfig};
use pushcore::observe::{observe, DiskPolygon, Estimate, Gho, GhoConfig, ObserveSpec, ObserverModel};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;

fn model_of(name: &str) -> PyResult<ObserverModel> {
    match name {
        "frictionless" => Ok(ObserverModel::Frictionless),
        "rolling" => Ok(ObserverModel::Rolling),
        other => Err(PyValueError::new_err(format!(
            "observer.model: must be \"frictionless\" or \"rolling\", got {other:?}"
        ))),
    }
}

fn estimate_tuple(e: &Estimate) -> (f64, f64, f64, f64, f64) {
    (e.t, e.u, e.s, e.omega, e.v_t)
}

/// One GHO observer on a known edge, fed one reading at a time.
#[pyclass(module = "pushsense._core", name = "CoreGho")]
pub struct CoreGho {
    inner: Gho,
}

/// `t0` is the time of the first reading: the scenario's finger motion is
/// taken to start then.
#[pyfunction]
#[pyo3(signature = (scenario, edge, t0, u0, s, omega, v_t, model, zeta, duty, h_max, guard = true))]
#[allow(clippy::too_many_arguments)]
pub fn make_gho(
    scenario: &CoreScenario,
    edge: usize,
    t0: f64,
    u0: f64,
    s: f64,
    omega: f64,
    v_t: f64,
    model: &str,
    zeta: f64,
    duty: Option<(f64, f64)>,
    h_max: f64,
    guard: bool,
) -> PyResult<CoreGho> {
    let sc = &scenario.inner;
    let model = model_of(model)?;
    let inner = guarded(|| {
        let sys = DiskPolygon::new(&sc.finger, Arc::new(sc.object.clone()), edge, sc.support_friction, sc.gravity)?;
        let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let mut g = Gho::new(sys, GhoConfig { model, zeta, duty, h_max, guard }, motion, 0.0, u0, s, omega, v_t)?;
        g.time_offset = t0;
        Ok::<_, pushcore::Error>(g)
    })?
    .map_err(to_py)?;
    Ok(CoreGho { inner })
}

#[pymethods]
impl CoreGho {
    /// Advances to the reading `(t, u)`; returns `(t, u, s, omega, v_t)`.
    fn update(&mut self, t: f64, u: f64) -> PyResult<(f64, f64, f64, f64, f64)> {
        let g = &mut self.inner;
        let e = guarded(|| g.update(t - g.time_offset, u))?.map_err(to_py)?;
        Ok(estimate_tuple(&e.shifted(g.time_offset)))
    }

    /// Feeds many readings (GIL released); returns the estimates as arrays.
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        u: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (t, u) = (t.as_slice()?.to_vec(), u.as_slice()?.to_vec());
        if t.len() != u.len() {
            return Err(PyValueError::new_err(format!(
                "readings: t and u differ in length ({} and {})",
                t.len(),
                u.len()
            )));
        }
        let g = &mut self.inner;
        let out = py
            .detach(|| {
                guarded(|| {
                    let mut out = Vec::with_capacity(t.len());
                    for (&ti, &ui) in t.iter().zip(&u) {
                        out.push(g.update(ti - g.time_offset, ui)?.shifted(g.time_offset));
                    }
                    Ok::<_, pushcore::Error>(out)
                })
            })?
            .map_err(to_py)?;
        estimates_dict(py, &out)
    }

    fn estimate(&self) -> (f64, f64, f64, f64, f64) {
        estimate_tuple(&self.inner.estimate().shifted(self.inner.time_offset))
    }

    #[getter]
    fn correcting(&self) -> bool {
        self.inner.correcting
    }

    #[setter]
    fn set_correcting(&mut self, on: bool) {
        self.inner.correcting = on;
    }

    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = self.inner.stats;
        d.set_item("n_updates", s.n_updates)?;
        d.set_item("n_steps", s.n_steps)?;
        d.set_item("n_ill_conditioned", s.n_ill_conditioned)?;
        Ok(d)
    }
}

fn estimates_dict<'py>(py: Python<'py>, est: &[Estimate]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&Estimate) -> f64| PyArray1::from_vec(py, est.iter().map(f).collect());
    d.set_item("t", col(|e| e.t))?;
    d.set_item("u", col(|e| e.u))?;
    d.set_item("s", col(|e| e.s))?;
    d.set_item("omega", col(|e| e.omega))?;
    d.set_item("v_t", col(|e| e.v_t))?;
    Ok(d)
}

/// The batch observer (GIL released). `edge=None` searches all edges.
#[pyfunction]
#[pyo3(signature = (scenario, t, u, edge, estimate, model, zeta, duty, h_max, convergence_period, track_tol, window, parallel, guard = true, restarts = 1))]
#[allow(clippy::too_many_arguments)]
pub fn observe_readings<'py>(
    py: Python<'py>,
    scenario: &CoreScenario,
    t: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray1<'py, f64>,
    edge: Option<usize>,
    estimate: Option<(f64, f64, f64)>,
    model: &str,
    zeta: f64,
    duty: Option<(f64, f64)>,
    h_max: f64,
    convergence_period: f64,
    track_tol: f64,
    window: f64,
    parallel: bool,
    guard: bool,
    restarts: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = &scenario.inner;
    let t = t.as_slice()?.to_vec();
    let t0 = t.first().copied().unwrap_or(0.0);
    let spec = ObserveSpec {
        finger: sc.finger.clone(),
        object: Arc::new(sc.object.clone()),
        support_friction: sc.support_friction,
        gravity: sc.gravity,
        motion: FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration),
        t,
        u: u.as_slice()?.to_vec(),
        edge,
        estimate,
        cfg: GhoConfig { model: model_of(model)?, zeta, duty, h_max, guard },
        convergence_period,
        track_tol,
        window,
        parallel,
        restarts: restarts.max(1),
    };
    let out = py.detach(|| guarded(|| observe(&spec)))?.map_err(to_py)?;
    let shifted: Vec<Estimate> = out.estimates.iter().map(|e| e.shifted(t0)).collect();
    let d = estimates_dict(py, &shifted)?;
    d.set_item("edge", out.edge)?;
    d.set_item("converged", out.converged)?;
    d.set_item("n_ill_conditioned", out.n_ill_conditioned)?;
    let hyps = PyList::empty(py);
    for h in &out.hypotheses {
        let hd = PyDict::new(py);
        hd.set_item("edge", h.edge)?;
        hd.set_item("fate", h.fate.as_str())?;
        hd.set_item("tracked_for", h.tracked_for)?;
        hd.set_item("lost_at", h.lost_at.map(|x| x + t0))?;
        hd.set_item("rms", if h.rms.is_finite() { Some(h.rms) } else { None })?;
        let e = h.estimate.shifted(t0);
        hd.set_item("estimate", (e.t, e.s, e.omega, e.v_t))?;
        hyps.append(hd)?;
    }
    d.set_item("hypotheses", hyps)?;
    Ok(d)
}

/// Tests of the Table 1/2 protocol for the given seeds (GIL released).
#[pyfunction]
#[pyo3(signature = (model, a_f, unknown_edge, zeta, duty, seeds, parallel = true, guard = true, restarts = 1, rate = 100.0, noise = 0.0, bias = 0.0))]
pub fn gho_table_tests<'py>(
    py: Python<'py>,
    model: &str,
    a_f: f64,
    unknown_edge: bool,
    zeta: f64,
    duty: Option<(f64, f64)>,
    seeds: Vec<u64>,
    parallel: bool,
    guard: bool,
    restarts: usize,
    rate: f64,
    noise: f64,
    bias: f64,
) -> PyResult<Bound<'py, PyList>> {
    let cfg = TableConfig {
        model: model_of(model)?,
        a_f,
        unknown_edge,
        zeta,
        duty,
        guard,
        restarts: restarts.max(1),
        rate,
        noise,
        bias,
    };
    let res = py.detach(|| guarded(|| run_tests(&cfg, &seeds, parallel)))?.map_err(to_py)?;
    let out = PyList::empty(py);
    for r in &res {
        let d = PyDict::new(py);
        d.set_item("seed", r.seed)?;
        d.set_item("outcome", r.outcome.as_str())?;
        d.set_item("time", r.time)?;
        d.set_item("n_vertices", r.n_vertices)?;
        d.set_item("edge", r.edge)?;
        d.set_item("chosen_edge", r.chosen_edge)?;
        d.set_item("redraws", r.redraws)?;
        out.append(d)?;
    }
    Ok(out)
}
