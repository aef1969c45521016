//! Bindings of the GHO observer: the batch observer and a streaming class,
//! both taking the problem as a mapping that the core parses
//! (`pushcore::observe::problem`), the defaults of both observers, and the
//! Table 1/2 protocol. Arrays out as numpy; the GIL released around the work.

use crate::convert::to_value;
use crate::errors::{caught, detached, to_py};
use numpy::{PyArray1, PyReadonlyArray1};
use pushcore::locate;
use pushcore::observe::problem::{self as defaults, ObserveProblem};
use pushcore::observe::tables::{run_tests, TableConfig};
use pushcore::observe::{Estimate, FollowStream, ObjectState, ObserveOutput, ObserverModel};
use pushcore::simulate::Feature;
use pushcore::Error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `(t, u, s, omega, v_t, x, y, theta, vx, vy)`: the estimate and the
/// object's world pose and velocity.
type EstimateTuple = (f64, f64, f64, f64, f64, f64, f64, f64, f64, f64);

fn estimate_tuple(e: &Estimate, o: &ObjectState) -> EstimateTuple {
    (e.t, e.u, e.s, e.omega, e.v_t, o.x, o.y, o.theta, o.vx, o.vy)
}

fn estimates_dict<'py>(py: Python<'py>, est: &[Estimate], states: &[ObjectState]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&Estimate) -> f64| PyArray1::from_vec(py, est.iter().map(f).collect());
    d.set_item("t", col(|e| e.t))?;
    d.set_item("u", col(|e| e.u))?;
    d.set_item("s", col(|e| e.s))?;
    d.set_item("omega", col(|e| e.omega))?;
    d.set_item("v_t", col(|e| e.v_t))?;
    let scol = |f: fn(&ObjectState) -> f64| PyArray1::from_vec(py, states.iter().map(f).collect());
    d.set_item("x", scol(|o| o.x))?;
    d.set_item("y", scol(|o| o.y))?;
    d.set_item("theta", scol(|o| o.theta))?;
    d.set_item("vx", scol(|o| o.vx))?;
    d.set_item("vy", scol(|o| o.vy))?;
    Ok(d)
}

/// The options in force for `p`, as the problem's `observer` would give them.
fn options_dict<'py>(py: Python<'py>, p: &ObserveProblem) -> PyResult<Bound<'py, PyDict>> {
    let s = &p.spec;
    let d = PyDict::new(py);
    d.set_item("model", s.cfg.model.as_str())?;
    d.set_item("zeta", s.cfg.zeta)?;
    d.set_item("duty_cycle", s.cfg.duty)?;
    d.set_item("h_max", s.cfg.h_max)?;
    d.set_item("convergence_period", s.convergence_period)?;
    d.set_item("track_tol", s.track_tol)?;
    d.set_item("window", s.window)?;
    d.set_item("parallel", s.parallel)?;
    d.set_item("restarts", s.restarts)?;
    d.set_item("guard", s.cfg.guard)?;
    d.set_item("measurement", s.output.measurement.name())?;
    Ok(d)
}

/// The one conversion of a batch result: estimates as arrays, the final
/// edge, `converged`, `status` (0 converged, 1 not) and `message`, every
/// hypothesis, the readings used and the options in force.
fn observed_dict<'py>(py: Python<'py>, p: &ObserveProblem, out: &ObserveOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = estimates_dict(py, &out.estimates, &out.states)?;
    d.set_item("edge", out.edge)?;
    // The feature in contact at each estimate (corners and lost contact
    // followed by the simulator's model).
    let fcol = |f: &dyn Fn(&Feature) -> i64| PyArray1::from_vec(py, out.features.iter().map(f).collect());
    // (-1 on an ellipse, as in a simulated trajectory)
    let polygon = matches!(p.spec.object.shape, pushcore::geometry::ObjectShape::Polygon(_));
    d.set_item("edges", fcol(&|f| f.edge_index(polygon)))?;
    d.set_item("vertices", fcol(&|f| f.vertex_index()))?;
    d.set_item("features", out.features.iter().map(|f| f.as_str()).collect::<Vec<_>>())?;
    d.set_item("converged", out.converged)?;
    d.set_item("status", if out.converged { 0 } else { 1 })?;
    d.set_item("message", out.message(&p.spec))?;
    d.set_item("n_ill_conditioned", out.n_ill_conditioned)?;
    d.set_item("n_steps", out.n_steps)?;
    let hyps = PyList::empty(py);
    for h in &out.hypotheses {
        let hd = PyDict::new(py);
        hd.set_item("edge", h.edge)?;
        hd.set_item("fate", h.fate.as_str())?;
        hd.set_item("tracked_for", h.tracked_for)?;
        hd.set_item("lost_at", h.lost_at)?;
        hd.set_item("rms", if h.rms.is_finite() { Some(h.rms) } else { None })?;
        let e = h.estimate;
        hd.set_item("estimate", (e.t, e.s, e.omega, e.v_t))?;
        hyps.append(hd)?;
    }
    d.set_item("hypotheses", hyps)?;
    d.set_item("model", p.spec.cfg.model.as_str())?;
    d.set_item("readings_t", PyArray1::from_slice(py, p.spec.readings.t()))?;
    d.set_item("readings_u", PyArray1::from_slice(py, p.spec.readings.u()))?;
    d.set_item("options", options_dict(py, p)?)?;
    Ok(d)
}

