//! The stability check every run makes first: the loop linearised at its gains at rest
//! (and, on request, at the corners of the fuzzy gains' range), continuous or sampled,
//! and the search for the largest stable step of the sampled loop.

use super::config::{Controller, Method};
use super::gains::output_factor;
use super::model::{continuous_abscissa, max_stable_step, sampled_radius, Gains, Sampling};
use super::run::Servo;
use super::schedule::GainSchedule;
use crate::error::{Error, Result};

/// What the stability check found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Largest real part of the continuous closed loop's poles over the checked gain
    /// sets, rad/s.
    pub continuous_abscissa: f64,
    /// Largest spectral radius of the sampled loop over the checked gain sets (sampled
    /// method only).
    pub sampled_radius: Option<f64>,
    /// Whether the run is stable by this check.
    pub stable: bool,
}

impl Servo {
    /// The gain sets a check covers: the gains at rest ([`Self::rest_gains`]) and, with `corners`
    /// for the fuzzy PI, the four corners of the schedule's output bounds (frozen-gain
    /// linearisations: necessary, not sufficient, for a time-varying loop).
    fn gain_sets(&self, schedule: &dyn GainSchedule, corners: bool) -> Vec<Gains> {
        let mut sets = vec![self.rest_gains(schedule)];
        if corners && self.config().controller == Controller::FuzzyPi {
            let f = &self.config().fuzzy;
            let [bp, bi] = schedule.output_bounds();
            for up in bp {
                for ui in bi {
                    sets.push(Gains {
                        kp: self.gains().kp + output_factor(f, f.k_up) * up,
                        ki: self.gains().ki + output_factor(f, f.k_ui) * ui,
                        ..self.gains()
                    });
                }
            }
        }
        sets
    }

    fn sampling(&self, h: f64) -> Sampling {
        Sampling {
            h,
            position_every: self.config().position_every,
            delay: self.config().computation_delay,
            discretisation: self.config().discretisation,
        }
    }

    /// Check the loop linearised at the gains at rest ([`Self::rest_gains`]; what every
    /// run checks first): the continuous poles (exact method) or the sampled loop's spectral radius
    /// at the configured step (sampled method). The fuzzy gains move during a run; the
    /// run's divergence check catches an excursion that destabilises it.
    pub fn stability(&self, schedule: &dyn GainSchedule) -> Result<Stability> {
        self.stability_of(schedule, false)
    }

    /// As [`Self::stability`], also at the four corners of the fuzzy gain range
    /// (K_P0 + ΔK_P extremes × K_I0 + ΔK_I extremes): a conservative check.
    pub fn stability_over_range(&self, schedule: &dyn GainSchedule) -> Result<Stability> {
        self.stability_of(schedule, true)
    }

    /// [`Self::stability`], or [`Self::stability_over_range`] when `over_range`.
    pub fn stability_of(&self, schedule: &dyn GainSchedule, over_range: bool) -> Result<Stability> {
        let corners = over_range;
        let sets = self.gain_sets(schedule, corners);
        let abscissa = sets
            .iter()
            .map(|g| continuous_abscissa(self.plant(), g))
            .fold(f64::NEG_INFINITY, f64::max);
        match self.config().method {
            // The trapezoidal rule maps the open left half-plane into the unit disc
            // (A-stable): the frozen-gain discrete loop is stable iff the continuous one is.
            Method::Exact | Method::Trapezoidal => Ok(Stability {
                continuous_abscissa: abscissa,
                sampled_radius: None,
                stable: abscissa < 0.0,
            }),
            Method::Sampled => {
                let s = self.sampling(self.config().step_s);
                let mut radius: f64 = 0.0;
                for g in &sets {
                    radius = radius.max(sampled_radius(self.plant(), g, &s)?);
                }
                Ok(Stability {
                    continuous_abscissa: abscissa,
                    sampled_radius: Some(radius),
                    stable: radius < 1.0,
                })
            }
        }
    }

    /// The largest stable step of the sampled loop at the gains at rest (same rate
    /// ratios, delay and hold), or `None` when the continuous loop itself is unstable.
    pub fn max_stable_step(&self, schedule: &dyn GainSchedule) -> Option<f64> {
        self.max_stable_step_of(schedule, false)
    }

    /// The largest step stable at the gains at rest and at every corner of the fuzzy
    /// gain range, or `None`.
    pub fn max_stable_step_over_range(&self, schedule: &dyn GainSchedule) -> Option<f64> {
        self.max_stable_step_of(schedule, true)
    }

    fn max_stable_step_of(&self, schedule: &dyn GainSchedule, corners: bool) -> Option<f64> {
        max_stable_step(
            self.plant(),
            &self.gain_sets(schedule, corners),
            &self.sampling(self.config().step_s),
        )
    }

    /// The check [`Self::run`] makes first: an [`Error::Unstable`] naming the largest
    /// stable step when the loop linearised at rest is unstable (unless `allow_unstable`).
    pub fn check_stability(&self, schedule: &dyn GainSchedule) -> Result<()> {
        if self.config().allow_unstable {
            return Ok(());
        }
        let st = self.stability(schedule)?;
        if st.stable {
            return Ok(());
        }
        match self.config().method {
            Method::Exact | Method::Trapezoidal => Err(Error::Unstable {
                max_stable_step: None,
                detail: format!(
                    "the continuous closed loop has a pole with real part {:.4e} rad/s >= 0 \
                     (no step makes it stable; pass allow_unstable to run anyway)",
                    st.continuous_abscissa
                ),
            }),
            Method::Sampled => {
                let h = self.max_stable_step(schedule);
                let rg = self.rest_gains(schedule);
                let what = format!("at the gains at rest K_P = {}, K_I = {}", rg.kp, rg.ki);
                Err(Error::Unstable {
                    max_stable_step: h,
                    detail: format!(
                        "the sampled loop at step_s = {:e} s has spectral radius {:.9} >= 1 {what}{} \
                         (pass allow_unstable to run anyway)",
                        self.config().step_s,
                        st.sampled_radius.unwrap_or(f64::NAN),
                        if h.is_none() {
                            "; the continuous loop is unstable too, so no step is stable"
                        } else {
                            ""
                        }
                    ),
                })
            }
        }
    }
}
