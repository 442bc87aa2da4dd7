//! The inference methods' arithmetic (t-norms, s-norms) and their names in each format:
//! prp3's (MATLAB's where MATLAB has the method, fuzzylite's `.fis` names otherwise), FCL's
//! codes and FLL's class names. One table per method kind, read both ways.

use super::system::{Aggregation, AndMethod, Defuzz, Implication, OrMethod};

/// The t-norms (AND, implication) by one name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TNorm {
    Min,
    Prod,
    BoundedDifference,
    Einstein,
    Hamacher,
}

/// The s-norms (OR, aggregation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SNorm {
    Max,
    ProbOr,
    Sum,
    BoundedSum,
    Einstein,
    Hamacher,
}

impl TNorm {
    #[inline]
    pub(crate) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Min => a.min(b),
            TNorm::Prod => a * b,
            TNorm::BoundedDifference => (a + b - 1.0).max(0.0),
            TNorm::Einstein => a * b / (2.0 - (a + b - a * b)),
            TNorm::Hamacher => {
                if a + b == 0.0 {
                    0.0
                } else {
                    a * b / (a + b - a * b)
                }
            }
        }
    }
}

impl SNorm {
    #[inline]
    pub(crate) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Max => a.max(b),
            SNorm::ProbOr => a + b - a * b,
            SNorm::Sum => a + b,
            SNorm::BoundedSum => (a + b).min(1.0),
            SNorm::Einstein => (a + b) / (1.0 + a * b),
            SNorm::Hamacher => {
                if a * b == 1.0 {
                    1.0
                } else {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                }
            }
        }
    }
}

/// One method: prp3's name, FCL's codes (the first is written), FLL's class name.
#[doc(hidden)]
pub struct Names<T> {
    method: T,
    name: &'static str,
    fcl: &'static [&'static str],
    fll: &'static str,
}

macro_rules! table {
    ($t:ty, $tab:ident, [$(($v:expr, $n:literal, [$($f:literal),*], $l:literal)),* $(,)?]) => {
        const $tab: &[Names<$t>] = &[$(Names { method: $v, name: $n, fcl: &[$($f),*], fll: $l }),*];
    };
}

table!(
    AndMethod,
    AND,
    [
        (AndMethod::Min, "min", ["MIN"], "Minimum"),
        (AndMethod::Prod, "prod", ["PROD"], "AlgebraicProduct"),
        (
            AndMethod::BoundedDifference,
            "bounded_difference",
            ["BDIF"],
            "BoundedDifference"
        ),
        (
            AndMethod::EinsteinProduct,
            "einstein_product",
            ["EPROD"],
            "EinsteinProduct"
        ),
        (
            AndMethod::HamacherProduct,
            "hamacher_product",
            ["HPROD"],
            "HamacherProduct"
        ),
    ]
);
table!(
    Implication,
    IMP,
    [
        (Implication::Min, "min", ["MIN"], "Minimum"),
        (Implication::Prod, "prod", ["PROD"], "AlgebraicProduct"),
        (
            Implication::BoundedDifference,
            "bounded_difference",
            ["BDIF"],
            "BoundedDifference"
        ),
        (
            Implication::EinsteinProduct,
            "einstein_product",
            ["EPROD"],
            "EinsteinProduct"
        ),
        (
            Implication::HamacherProduct,
            "hamacher_product",
            ["HPROD"],
            "HamacherProduct"
        ),
    ]
);
table!(
    OrMethod,
    OR,
    [
        (OrMethod::Max, "max", ["MAX"], "Maximum"),
        (
            OrMethod::ProbOr,
            "probor",
            ["ASUM", "PROBOR"],
            "AlgebraicSum"
        ),
        (OrMethod::BoundedSum, "bounded_sum", ["BSUM"], "BoundedSum"),
        (
            OrMethod::EinsteinSum,
            "einstein_sum",
            ["ESUM"],
            "EinsteinSum"
        ),
        (
            OrMethod::HamacherSum,
            "hamacher_sum",
            ["HSUM"],
            "HamacherSum"
        ),
    ]
);
table!(
    Aggregation,
    AGG,
    [
        (Aggregation::Max, "max", ["MAX"], "Maximum"),
        (
            Aggregation::Sum,
            "sum",
            ["SUM", "UNBOUNDEDSUM"],
            "UnboundedSum"
        ),
        (
            Aggregation::ProbOr,
            "probor",
            ["ASUM", "PROBOR"],
            "AlgebraicSum"
        ),
        (
            Aggregation::BoundedSum,
            "bounded_sum",
            ["BSUM"],
            "BoundedSum"
        ),
        (
            Aggregation::EinsteinSum,
            "einstein_sum",
            ["ESUM"],
            "EinsteinSum"
        ),
        (
            Aggregation::HamacherSum,
            "hamacher_sum",
            ["HSUM"],
            "HamacherSum"
        ),
    ]
);
table!(
    Defuzz,
    DEFUZZ,
    [
        (Defuzz::Centroid, "centroid", ["COG"], "Centroid"),
        (Defuzz::Bisector, "bisector", ["COA"], "Bisector"),
        (Defuzz::Mom, "mom", ["MM", "MOM"], "MeanOfMaximum"),
        (Defuzz::Som, "som", ["LM"], "SmallestOfMaximum"),
        (Defuzz::Lom, "lom", ["RM"], "LargestOfMaximum"),
        (Defuzz::WtAver, "wtaver", ["COGS"], "WeightedAverage"),
        (Defuzz::WtSum, "wtsum", ["COGSS"], "WeightedSum"),
    ]
);

