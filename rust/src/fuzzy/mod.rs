//! Fuzzy inference: Mamdani (min/prod AND, max/probor OR, min/prod implication, max/sum/
//! probor aggregation, centroid/bisector/mom/som/lom) and zero/first-order Takagi–Sugeno
//! systems; a closed-form centroid for gaussian output sets (with a specialised kernel,
//! `kernel.rs`, for min-AND systems of gaussians such as the paper's); a precomputed lookup
//! [`Surface`] (one point or vectorised batches); MATLAB `.fis` and IEC 61131-7 FCL files.
//!
//! The entry point is [`Fis`], built from a plain [`FisSpec`] by [`Fis::new`] (which
//! validates everything a file or a user can get wrong) and evaluated by
//! [`Fis::evaluate_into`] (one input vector into an output slice, allocation-free).

pub mod cache;
mod exact;
pub mod fcl;
pub mod fisfile;
pub mod fll;
pub mod infer;
mod kernel;
pub mod layer;
pub mod methods;
pub mod mf;
pub mod surface;
pub mod system;
pub mod text;

pub use infer::Workspace;
pub use methods::MethodNames;
pub use mf::Mf;
pub(crate) use surface::Bilinear;
pub use surface::{Interpolation, Surface, DEFAULT_SURFACE_SIDE};
pub use system::{
    table_rules, Aggregation, AndMethod, Defuzz, Fis, FisSpec, Implication, Kind, NoRuleFired,
    OrMethod, OutOfRange, Resolution, Rule, Term, Variable,
};
