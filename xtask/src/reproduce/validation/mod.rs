//! The validation section: checks against mechanics written independently of the engines
//! (closed forms, the elastica, symmetries, convergence in N, Theorem 2, the paper's literal
//! discretisation).

mod convergence;
mod literal;
mod ring;
mod symmetry;
mod theorem2;

pub(crate) use convergence::convergence_checks;
pub(crate) use literal::literal_checks;
pub(crate) use ring::ring_checks;
pub(crate) use symmetry::symmetry_checks;
pub(crate) use theorem2::theorem2_checks;
