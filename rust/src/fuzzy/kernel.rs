//! A specialised exact evaluation for the common Mamdani class, chosen by [`Fis::new`]:
//! gaussian input sets, every rule an AND (min) of plain (not negated) antecedents, min
//! implication, max aggregation, centroid, exact resolution, and every output on the
//! closed-form layer cake (gaussians of one σ). The paper's system is of this class.
//!
//! For gaussian sets the membership exp(−z²/2), z = (x − c)/σ, falls as z² grows, so a
//! min-AND rule's strength is the membership of its antecedent with the largest z², and
//! an output set's level (the max over its rules) is that of the rule with the smallest.
//! The kernel therefore works on z² until the end: no exp per input set, no exp per rule,
//! and the level's r = √(−2 ln λ) of the layer cake is √(z² − 2 ln w) (w the rule's
//! weight) with no logarithm. Only the memberships that become levels are exponentiated,
//! and the layer cake's erfc term is shared by the outputs whose level comes from the
//! same input set. The result equals the generic path's to rounding
//! (`rust/tests/fuzzy.rs::kernel_matches_generic_path`).

use super::layer::{tail, LayerCake, MAX_SETS, SMALL};
use super::mf::Mf;
use super::system::{
    Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Kind, OutOfRange, Resolution,
};
use crate::{Error, Result};

/// No input set (a rule without antecedents): the padding slot whose z² is 0 (μ = 1).
const NONE: u32 = u32::MAX;

/// The tables of the kernel, built once per system.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Kernel {
    saturate: bool,
    /// Per input: its universe and its sets' range in `mean`/`sigma`.
    inputs: Vec<([f64; 2], usize, usize)>,
    /// Per input set (all inputs, in order): centre and σ.
    mean: Vec<f64>,
    sigma: Vec<f64>,
    /// Every rule's antecedent sets, `stride` per rule, padded with the slot
    /// `mean.len()` (z² = 0: neutral for the min).
    lits: Vec<u32>,
    stride: usize,
    /// Per rule: its weight and −2 ln(weight) (0 for weight 1, ∞ for 0).
    weight: Vec<f64>,
    nlw: Vec<f64>,
    /// Per output, per rule: the 0-based set it sets, or `UNSET`.
    set_of: Vec<Vec<u8>>,
}

const UNSET: u8 = u8::MAX;

/// Per-thread buffers of the kernel (inside [`super::infer::Workspace`]).
#[derive(Debug, Default, Clone)]
pub(crate) struct Scratch {
    /// Per input set, z²; one more slot holding 0.
    z2: Vec<f64>,
    /// Per input set, exp(−z²/2) and the layer cake's `tail` at it once computed (NaN
    /// before).
    mu: Vec<f64>,
    tail: Vec<f64>,
    /// Per rule: the smallest-membership antecedent's z² + (−2 ln w), and that set.
    e: Vec<f64>,
    src: Vec<u32>,
}

impl Kernel {
    /// The kernel for `spec` if it is of the class above (`closed_form` from
    /// [`LayerCake::for_output`]); `None` otherwise.
    pub(crate) fn for_system(spec: &FisSpec, closed_form: &[Option<LayerCake>]) -> Option<Kernel> {
        let class = spec.kind == Kind::Mamdani
            && spec.and_method == AndMethod::Min
            && spec.implication == Implication::Min
            && spec.aggregation == Aggregation::Max
            && spec.defuzz == Defuzz::Centroid
            && spec.resolution == Resolution::Exact
            && closed_form.iter().all(|c| c.is_some());
        if !class {
            return None;
        }
        let (mut mean, mut sigma, mut inputs) = (Vec::new(), Vec::new(), Vec::new());
        let mut offset = Vec::new();
        for v in &spec.inputs {
            offset.push(mean.len());
            inputs.push((v.range, mean.len(), v.terms.len()));
            for t in &v.terms {
                match t.mf {
                    Mf::Gaussian { sigma: s, mean: c } => {
                        mean.push(c);
                        sigma.push(s);
                    }
                    _ => return None,
                }
            }
        }
        let pad = mean.len() as u32;
        let stride = spec.inputs.len();
        let (mut lits, mut weight, mut nlw) = (Vec::new(), Vec::new(), Vec::new());
        for rule in &spec.rules {
            let used = rule.antecedent.iter().filter(|&&k| k != 0).count();
            // An OR of one antecedent is that antecedent; an OR of none never fires.
            if !(rule.and || used == 1) || rule.antecedent.iter().any(|&k| k < 0) {
                return None;
            }
            for (i, &k) in rule.antecedent.iter().enumerate() {
                lits.push(if k > 0 {
                    (offset[i] + k as usize - 1) as u32
                } else {
                    pad
                });
            }
            weight.push(rule.weight);
            nlw.push(if rule.weight == 1.0 {
                0.0
            } else if rule.weight > 0.0 {
                -2.0 * rule.weight.ln()
            } else {
                f64::INFINITY
            });
        }
        let set_of = (0..spec.outputs.len())
            .map(|j| {
                spec.rules
                    .iter()
                    .map(|rule| match rule.consequent[j] {
                        k if k > 0 && (k as usize) <= MAX_SETS => (k - 1) as u8,
                        _ => UNSET,
                    })
                    .collect()
            })
            .collect();
        Some(Kernel {
            set_of,
            saturate: spec.out_of_range == OutOfRange::Saturate,
            inputs,
            mean,
            sigma,
            lits,
            stride,
            weight,
            nlw,
        })
    }

