//! What Chapter 4's law needs (spec §3): 6-DOF quadrotors with mass and inertia, each pinned to
//! a translational reference (ζᵈ, vᵈ), the gains and sets of `[chapter4]`, no `[chapter5]`, and
//! an outer period N·δ that is a whole number of inner periods.

use super::validate::{multiple, non_negative, positive, Check};
use super::{ModelSpec, Scenario, ScenarioError};
use crate::graph::Graph;

impl Scenario {
    /// Chapter 4's checks; the first problem found is returned.
    pub fn validate_chapter4(&self) -> Check {
        let Some(c4) = &self.chapter4 else {
            return Err(ScenarioError::invalid("chapter4", "missing", "Chapter 4's law needs the [chapter4] table"));
        };
        if self.chapter5.is_some() {
            return Err(ScenarioError::invalid("chapter5", "present", "[chapter4] and [chapter5] select different laws: keep one"));
        }
        self.validate_chapter4_vehicles()?;
        if self.leader.xi0.len() != 6 {
            return Err(ScenarioError::invalid("leader.xi0", self.leader.xi0.len(), "Chapter 4's reference is (ζᵈ, vᵈ): 6 states"));
        }
        let t = &self.timing;
        if !multiple(t.mpc_dt, t.comm_dt) {
            return Err(ScenarioError::invalid(
                "timing.mpc_dt",
                t.mpc_dt,
                format!("must be N·δ, a whole multiple of timing.comm_dt = {}", t.comm_dt),
            ));
        }
        for (name, v) in [
            ("lambda_zeta", c4.lambda_zeta),
            ("c_zeta", c4.c_zeta),
            ("lambda_eta", c4.lambda_eta),
            ("c_eta", c4.c_eta),
            ("epsilon", c4.epsilon),
            ("thrust_bound", c4.thrust_bound),
            ("torque_bound", c4.torque_bound),
            ("attitude_bound", c4.attitude_bound),
            ("outer_add_bound", c4.outer_add_bound),
            ("inner_add_bound", c4.inner_add_bound),
        ] {
            positive(&format!("chapter4.{name}"), v)?;
        }
        for (name, v) in [
            ("k_zeta", c4.k_zeta),
            ("k_zeta_add", c4.k_zeta_add),
            ("k_eta", c4.k_eta),
            ("k_eta_add", c4.k_eta_add),
            ("bias_bound", c4.bias_bound),
            ("torque_bias_bound", c4.torque_bias_bound),
        ] {
            non_negative(&format!("chapter4.{name}"), v)?;
        }
        if c4.epsilon > 1.0 {
            return Err(ScenarioError::invalid("chapter4.epsilon", c4.epsilon, "ε must lie in (0, 1]"));
        }
        if c4.bias_bound >= c4.thrust_bound {
            return Err(ScenarioError::invalid("chapter4.bias_bound", c4.bias_bound, "leaves an empty tightened thrust set (4.5)"));
        }
        if c4.torque_bias_bound >= c4.torque_bound {
            return Err(ScenarioError::invalid(
                "chapter4.torque_bias_bound",
                c4.torque_bias_bound,
                "leaves an empty tightened torque set (4.5)",
            ));
        }
        if c4.attitude_bound >= std::f64::consts::FRAC_PI_2 {
            return Err(ScenarioError::invalid("chapter4.attitude_bound", c4.attitude_bound, "must stay below π/2"));
        }
        for (name, [lo, hi]) in [("outer_mult_box", c4.outer_mult_box), ("inner_mult_box", c4.inner_mult_box)] {
            positive(&format!("chapter4.{name}[0]"), lo)?;
            if !(hi.is_finite() && hi > lo) {
                return Err(ScenarioError::invalid(
                    format!("chapter4.{name}[1]"),
                    hi,
                    format!("must be finite and above {name}[0] = {lo}"),
                ));
            }
        }
        self.validate_layered_controller("Chapter 4 sets these in [chapter4]: lambda_zeta and c_zeta")
    }

    /// Every vehicle a 6-DOF quadrotor with mass and inertia, a 4-entry wrench command and a
    /// pinning edge.
    fn validate_chapter4_vehicles(&self) -> Check {
        let graph = Graph::from_spec(&self.graph);
        for (i, a) in self.agents.iter().enumerate() {
            if !matches!(a.model, ModelSpec::Quadrotor6Dof { mass: Some(_), inertia: Some(_), .. }) {
                return Err(ScenarioError::invalid(
                    format!("agents[{i}].model.kind"),
                    a.model.name(),
                    "Chapter 4's law flies a 6-DOF quadrotor (kind = \"quadrotor_6dof\") with mass and inertia",
                ));
            }
            if a.u_min.len() != 4 || a.u_max.len() != 4 {
                return Err(ScenarioError::invalid(format!("agents[{i}].u_min"), a.u_min.len(), "the wrench (u_F, u_τ) has 4 entries"));
            }
            if graph.pinning.get(i).is_none_or(|b| *b <= 0.0) {
                return Err(ScenarioError::invalid(
                    format!("graph.pinning[{i}]"),
                    graph.pinning.get(i).copied().unwrap_or(0.0),
                    "Chapter 4's vehicle reads its reference over the pinning edge: must be > 0",
                ));
            }
        }
        Ok(())
    }
}

impl Scenario {
    /// `[leader].waypoints`: rows (t, x, y, z) from t = 0, times increasing, on the constant-velocity
    /// exosystem (ζ, v) with ξ₀(0) the path's first state.
    pub(super) fn validate_waypoints(&self) -> Check {
        let (w, l) = (&self.leader.waypoints, &self.leader);
        if w.is_empty() {
            return Ok(());
        }
        let cv = (0..6).all(|r| (0..6).all(|c| l.s0.get(r).and_then(|row| row.get(c)) == Some(&if c == r + 3 { 1.0 } else { 0.0 })));
        if !cv {
            return Err(ScenarioError::invalid(
                "leader.s0",
                &l.s0,
                "a waypoint path needs the constant-velocity exosystem [[0, I], [0, 0]] on (ζ, v)",
            ));
        }
        if w.len() < 2 || w[0][0] != 0.0 || w.iter().flatten().any(|v| !v.is_finite()) || w.windows(2).any(|p| p[1][0] <= p[0][0]) {
            return Err(ScenarioError::invalid(
                "leader.waypoints",
                w,
                "needs ≥ 2 finite rows (t, x, y, z) from t = 0 with increasing times",
            ));
        }
        let start = crate::leader::waypoint_state(w, 0.0).unwrap_or([f64::NAN; 6]);
        if l.xi0.iter().zip(&start).any(|(a, b)| (a - b).abs() > 1e-9) {
            return Err(ScenarioError::invalid("leader.xi0", &l.xi0, format!("must be the path's state at t = 0, {start:?}")));
        }
        Ok(())
    }
}
