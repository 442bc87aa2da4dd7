//! Bindings of the kinematics: `_core.Robot`, one class for both robots (the Python
//! wrappers `prp3.SpatialPRP3` and `prp3.PlanarPRP3` build it with `spatial(...)` or
//! `planar(...)`). Every array method takes C-contiguous (N, 3) float64 input.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::arrays::{matrix, slice1, vector};
use super::errors::{run, SignalCheck};
use crate::kinematics::{
    batch, AssemblyMode, Branch, Kinematics, Limits, PlanarParams, PlanarPrp3, SpatialParams,
    SpatialPrp3, Transmission,
};

/// The core's name of a pose argument against the Python method's.
const POSITION: &[(&str, &str)] = &[("pose", "position")];
const RATES: &[(&str, &str)] = &[
    ("pose", "position"),
    ("pose_dot", "velocity"),
    ("pose_ddot", "acceleration"),
];

/// `work`'s errors named as the Python caller typed them.
fn named<T>(names: &[(&str, &str)], work: impl FnOnce() -> crate::Result<T>) -> crate::Result<T> {
    work().map_err(|e| e.renamed(names))
}

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Arr2<'py> = Bound<'py, PyArray2<f64>>;

#[derive(Clone)]
enum Model {
    Spatial(SpatialPrp3),
    Planar(Box<PlanarPrp3>),
}

/// A 3-PRP robot of either kind (see `prp3.kinematics`).
#[pyclass(name = "Robot", module = "prp3._core", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    model: Model,
}

impl PyRobot {
    fn kin(&self) -> &dyn Kinematics {
        match &self.model {
            Model::Spatial(r) => r,
            Model::Planar(r) => r.as_ref(),
        }
    }
}

fn rows2<'a>(a: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (N, 3), got {shape:?}"
        )));
    }
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))
}

fn limits(stroke: [[f64; 2]; 3], min_serial: f64, min_parallel: f64) -> Limits {
    Limits {
        stroke,
        min_serial,
        min_parallel,
    }
}