    /// Evaluate `x` into `out` (lengths checked by the caller).
    pub(crate) fn evaluate(
        &self,
        fis: &Fis,
        ws: &mut Scratch,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let nm = self.mean.len();
        let nr = self.weight.len();
        if ws.z2.len() < nm + 1 || ws.e.len() < nr {
            ws.z2.resize(nm + 1, 0.0);
            ws.mu.resize(nm + 1, f64::NAN);
            ws.tail.resize(nm + 1, f64::NAN);
            ws.e.resize(nr, 0.0);
            ws.src.resize(nr, 0);
        }
        // Fuzzify: z² of every input set (the same z as `Mf::eval`).
        for (i, (&(range, first, count), &v)) in self.inputs.iter().zip(x).enumerate() {
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("input {} ({})", i + 1, fis.spec.inputs[i].name),
                    v,
                    "a finite number",
                ));
            }
            let v = if self.saturate {
                v.clamp(range[0], range[1])
            } else {
                v
            };
            let sets = first..first + count;
            for ((z2, &c), &s) in ws.z2[sets.clone()]
                .iter_mut()
                .zip(&self.mean[sets.clone()])
                .zip(&self.sigma[sets])
            {
                let z = (v - c) / s;
                *z2 = z * z;
            }
        }
        ws.z2[nm] = 0.0;
        ws.mu[..=nm].fill(f64::NAN);
        ws.tail[..=nm].fill(f64::NAN);
        // Rules: the antecedent of largest z² (smallest membership) decides.
        let z2 = &ws.z2[..=nm];
        debug_assert!(self.lits.iter().all(|&l| (l as usize) <= nm));
        let pad = nm as u32;
        if self.stride == 2 {
            // Two inputs (the paper's case): no inner loop.
            for (((l, &nlw), e), src) in self
                .lits
                .chunks_exact(2)
                .zip(&self.nlw)
                .zip(ws.e.iter_mut())
                .zip(ws.src.iter_mut())
            {
                // SAFETY: every entry of `lits` is below nm + 1 (`for_system`: set indices
                // of the inputs, or the padding slot nm) and `z2` has nm + 1 entries.
                let (a, b) = unsafe {
                    (
                        *z2.get_unchecked(l[0] as usize),
                        *z2.get_unchecked(l[1] as usize),
                    )
                };
                // The larger z² decides (when both are 0 either gives μ = 1, r = 0).
                let (m, s) = if b > a { (b, l[1]) } else { (a, l[0]) };
                *e = m + nlw;
                *src = s;
            }
        } else {
            let rules = self.lits.chunks_exact(self.stride.max(1));
            for (((lits, &nlw), e), src) in rules
                .zip(&self.nlw)
                .zip(ws.e.iter_mut())
                .zip(ws.src.iter_mut())
            {
                let (mut m, mut s) = (0.0f64, pad);
                for &l in lits {
                    let q = z2[l as usize];
                    if q > m {
                        m = q;
                        s = l;
                    }
                }
                *e = m + nlw;
                *src = s;
            }
        }
        for (j, o) in out.iter_mut().enumerate() {
            *o = match &fis.closed_form[j] {
                Some(lc) if lc.centres.len() <= SMALL => self.output::<SMALL>(fis, ws, j, lc),
                Some(lc) => self.output::<MAX_SETS>(fis, ws, j, lc),
                None => fis.no_rule_value(j),
            };
        }
        Ok(())
    }

    /// Output `j`, whose sets (at most `N`) are on the layer cake `lc`.
    fn output<const N: usize>(&self, fis: &Fis, ws: &mut Scratch, j: usize, lc: &LayerCake) -> f64 {
        let var = &fis.spec.outputs[j];
        let nt = var.terms.len().min(N);
        // Per set: the rule of smallest e (largest level).
        let mut best = [f64::INFINITY; N];
        let mut by = [NONE; N];
        for (r, (&e, &t)) in ws.e.iter().zip(&self.set_of[j]).enumerate() {
            if let Some(b) = best.get_mut(t as usize) {
                if e < *b {
                    *b = e;
                    by[t as usize] = r as u32;
                }
            }
        }
        let mut level = [0.0f64; N];
        let mut rr = [0.0f64; N];
        let mut key = [NONE; N];
        let mut any = false;
        for t in 0..nt {
            if by[t] == NONE {
                continue;
            }
            let r = by[t] as usize;
            let m = ws.src[r] as usize;
            if ws.mu[m].is_nan() {
                ws.mu[m] = (-0.5 * ws.z2[m]).exp();
            }
            // As the generic path: weight × the rule's smallest membership.
            level[t] = self.weight[r] * ws.mu[m];
            rr[t] = best[t].sqrt();
            if self.nlw[r] == 0.0 {
                key[t] = m as u32;
            }
            any |= level[t] > 0.0;
        }
        if !any {
            return fis.no_rule_value(j);
        }
        let memo = &mut ws.tail;
        let (m0, m1) = lc.moments_at(&level[..nt], &rr[..nt], |t| {
            let k = key[t];
            if k == NONE {
                tail(level[t], rr[t])
            } else {
                let slot = &mut memo[k as usize];
                if slot.is_nan() {
                    *slot = tail(level[t], rr[t]);
                }
                *slot
            }
        });
        let value = (m1 / m0).clamp(var.range[0], var.range[1]);
        if m0 > 0.0 && value.is_finite() {
            value
        } else {
            fis.no_rule_value(j)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::infer::Workspace;
    use super::super::system::{Rule, Term, Variable};
    use super::*;

    struct Stream(u64);
    impl Stream {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn below(&mut self, n: usize) -> usize {
            ((self.next() * n as f64) as usize).min(n - 1)
        }
    }

    fn gaussians(
        st: &mut Stream,
        name: &str,
        range: [f64; 2],
        n: usize,
        one_sigma: bool,
    ) -> Variable {
        let w = range[1] - range[0];
        let s0 = w * (0.03 + 0.3 * st.next());
        let terms = (0..n)
            .map(|k| {
                let sigma = if one_sigma {
                    s0
                } else {
                    w * (0.02 + 0.4 * st.next())
                };
                // Some centres repeat, some sit on the edges.
                let mean = match st.below(8) {
                    0 => range[0],
                    1 => range[1],
                    _ => range[0] + w * st.next(),
                };
                Term {
                    name: format!("{name}{k}"),
                    mf: Mf::Gaussian { sigma, mean },
                }
            })
            .collect();
        Variable {
            name: name.into(),
            range,
            terms,
        }
    }

    /// A random system of the kernel's class.
    fn random_system(st: &mut Stream) -> FisSpec {
        let ni = 1 + st.below(3);
        let no = 1 + st.below(2);
        let inputs: Vec<Variable> = (0..ni)
            .map(|i| {
                let lo = -10.0 + 10.0 * st.next();
                let n = 1 + st.below(7);
                let hi = lo + 0.5 + 20.0 * st.next();
                gaussians(st, &format!("x{i}_"), [lo, hi], n, false)
            })
            .collect();
        let outputs: Vec<Variable> = (0..no)
            .map(|j| {
                let lo = -100.0 * st.next();
                let n = 1 + st.below(9);
                let hi = lo + 1.0 + 200.0 * st.next();
                gaussians(st, &format!("y{j}_"), [lo, hi], n, true)
            })
            .collect();
        let nr = 1 + st.below(60);
        let rules = (0..nr)
            .map(|_| {
                let antecedent = inputs
                    .iter()
                    .map(|v| {
                        if st.below(6) == 0 {
                            0
                        } else {
                            1 + st.below(v.terms.len()) as i32
                        }
                    })
                    .collect();
                let consequent = outputs
                    .iter()
                    .map(|v| {
                        if st.below(5) == 0 {
                            0
                        } else {
                            1 + st.below(v.terms.len()) as i32
                        }
                    })
                    .collect();
                let weight = match st.below(6) {
                    0 => st.next(),
                    1 => 0.0,
                    _ => 1.0,
                };
                Rule {
                    antecedent,
                    consequent,
                    weight,
                    and: true,
                }
            })
            .collect();
        let mut spec = FisSpec::mamdani("random", inputs, outputs, rules);
        if st.below(3) == 0 {
            spec.out_of_range = OutOfRange::Raw;
        }
        spec
    }

    fn compare(fis: &Fis, st: &mut Stream, points: usize) {
        assert!(fis.kernel.is_some(), "the system is of the kernel's class");
        let mut ws = Workspace::new(fis);
        let (ni, no) = (fis.n_inputs(), fis.n_outputs());
        let (mut a, mut b) = (vec![0.0; no], vec![0.0; no]);
        for p in 0..points {
            let x: Vec<f64> = fis
                .spec
                .inputs
                .iter()
                .map(|v| {
                    let [lo, hi] = v.range;
                    match p % 23 {
                        0 => lo,
                        1 => hi,
                        2 => match &v.terms[0].mf {
                            Mf::Gaussian { mean, .. } => *mean,
                            _ => lo,
                        },
                        _ => lo - 0.2 * (hi - lo) + 1.4 * (hi - lo) * st.next(),
                    }
                })
                .collect();
            assert_eq!(x.len(), ni);
            fis.evaluate_with(&mut ws, &x, &mut a).unwrap();
            fis.evaluate_generic(&mut ws, &x, &mut b).unwrap();
            for j in 0..no {
                let [lo, hi] = fis.spec.outputs[j].range;
                assert!(
                    (a[j] - b[j]).abs() <= 1e-12 * (hi - lo),
                    "output {j} at {x:?}: kernel {} generic {} (diff {:e}, range {})",
                    a[j],
                    b[j],
                    a[j] - b[j],
                    hi - lo
                );
            }
        }
    }

    #[test]
    fn kernel_matches_generic_path() {
        let mut st = Stream(0x2545_f491_4f6c_dd1d);
        for _ in 0..300 {
            let fis = Fis::new(random_system(&mut st)).unwrap();
            compare(&fis, &mut st, 200);
        }
        for v in [
            crate::paper::fuzzy::Variant::AsPrinted,
            crate::paper::fuzzy::Variant::Corrected,
        ] {
            let fis = crate::paper::fuzzy::fis(v).unwrap();
            compare(&fis, &mut st, 20_000);
        }
    }

    #[test]
    fn kernel_only_for_its_class() {
        let paper = crate::paper::fuzzy::spec(crate::paper::fuzzy::Variant::AsPrinted);
        assert!(Fis::new(paper.clone()).unwrap().kernel.is_some());
        let mut s = paper.clone();
        s.and_method = AndMethod::Prod;
        assert!(Fis::new(s).unwrap().kernel.is_none());
        let mut s = paper.clone();
        s.rules[3].antecedent[0] = -2;
        assert!(Fis::new(s).unwrap().kernel.is_none());
        let mut s = paper.clone();
        s.resolution = Resolution::Points(101);
        assert!(Fis::new(s).unwrap().kernel.is_none());
        let mut s = paper;
        s.inputs[0].terms[0].mf = Mf::Triangle {
            a: -7.0,
            b: -6.0,
            c: -4.0,
        };
        assert!(Fis::new(s).unwrap().kernel.is_none());
    }
}