/// The three spellings of one kind of method, looked up either way.
pub trait MethodNames: Sized + Copy + PartialEq + 'static {
    #[doc(hidden)]
    fn table() -> &'static [Names<Self>];
    /// prp3's name (MATLAB's: `min`, `probor`, `centroid`, …).
    fn name(self) -> &'static str {
        Self::find(|n| n.method == self).name
    }
    /// FCL's code (`MIN`, `ASUM`, `COG`, …).
    fn fcl(self) -> &'static str {
        Self::find(|n| n.method == self).fcl[0]
    }
    /// FLL's class name (`Minimum`, `AlgebraicSum`, `Centroid`, …).
    fn fll(self) -> &'static str {
        Self::find(|n| n.method == self).fll
    }
    /// From prp3's name (case-insensitive).
    fn from_name(v: &str) -> Option<Self> {
        Self::table()
            .iter()
            .find(|n| n.name.eq_ignore_ascii_case(v))
            .map(|n| n.method)
    }
    /// From an FCL code (case-insensitive).
    fn from_fcl(v: &str) -> Option<Self> {
        Self::table()
            .iter()
            .find(|n| n.fcl.iter().any(|f| f.eq_ignore_ascii_case(v)))
            .map(|n| n.method)
    }
    /// From an FLL class name (case-sensitive, as fuzzylite).
    fn from_fll(v: &str) -> Option<Self> {
        Self::table().iter().find(|n| n.fll == v).map(|n| n.method)
    }
    /// Every prp3 name, for error messages.
    fn names() -> String {
        Self::list(|n| n.name)
    }
    /// Every FCL code.
    fn fcl_names() -> String {
        Self::list(|n| n.fcl[0])
    }
    /// Every FLL class name.
    fn fll_names() -> String {
        Self::list(|n| n.fll)
    }
    #[doc(hidden)]
    fn find(p: impl Fn(&Names<Self>) -> bool) -> &'static Names<Self> {
        // Every variant is in its table (the tables' unit test).
        Self::table()
            .iter()
            .find(|n| p(n))
            .unwrap_or(&Self::table()[0])
    }
    #[doc(hidden)]
    fn list(f: impl Fn(&Names<Self>) -> &'static str) -> String {
        Self::table().iter().map(f).collect::<Vec<_>>().join(", ")
    }
}

macro_rules! names {
    ($t:ty, $tab:ident) => {
        impl MethodNames for $t {
            fn table() -> &'static [Names<Self>] {
                $tab
            }
        }
    };
}
names!(AndMethod, AND);
names!(Implication, IMP);
names!(OrMethod, OR);
names!(Aggregation, AGG);
names!(Defuzz, DEFUZZ);