/// The batch observer over an observe problem (a mapping), the contact edge
/// searched for when the problem does not give it (GIL released).
#[pyfunction]
fn observe<'py>(py: Python<'py>, problem: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let v = to_value(problem, "")?;
    let (p, out) = detached(py, || {
        let p = ObserveProblem::from_value(&v)?;
        let out = p.observe()?;
        Ok::<_, Error>((p, out))
    })?;
    observed_dict(py, &p, &out)
}

/// The GHO observer on a known edge, fed one reading at a time, in the
/// readings' own time (the core keeps the time origin); with `follow` it
/// hands over at corners ([`FollowStream`]).
#[pyclass(module = "pushsense._core", name = "GhoStream")]
pub struct GhoStream {
    inner: FollowStream,
}

/// `(feature, edge, vertex)` of a streamed estimate (-1 where none).
fn feature_tuple(f: Feature) -> (&'static str, i64, i64) {
    let (e, v) = match f {
        Feature::Edge(e) | Feature::Flush(e) => (e as i64, -1),
        Feature::Vertex(k) => (-1, k as i64),
        Feature::None => (-1, -1),
    };
    (f.as_str(), e, v)
}

#[pymethods]
impl GhoStream {
    /// `problem` as for `observe` (readings optional); `edge` overrides
    /// `contact.edge`; `t0, u0` the first reading (else the first of
    /// `readings`); `follow`: hand over at corners.
    #[new]
    #[pyo3(signature = (problem, edge = None, t0 = None, u0 = None, follow = true))]
    fn new(
        problem: &Bound<'_, PyAny>,
        edge: Option<&Bound<'_, PyAny>>,
        t0: Option<f64>,
        u0: Option<f64>,
        follow: bool,
    ) -> PyResult<GhoStream> {
        let v = to_value(problem, "")?;
        let edge = edge.map(|e| to_value(e, "contact.edge")).transpose()?;
        let mut inner = caught(|| ObserveProblem::for_stream(&v, edge.as_ref(), t0, u0)?.follow_stream())?;
        inner.follow = follow;
        Ok(GhoStream { inner })
    }

    /// Advances to the reading `(t, u)`; returns `(t, u, s, omega, v_t, x,
    /// y, theta, vx, vy)`.
    fn update(&mut self, t: f64, u: f64) -> PyResult<EstimateTuple> {
        let g = &mut self.inner;
        let e = caught(|| g.feed(t, u))?;
        Ok(estimate_tuple(&e.estimate, &e.state))
    }

    /// Feeds many readings (GIL released); returns the estimates as arrays,
    /// with the feature in contact at each.
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        u: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (t, u) = (t.as_slice()?.to_vec(), u.as_slice()?.to_vec());
        if t.len() != u.len() {
            return Err(to_py(Error::invalid(
                "readings.u",
                format!("has {} entries, readings.t has {}", u.len(), t.len()),
            )));
        }
        let g = &mut self.inner;
        let out =
            detached(py, || t.iter().zip(&u).map(|(&ti, &ui)| g.feed(ti, ui)).collect::<Result<Vec<_>, Error>>())?;
        let est: Vec<Estimate> = out.iter().map(|e| e.estimate).collect();
        let states: Vec<ObjectState> = out.iter().map(|e| e.state).collect();
        let d = estimates_dict(py, &est, &states)?;
        let feats: Vec<_> = out.iter().map(|e| feature_tuple(e.feature)).collect();
        d.set_item("feature", feats.iter().map(|f| f.0).collect::<Vec<_>>())?;
        d.set_item("edge", PyArray1::from_vec(py, feats.iter().map(|f| f.1).collect()))?;
        d.set_item("vertex", PyArray1::from_vec(py, feats.iter().map(|f| f.2).collect()))?;
        Ok(d)
    }

    /// The estimate now, as [`GhoStream::update`] gives it.
    fn estimate(&self) -> EstimateTuple {
        let e = self.inner.current();
        estimate_tuple(&e.estimate, &e.state)
    }

    /// `(feature, edge, vertex)` in contact now.
    fn feature(&self) -> (&'static str, i64, i64) {
        feature_tuple(self.inner.current().feature)
    }

    #[getter]
    fn correcting(&self) -> bool {
        self.inner.correcting()
    }

    #[setter]
    fn set_correcting(&mut self, on: bool) {
        self.inner.set_correcting(on);
    }

    /// The edge in contact now (-1 off an edge).
    #[getter]
    fn edge(&self) -> i64 {
        self.inner.edge().map_or(-1, |e| e as i64)
    }

    /// The model observed ("frictionless" or "rolling").
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model().as_str()
    }

    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let (n_steps, n_ill) = self.inner.counts();
        d.set_item("n_updates", self.inner.n_updates)?;
        d.set_item("n_steps", n_steps)?;
        d.set_item("n_ill_conditioned", n_ill)?;
        d.set_item("hand_overs", self.inner.hand_overs)?;
        Ok(d)
    }
}

