//! The seed's sufficient conditions, evaluated for a scenario before it runs (`coordinator
//! conditions`, and `summary.json`'s `conditions`): each is a number against its bound, with the
//! margin. These are the dissertation's analysis results. They are sufficient, not necessary: a
//! run may work where one fails, and a condition that holds proves nothing about a reading the
//! seed did not make.
//!
//! - Lemma 2.5 ([`graph`]): every eigenvalue of L + B in the open right half-plane, for any
//!   multi-agent law.
//! - Chapter 5's rule (5.49) ([`chapter5`]): c_η and c_ω against c = λ_min(C_ζ).
//! - Chapter 4's (C1)–(C2) ([`chapter4`]): the gains, ε and the rates, with the seed's constants.
//! - Chapter 3's tightening (3.4) ([`chapter3`]): the fault bounds (ϑ̄, ϑ̄⁰) its two input sets imply.

pub mod chapter3;
pub mod chapter4;
pub mod chapter5;
pub mod graph;

use serde::Serialize;

use crate::scenario::{Law, Scenario};

/// One condition with its value, its bound and the margin (value − bound for "≥", bound − value
/// for "≤": positive when it holds).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Condition {
    /// Short name, e.g. `rule_5_49_c_eta[1]`.
    pub name: String,
    /// The seed's equation or lemma.
    pub source: String,
    /// What is compared, in words with the symbols.
    pub statement: String,
    /// The scenario's (or derived) value.
    pub value: f64,
    /// The bound it is held against.
    pub bound: f64,
    /// Positive when the condition holds.
    pub margin: f64,
    /// margin ≥ 0.
    pub holds: bool,
}

impl Condition {
    /// `value ≥ bound`.
    pub fn at_least(name: impl Into<String>, source: &str, statement: impl Into<String>, value: f64, bound: f64) -> Condition {
        Condition::new(name, source, statement, value, bound, value - bound)
    }

    /// `value ≤ bound`.
    pub fn at_most(name: impl Into<String>, source: &str, statement: impl Into<String>, value: f64, bound: f64) -> Condition {
        Condition::new(name, source, statement, value, bound, bound - value)
    }

    fn new(name: impl Into<String>, source: &str, statement: impl Into<String>, value: f64, bound: f64, margin: f64) -> Condition {
        Condition { name: name.into(), source: source.into(), statement: statement.into(), value, bound, margin, holds: margin >= 0.0 }
    }
}

/// Every condition that applies to a validated scenario, in the order above.
pub fn evaluate(scenario: &Scenario) -> Vec<Condition> {
    let mut out = graph::lemma_2_5(scenario);
    match scenario.law() {
        Law::Chapter5 => out.extend(chapter5::rule_5_49(scenario)),
        Law::Chapter3 => out.extend(chapter3::of_scenario(scenario)),
        Law::Chapter4 => out.extend(chapter4::of_scenario(scenario)),
        Law::Chapter6 => {}
    }
    out
}

#[cfg(test)]
mod tests;
