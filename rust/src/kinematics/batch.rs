//! Batch calls for long requests: chunked so a [`Cancel`] is polled every
//! [`CHUNK`] samples, with the failing sample's global index (and time) in the error.

use super::{at_sample, put, row, Kinematics, Singularity};
use crate::error::{Error, Result};
use crate::interrupt::Cancel;

/// Samples between two polls of the cancel flag (about a millisecond of work).
pub const CHUNK: usize = 1 << 16;

fn rows_of(name: &str, len: usize) -> Result<usize> {
    if len % 3 != 0 {
        return Err(Error::invalid(
            name,
            format!("{len} values"),
            "a multiple of 3: (N, 3) row-major",
        ));
    }
    crate::error::sample_count(name, len / 3)
}

/// [`Kinematics::inverse_rows`] over `pose` (N×3) into `q`, polling `cancel`.
pub fn inverse<K: Kinematics + ?Sized>(
    k: &K,
    pose: &[f64],
    q: &mut [f64],
    cancel: &dyn Cancel,
) -> Result<()> {
    let n = rows_of("pose", pose.len())?;
    super::check_rows(n, &[("q", q.len())])?;
    for (c, (pc, qc)) in pose
        .chunks(3 * CHUNK)
        .zip(q.chunks_mut(3 * CHUNK))
        .enumerate()
    {
        if cancel.cancelled() {
            return Err(Error::Interrupted);
        }
        k.inverse_rows(pc, qc)
            .map_err(|e| shift(e, c * CHUNK, None))?;
    }
    Ok(())
}

/// [`Kinematics::joint_rates_rows`] over N samples, polling `cancel`; `t` names the time
/// of a failing sample.
#[allow(clippy::too_many_arguments)]
pub fn joint_rates<K: Kinematics + ?Sized>(
    k: &K,
    t: Option<&[f64]>,
    pose: &[f64],
    pose_dot: &[f64],
    pose_ddot: &[f64],
    q: &mut [f64],
    q_dot: &mut [f64],
    q_ddot: &mut [f64],
    cancel: &dyn Cancel,
) -> Result<()> {
    rows_of("pose", pose.len())?;
    super::check_rate_rows(t, pose, [pose_dot, pose_ddot], [&*q, &*q_dot, &*q_ddot])?;
    let m = 3 * CHUNK;
    let chunks = pose
        .chunks(m)
        .zip(pose_dot.chunks(m))
        .zip(pose_ddot.chunks(m))
        .zip(q.chunks_mut(m))
        .zip(q_dot.chunks_mut(m))
        .zip(q_ddot.chunks_mut(m))
        .enumerate();
    for (c, (((((p, pd), pdd), qc), qdc), qddc)) in chunks {
        if cancel.cancelled() {
            return Err(Error::Interrupted);
        }
        let off = c * CHUNK;
        let tc = t.map(|t| &t[off..off + p.len() / 3]);
        k.joint_rates_rows(tc, p, pd, pdd, qc, qdc, qddc)
            .map_err(|e| shift(e, off, t))?;
    }
    Ok(())
}

/// Apply `f` to every row of `input` (N×3), writing `width` values per row into `out`,
/// polling `cancel`; an error names its sample.
pub fn map_rows<F>(
    input: &[f64],
    out: &mut [f64],
    width: usize,
    cancel: &dyn Cancel,
    name: &str,
    mut f: F,
) -> Result<()>
where
    F: FnMut([f64; 3], &mut [f64]) -> Result<()>,
{
    let n = rows_of(name, input.len())?;
    if out.len() != n * width {
        return Err(Error::invalid(
            "output",
            format!("{} values", out.len()),
            format!("{} values", n * width),
        ));
    }
    for (i, o) in out.chunks_exact_mut(width.max(1)).take(n).enumerate() {
        if i % CHUNK == 0 && cancel.cancelled() {
            return Err(Error::Interrupted);
        }
        f(row(input, i), o).map_err(|e| at_sample(e, i, None))?;
    }
    Ok(())
}

/// Per pose: reachable (1 or 0), condition number, serial and parallel measures, without
/// raising for unreachable poses (NaN measures there). For workspace maps.
pub fn survey<K: Kinematics + ?Sized>(
    k: &K,
    pose: &[f64],
    out: &mut [f64],
    cancel: &dyn Cancel,
) -> Result<()> {
    map_rows(pose, out, 4, cancel, "pose", |p, o| {
        super::check_finite("pose", p)?;
        let reach = k.inverse(p).is_ok();
        let (c, s) = match (k.condition(p), k.singularity(p)) {
            (Ok(c), Ok(s)) => (c, s),
            _ => (
                f64::NAN,
                Singularity {
                    serial: f64::NAN,
                    parallel: f64::NAN,
                },
            ),
        };
        o.copy_from_slice(&[if reach { 1.0 } else { 0.0 }, c, s.serial, s.parallel]);
        Ok(())
    })
}

/// Forward kinematics of N joint vectors into `assembled` and `other` (both N×3).
pub fn forward<K: Kinematics + ?Sized>(
    k: &K,
    q: &[f64],
    assembled: &mut [f64],
    other: &mut [f64],
    cancel: &dyn Cancel,
) -> Result<()> {
    let n = rows_of("q", q.len())?;
    super::check_rows(n, &[("other", other.len())])?;
    map_rows(q, assembled, 3, cancel, "q", |qi, o| {
        let s = k.forward_solutions(qi)?;
        o.copy_from_slice(&s.assembled);
        Ok(())
    })?;
    for i in 0..n {
        // Recomputed for the second output: forward kinematics is cheap and this keeps
        // map_rows single-output.
        let s = k
            .forward_solutions(row(q, i))
            .map_err(|e| at_sample(e, i, None))?;
        put(other, i, s.other);
    }
    Ok(())
}

fn shift(err: Error, offset: usize, t: Option<&[f64]>) -> Error {
    match err {
        Error::Unreachable {
            leg,
            index,
            excess,
            detail,
            ..
        } => {
            let i = index + offset;
            Error::Unreachable {
                leg,
                index: i,
                time: t.and_then(|t| t.get(i).copied()),
                excess,
                detail,
            }
        }
        Error::InvalidParameter {
            name,
            value,
            allowed,
        } if offset > 0 => {
            // Names are "base[i]..." from `at_sample`: rewrite with the global index.
            let renamed = match (name.find('['), name.find(']')) {
                (Some(b), Some(e)) if b < e => match name[b + 1..e].parse::<usize>() {
                    Ok(i) => format!("{}[{}]{}", &name[..b], i + offset, &name[e + 1..]),
                    Err(_) => name,
                },
                _ => name,
            };
            Error::InvalidParameter {
                name: renamed,
                value,
                allowed,
            }
        }
        other => other,
    }
}