#[pymethods]
impl PyRobot {
    /// The spatial translational 3-PRP (lengths mm, angles deg).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn spatial(
        py: Python<'_>,
        rail_radius: f64,
        link_length: f64,
        platform_radius: f64,
        leg_angles_deg: [f64; 3],
        branch: &str,
        stroke: [[f64; 2]; 3],
        min_serial: f64,
        min_parallel: f64,
        transmission_deg_per_mm: f64,
    ) -> PyResult<Self> {
        let branch = run(py, || Branch::from_name(branch))?;
        let params = SpatialParams {
            rail_radius,
            link_length,
            platform_radius,
            leg_angles_deg,
            branch,
            limits: limits(stroke, min_serial, min_parallel),
            transmission: Transmission {
                deg_per_mm: transmission_deg_per_mm,
            },
        };
        run(py, || SpatialPrp3::new(params)).map(|r| PyRobot {
            model: Model::Spatial(r),
        })
    }

    /// The planar 3-PRP (lengths mm, angles deg).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn planar(
        py: Python<'_>,
        rail_points: [[f64; 2]; 3],
        rail_angles_deg: [f64; 3],
        slot_points: [[f64; 2]; 3],
        slot_angles_deg: [f64; 3],
        length_scale: f64,
        mode: &str,
        stroke: [[f64; 2]; 3],
        min_serial: f64,
        min_parallel: f64,
        transmission_deg_per_mm: f64,
    ) -> PyResult<Self> {
        let mode = run(py, || AssemblyMode::from_name(mode))?;
        let params = PlanarParams {
            rail_points,
            rail_angles_deg,
            slot_points,
            slot_angles_deg,
            length_scale,
            mode,
            limits: limits(stroke, min_serial, min_parallel),
            transmission: Transmission {
                deg_per_mm: transmission_deg_per_mm,
            },
        };
        run(py, || PlanarPrp3::new(params)).map(|r| PyRobot {
            model: Model::Planar(Box::new(r)),
        })
    }

    /// `"spatial"` or `"planar"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.model {
            Model::Spatial(_) => "spatial",
            Model::Planar(_) => "planar",
        }
    }

    /// The constructor's arguments as a dict (rebuilds the robot; used for pickling).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let lim = match &self.model {
            Model::Spatial(r) => {
                let p = r.params();
                d.set_item("rail_radius", p.rail_radius)?;
                d.set_item("link_length", p.link_length)?;
                d.set_item("platform_radius", p.platform_radius)?;
                d.set_item("leg_angles_deg", p.leg_angles_deg)?;
                d.set_item("branch", p.branch.name())?;
                (p.limits, p.transmission)
            }
            Model::Planar(r) => {
                let p = r.params();
                d.set_item("rail_points", p.rail_points)?;
                d.set_item("rail_angles_deg", p.rail_angles_deg)?;
                d.set_item("slot_points", p.slot_points)?;
                d.set_item("slot_angles_deg", p.slot_angles_deg)?;
                d.set_item("length_scale", p.length_scale)?;
                d.set_item("mode", p.mode.name())?;
                (p.limits, p.transmission)
            }
        };
        d.set_item("stroke", lim.0.stroke)?;
        d.set_item("min_serial", lim.0.min_serial)?;
        d.set_item("min_parallel", lim.0.min_parallel)?;
        d.set_item("transmission_deg_per_mm", lim.1.deg_per_mm)?;
        Ok(d)
    }

    /// Motor degrees per mm of joint travel.
    #[getter]
    fn transmission_deg_per_mm(&self) -> f64 {
        self.kin().transmission().deg_per_mm
    }

    /// Names and units of the pose coordinates.
    #[getter]
    fn pose_labels(&self) -> [&'static str; 3] {
        self.kin().pose_labels()
    }

    /// Inverse kinematics: (N, 3) poses → (N, 3) joint values, mm.
    fn inverse<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Arr2<'py>> {
        let pose = rows2(&pose, "position")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let q = run(py, || {
            named(POSITION, || {
                let mut q = vec![0.0; pose.len()];
                batch::inverse(k, pose, &mut q, &check)?;
                Ok(q)
            })
        })?;
        matrix(py, q, 3)
    }

    /// Forward kinematics: (N, 3) joint values → (assembled, other) poses, each (N, 3).
    fn forward_solutions<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Arr2<'py>, Arr2<'py>)> {
        let q = rows2(&q, "q")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let (a, o) = run(py, || {
            let (mut a, mut o) = (vec![0.0; q.len()], vec![0.0; q.len()]);
            batch::forward(k, q, &mut a, &mut o, &check)?;
            Ok((a, o))
        })?;
        Ok((matrix(py, a, 3)?, matrix(py, o, 3)?))
    }

    /// Jacobians ∂q/∂pose, (N, 9) row-major (reshape to (N, 3, 3)).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Arr2<'py>> {
        let pose = rows2(&pose, "position")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let j = run(py, || {
            named(POSITION, || {
                let mut j = vec![0.0; 3 * pose.len()];
                batch::map_rows(pose, &mut j, 9, &check, "pose", |p, o| {
                    let m = k.jacobian(p)?;
                    for r in 0..3 {
                        o[3 * r..3 * r + 3].copy_from_slice(&m[r]);
                    }
                    Ok(())
                })?;
                Ok(j)
            })
        })?;
        matrix(py, j, 9)
    }

    /// Constraint Jacobians: J_x (N, 9) row-major and the diagonal of J_q (N, 3).
    fn constraint_jacobians<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Arr2<'py>, Arr2<'py>)> {
        let pose = rows2(&pose, "position")?;
        let model = &self.model;
        let check = SignalCheck::new();
        let (jx, jq) = run(py, || {
            named(POSITION, || {
                let mut both = vec![0.0; 4 * pose.len()];
                batch::map_rows(pose, &mut both, 12, &check, "pose", |p, o| {
                    let (jx, jq) = match model {
                        Model::Spatial(r) => r.constraint_jacobians(p)?,
                        Model::Planar(r) => r.constraint_jacobians(p)?,
                    };
                    for r in 0..3 {
                        o[3 * r..3 * r + 3].copy_from_slice(&jx[r]);
                    }
                    o[9..12].copy_from_slice(&jq);
                    Ok(())
                })?;
                let mut jx = Vec::with_capacity(3 * pose.len());
                let mut jq = Vec::with_capacity(pose.len());
                for row in both.chunks_exact(12) {
                    jx.extend_from_slice(&row[..9]);
                    jq.extend_from_slice(&row[9..]);
                }
                Ok((jx, jq))
            })
        })?;
        Ok((matrix(py, jx, 9)?, matrix(py, jq, 3)?))
    }

    /// Condition numbers (N,) of the Jacobians.
    fn condition<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Arr1<'py>> {
        let pose = rows2(&pose, "position")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let c = run(py, || {
            named(POSITION, || {
                let mut c = vec![0.0; pose.len() / 3];
                batch::map_rows(pose, &mut c, 1, &check, "pose", |p, o| {
                    o[0] = k.condition(p)?;
                    Ok(())
                })?;
                Ok(c)
            })
        })?;
        Ok(vector(py, c))
    }

    /// Serial and parallel singularity measures, each (N,).
    fn singularity<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Arr1<'py>, Arr1<'py>)> {
        let pose = rows2(&pose, "position")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let (s, p) = run(py, || {
            named(POSITION, || {
                let mut both = vec![0.0; 2 * pose.len() / 3];
                batch::map_rows(pose, &mut both, 2, &check, "pose", |p, o| {
                    let s = k.singularity(p)?;
                    o[0] = s.serial;
                    o[1] = s.parallel;
                    Ok(())
                })?;
                let s = both.iter().step_by(2).copied().collect::<Vec<_>>();
                let p = both.iter().skip(1).step_by(2).copied().collect::<Vec<_>>();
                Ok((s, p))
            })
        })?;
        Ok((vector(py, s), vector(py, p)))
    }

    /// Reachability (1/0), condition, serial and parallel measures per pose, (N, 4);
    /// never raises for an unreachable pose (NaN there).
    fn survey<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Arr2<'py>> {
        let pose = rows2(&pose, "position")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let out = run(py, || {
            let mut out = vec![0.0; 4 * pose.len() / 3];
            batch::survey(k, pose, &mut out, &check)?;
            Ok(out)
        })?;
        matrix(py, out, 4)
    }

    /// q, q̇, q̈ (each (N, 3): mm, mm/s, mm/s²) from poses and their derivatives; `t`
    /// (N,) s or None names the time of a failing sample.
    #[pyo3(signature = (t, pose, pose_dot, pose_ddot))]
    fn joint_rates<'py>(
        &self,
        py: Python<'py>,
        t: Option<PyReadonlyArray1<'py, f64>>,
        pose: PyReadonlyArray2<'py, f64>,
        pose_dot: PyReadonlyArray2<'py, f64>,
        pose_ddot: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr2<'py>)> {
        let t = match &t {
            Some(t) => Some(slice1(t, "t")?),
            None => None,
        };
        let pose = rows2(&pose, "position")?;
        let pd = rows2(&pose_dot, "velocity")?;
        let pdd = rows2(&pose_ddot, "acceleration")?;
        let k = self.kin();
        let check = SignalCheck::new();
        let (q, qd, qdd) = run(py, || {
            named(RATES, || {
                let n = pose.len();
                let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                batch::joint_rates(k, t, pose, pd, pdd, &mut q, &mut qd, &mut qdd, &check)?;
                Ok((q, qd, qdd))
            })
        })?;
        Ok((matrix(py, q, 3)?, matrix(py, qd, 3)?, matrix(py, qdd, 3)?))
    }

    fn __repr__(&self) -> String {
        match &self.model {
            Model::Spatial(r) => format!("Robot.spatial({:?})", r.params()),
            Model::Planar(r) => format!("Robot.planar({:?})", r.params()),
        }
    }
}

/// The paper's robot (section 2.1).
#[pyfunction]
fn paper_robot(py: Python<'_>) -> PyResult<PyRobot> {
    run(py, crate::paper::robot).map(|r| PyRobot {
        model: Model::Spatial(r),
    })
}

/// The planar 3-PRP preset.
#[pyfunction]
fn paper_planar_robot(py: Python<'_>) -> PyResult<PyRobot> {
    run(py, crate::paper::planar_robot).map(|r| PyRobot {
        model: Model::Planar(Box::new(r)),
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_function(wrap_pyfunction!(paper_robot, m)?)?;
    m.add_function(wrap_pyfunction!(paper_planar_robot, m)?)?;
    Ok(())
}
