//! Offline toolchain for minimal perspective autocalibration.
//!
//! Data flows one way: a [`prior`] and a number of views define a [`formulation`] (the depth
//! equations, formulation.md §1); its square subsystems are colorings, grouped into classes; a
//! class plus a seed gives, by monodromy, its start data; code generation turns a class into a
//! specialised evaluator for the `solvers` crate.

pub mod audit;
pub mod certify;
pub mod codegen;
pub mod coloring;
pub mod counts;
pub mod drawing;
pub mod enumeration;
pub mod error;
pub mod formulation;
pub mod instances;
pub mod interval;
pub mod kruppa;
pub mod monodromy;
pub mod poly;
pub mod prior;
pub mod rank;
pub mod scalar;
pub mod synthetic;
pub mod tables;
pub mod trace_test;

pub use error::Error;