/// Tests of the Table 1/2 protocol for the given seeds (GIL released).
#[pyfunction]
#[pyo3(signature = (model, a_f, unknown_edge, zeta, duty, seeds, parallel = true, guard = true, restarts = Some(1), rate = 100.0, noise = 0.0, bias = 0.0, radii = None, all_pushes = false))]
#[allow(clippy::too_many_arguments)]
fn gho_table_tests<'py>(
    py: Python<'py>,
    model: &str,
    a_f: f64,
    unknown_edge: bool,
    zeta: f64,
    duty: Option<(f64, f64)>,
    seeds: Vec<u64>,
    parallel: bool,
    guard: bool,
    restarts: Option<usize>,
    rate: f64,
    noise: f64,
    bias: f64,
    radii: Option<(f64, f64)>,
    all_pushes: bool,
) -> PyResult<Bound<'py, PyList>> {
    let model = ObserverModel::from_name(model).ok_or_else(|| {
        to_py(Error::invalid("model", format!("must be \"frictionless\" or \"rolling\", got {model:?}")))
    })?;
    let restarts = restarts.map(|k| k.max(1));
    let cfg =
        TableConfig { model, a_f, unknown_edge, zeta, duty, guard, restarts, rate, noise, bias, radii, all_pushes };
    let res = detached(py, || run_tests(&cfg, &seeds, parallel))?;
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
        d.set_item("edge_length", r.edge_length)?;
        d.set_item("corner_time", r.corner_time)?;
        out.append(d)?;
    }
    Ok(out)
}

/// `OBSERVE_DEFAULTS`: every default of an observe problem (the options'
/// and the rules' constants), from the core's one definition of each.
fn observe_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("model", py.None())?;
    d.set_item("measurement", py.None())?;
    d.set_item("zeta", defaults::ZETA)?;
    d.set_item("noisy_zeta", defaults::NOISY_ZETA)?;
    d.set_item("duty_cycle", py.None())?;
    d.set_item("paper_duty", defaults::PAPER_DUTY)?;
    d.set_item("h_max", defaults::H_MAX)?;
    d.set_item("convergence_period", defaults::CONVERGENCE_PERIOD)?;
    d.set_item("track_tol", defaults::TRACK_TOL)?;
    d.set_item("noise_track_factor", defaults::NOISE_TRACK_FACTOR)?;
    d.set_item("window", defaults::WINDOW)?;
    d.set_item("parallel", defaults::PARALLEL)?;
    d.set_item("restarts", defaults::RESTARTS)?;
    d.set_item("bank_spacing", defaults::BANK_SPACING)?;
    d.set_item("bank_min", defaults::BANK_MIN)?;
    d.set_item("bank_max", defaults::BANK_MAX)?;
    d.set_item("bank_prune", defaults::BANK_PRUNE)?;
    d.set_item("bank_keep", defaults::BANK_KEEP)?;
    d.set_item("guard", defaults::GUARD)?;
    d.set_item("stream_horizon", defaults::STREAM_HORIZON)?;
    Ok(d)
}

/// `LOCATE_DEFAULTS`: the initial-pose observer's defaults.
fn locate_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    use pushcore::locate::problem as lp;
    let o = locate::Options::default();
    let d = PyDict::new(py);
    d.set_item("tolerance", lp::DEFAULT_TOLERANCE)?;
    d.set_item("pose_tolerance", lp::DEFAULT_POSE_TOLERANCE)?;
    d.set_item("max_iterations", lp::DEFAULT_MAX_ITERATIONS)?;
    d.set_item("guesses_per_edge", lp::DEFAULT_GUESSES_PER_EDGE)?;
    d.set_item("guesses_on_ellipse", lp::DEFAULT_GUESSES_ON_ELLIPSE)?;
    d.set_item("noise", o.noise)?;
    d.set_item("parallel", o.parallel)?;
    Ok(d)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<GhoStream>()?;
    m.add_function(wrap_pyfunction!(observe, m)?)?;
    m.add_function(wrap_pyfunction!(gho_table_tests, m)?)?;
    m.add("OBSERVE_DEFAULTS", observe_defaults(m.py())?)?;
    m.add("OBSERVE_OPTIONS", defaults::OPTION_KEYS.to_vec())?;
    m.add("LOCATE_DEFAULTS", locate_defaults(m.py())?)?;
    Ok(())
}