impl AndMethod {
    pub(crate) fn norm(self) -> TNorm {
        match self {
            AndMethod::Min => TNorm::Min,
            AndMethod::Prod => TNorm::Prod,
            AndMethod::BoundedDifference => TNorm::BoundedDifference,
            AndMethod::EinsteinProduct => TNorm::Einstein,
            AndMethod::HamacherProduct => TNorm::Hamacher,
        }
    }
}

impl Implication {
    pub(crate) fn norm(self) -> TNorm {
        match self {
            Implication::Min => TNorm::Min,
            Implication::Prod => TNorm::Prod,
            Implication::BoundedDifference => TNorm::BoundedDifference,
            Implication::EinsteinProduct => TNorm::Einstein,
            Implication::HamacherProduct => TNorm::Hamacher,
        }
    }
}

impl OrMethod {
    pub(crate) fn norm(self) -> SNorm {
        match self {
            OrMethod::Max => SNorm::Max,
            OrMethod::ProbOr => SNorm::ProbOr,
            OrMethod::BoundedSum => SNorm::BoundedSum,
            OrMethod::EinsteinSum => SNorm::Einstein,
            OrMethod::HamacherSum => SNorm::Hamacher,
        }
    }
}

impl Aggregation {
    pub(crate) fn norm(self) -> SNorm {
        match self {
            Aggregation::Max => SNorm::Max,
            Aggregation::Sum => SNorm::Sum,
            Aggregation::ProbOr => SNorm::ProbOr,
            Aggregation::BoundedSum => SNorm::BoundedSum,
            Aggregation::EinsteinSum => SNorm::Einstein,
            Aggregation::HamacherSum => SNorm::Hamacher,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trips<T: MethodNames + std::fmt::Debug>() {
        for n in T::table() {
            let m = n.method;
            assert_eq!(T::from_name(m.name()), Some(m));
            assert_eq!(T::from_fcl(m.fcl()), Some(m));
            assert_eq!(T::from_fll(m.fll()), Some(m));
        }
    }

    #[test]
    fn every_name_reads_back() {
        round_trips::<AndMethod>();
        round_trips::<OrMethod>();
        round_trips::<Implication>();
        round_trips::<Aggregation>();
        round_trips::<Defuzz>();
    }

    #[test]
    fn norms_have_their_identities() {
        let ts = [
            TNorm::Min,
            TNorm::Prod,
            TNorm::BoundedDifference,
            TNorm::Einstein,
            TNorm::Hamacher,
        ];
        let ss = [
            SNorm::Max,
            SNorm::ProbOr,
            SNorm::BoundedSum,
            SNorm::Einstein,
            SNorm::Hamacher,
        ];
        for x in [0.0, 0.25, 0.5, 0.9, 1.0] {
            for t in ts {
                assert!((t.apply(x, 1.0) - x).abs() < 1e-15, "{t:?}({x}, 1)");
                assert_eq!(t.apply(x, 0.0), 0.0, "{t:?}({x}, 0)");
            }
            for s in ss {
                assert!((s.apply(x, 0.0) - x).abs() < 1e-15, "{s:?}({x}, 0)");
                assert!((s.apply(x, 1.0) - 1.0).abs() < 1e-14, "{s:?}({x}, 1)");
            }
        }
        // Known values: Einstein 0.5·0.5/(2 − 0.75) = 0.2, Hamacher 0.25/0.75 = 1/3.
        assert!((TNorm::Einstein.apply(0.5, 0.5) - 0.2).abs() < 1e-15);
        assert!((TNorm::Hamacher.apply(0.5, 0.5) - 1.0 / 3.0).abs() < 1e-15);
        assert!((SNorm::Einstein.apply(0.5, 0.5) - 0.8).abs() < 1e-15);
        assert!((SNorm::Hamacher.apply(0.5, 0.5) - 2.0 / 3.0).abs() < 1e-15);
    }
}
