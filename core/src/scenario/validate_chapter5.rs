//! What Chapter 5's layers need (spec §2): 6-DOF quadrotors tracking a translational leader
//! (ζ₀, v₀), gains of Table 5.3 per agent, and an inner period that fits the world step and the
//! period; for Chapter 5's outer layer also one round per period (`comm_dt = mpc_dt`).

use super::chapter5_spec::{d_mult_box, d_tilt, d_yaw};
use super::validate::{finite_vec, multiple, non_negative, positive, Check};
use super::{AssumedInputs, Chapter5Spec, ModelSpec, Scenario, ScenarioError};

/// A positive entry per agent in `chapter5.<name>`.
fn per_agent_positive(name: &str, v: &[f64], m: usize) -> Check {
    let field = format!("chapter5.{name}");
    finite_vec(&field, v, m)?;
    for (i, g) in v.iter().enumerate() {
        positive(&format!("{field}[{i}]"), *g)?;
    }
    Ok(())
}

impl Scenario {
    /// Chapter 5's checks (its onboard layers and its outer layer); the first problem found is
    /// returned.
    pub fn validate_chapter5(&self) -> Check {
        let c5 = self.validate_onboard()?;
        let m = self.n_agents();
        let t = &self.timing;
        if (t.comm_dt - t.mpc_dt).abs() > 1e-12 {
            return Err(ScenarioError::invalid(
                "timing.mpc_dt",
                t.mpc_dt,
                format!("Chapter 5 has one round per period (5.19): must equal timing.comm_dt = {}", t.comm_dt),
            ));
        }
        per_agent_positive("lambda", &c5.lambda, m)?;
        per_agent_positive("c_zeta", &c5.c_zeta, m)?;
        finite_vec("chapter5.bias_bound", &c5.bias_bound, m)?;
        for (i, b) in c5.bias_bound.iter().enumerate() {
            non_negative(&format!("chapter5.bias_bound[{i}]"), *b)?;
            if let ModelSpec::Quadrotor6Dof { thrust_bound, .. } = self.agents[i].model {
                if 2.0 * b >= thrust_bound {
                    return Err(ScenarioError::invalid(
                        format!("chapter5.bias_bound[{i}]"),
                        b,
                        format!("leaves an empty thrust set (5.4) [ϑ̄, F̄ − ϑ̄] with F̄ = {thrust_bound}"),
                    ));
                }
            }
        }
        let required = |name: &str| ScenarioError::invalid(format!("chapter5.{name}"), "missing", "Chapter 5's outer layer needs it");
        non_negative("chapter5.k_zeta", c5.k_zeta.ok_or_else(|| required("k_zeta"))?)?;
        for (name, v) in [("k_zeta_add", c5.k_zeta_add), ("k_zeta_mismatch", c5.k_zeta_mismatch)] {
            for (i, g) in v.ok_or_else(|| required(name))?.iter().enumerate() {
                non_negative(&format!("chapter5.{name}[{i}]"), *g)?;
            }
        }
        for (name, v) in [("tilt_max", c5.tilt_max), ("yaw_max", c5.yaw_max)] {
            positive(&format!("chapter5.{name}"), v)?;
            if v >= std::f64::consts::FRAC_PI_2 {
                return Err(ScenarioError::invalid(format!("chapter5.{name}"), v, "must stay below π/2"));
            }
        }
        let [lo, hi] = c5.outer_mult_box;
        positive("chapter5.outer_mult_box[0]", lo)?;
        if !(hi.is_finite() && hi > lo) {
            return Err(ScenarioError::invalid(
                "chapter5.outer_mult_box[1]",
                hi,
                format!("must be finite and above outer_mult_box[0] = {lo}"),
            ));
        }
        self.validate_chapter5_controller()
    }

    /// The onboard angle and rate layers of `[chapter5]`, whichever outer layer runs: every
    /// vehicle a 6-DOF quadrotor, c_η and c_ω per agent, the rate gains and the inner period.
    pub fn validate_onboard(&self) -> Result<&Chapter5Spec, ScenarioError> {
        let Some(c5) = &self.chapter5 else {
            return Err(ScenarioError::invalid("chapter5", "missing", "Chapter 5's layers need the [chapter5] table"));
        };
        for (i, a) in self.agents.iter().enumerate() {
            if !matches!(a.model, ModelSpec::Quadrotor6Dof { .. }) {
                return Err(ScenarioError::invalid(
                    format!("agents[{i}].model.kind"),
                    a.model.name(),
                    "Chapter 5's layers fly 6-DOF quadrotors (kind = \"quadrotor_6dof\")",
                ));
            }
        }
        let m = self.n_agents();
        per_agent_positive("c_eta", &c5.c_eta, m)?;
        per_agent_positive("c_omega", &c5.c_omega, m)?;
        for (name, v) in [("k_omega", &c5.k_omega), ("k_omega_add", &c5.k_omega_add)] {
            for (i, g) in v.iter().enumerate() {
                non_negative(&format!("chapter5.{name}[{i}]"), *g)?;
            }
        }
        let t = &self.timing;
        positive("chapter5.inner_period", c5.inner_period)?;
        if !multiple(c5.inner_period, t.world_dt) || !multiple(t.comm_dt, c5.inner_period) {
            return Err(ScenarioError::invalid(
                "chapter5.inner_period",
                c5.inner_period,
                format!("must be a whole multiple of timing.world_dt = {} and divide timing.comm_dt = {}", t.world_dt, t.comm_dt),
            ));
        }
        Ok(c5)
    }

    /// With `outer = "chapter6"`, the onboard layers and none of Chapter 5's outer-layer fields
    /// (Chapter 6's `[observer]` and `[controller]` are checked by `validate_chapter6`).
    pub fn validate_onboard_under_chapter6(&self) -> Check {
        let c5 = self.validate_onboard()?;
        let outer_fields = [
            ("lambda", !c5.lambda.is_empty()),
            ("c_zeta", !c5.c_zeta.is_empty()),
            ("bias_bound", !c5.bias_bound.is_empty()),
            ("k_zeta", c5.k_zeta.is_some()),
            ("k_zeta_add", c5.k_zeta_add.is_some()),
            ("k_zeta_mismatch", c5.k_zeta_mismatch.is_some()),
            ("tilt_max", c5.tilt_max != d_tilt()),
            ("yaw_max", c5.yaw_max != d_yaw()),
            ("assumed_inputs", c5.assumed_inputs != AssumedInputs::default()),
            ("outer_mult_box", c5.outer_mult_box != d_mult_box()),
            ("anti_windup", !c5.anti_windup),
        ];
        if let Some((name, _)) = outer_fields.iter().find(|(_, set)| *set) {
            return Err(ScenarioError::invalid(
                format!("chapter5.{name}"),
                "set",
                "belongs to Chapter 5's outer layer, which outer = \"chapter6\" does not run (Chapter 6's [controller] and the agents' u_min/u_max set that layer): leave it out",
            ));
        }
        Ok(())
    }

    fn validate_chapter5_controller(&self) -> Check {
        self.validate_layered_controller("Chapter 5 sets these per agent: chapter5.lambda and chapter5.c_zeta")
    }

    /// `[controller]` of a law whose sliding gains live in its own table (`why` says where):
    /// no `lambda`/`c`, the horizon, Q (3), R (4) and the solver.
    pub(super) fn validate_layered_controller(&self, why: &str) -> Check {
        let c = &self.controller;
        if !c.lambda.is_empty() || c.c != 0.0 {
            return Err(ScenarioError::invalid(
                if c.lambda.is_empty() { "controller.c" } else { "controller.lambda" },
                if c.lambda.is_empty() { format!("{}", c.c) } else { format!("{:?}", c.lambda) },
                why,
            ));
        }
        positive("controller.horizon", c.horizon)?;
        if !multiple(c.horizon, self.timing.mpc_dt) {
            return Err(ScenarioError::invalid("controller.horizon", c.horizon, "must be a whole multiple of timing.mpc_dt"));
        }
        finite_vec("controller.q", &c.q, 3)?;
        for (i, q) in c.q.iter().enumerate() {
            positive(&format!("controller.q[{i}]"), *q)?;
        }
        finite_vec("controller.r", &c.r, 4)?;
        for (i, r) in c.r.iter().enumerate() {
            non_negative(&format!("controller.r[{i}]"), *r)?;
        }
        positive("controller.solver.tol", c.solver.tol)?;
        if c.solver.max_iter == 0 {
            return Err(ScenarioError::invalid("controller.solver.max_iter", 0, "must be ≥ 1"));
        }
        self.validate_costs()
    }
}

impl Scenario {
    /// Agent `i`'s command bounds as Chapter 6's outer layer sees them. A 6-DOF vehicle's
    /// command is its onboard setpoint (F, φᵈ, θᵈ, ψᵈ): F must bracket the hover thrust m·g (the
    /// outer model's u_F = F − m·g has 0 inside) and stay within (5.2), the angles contain 0
    /// inside ±π/2. Other models are checked with the world (`validate_agent`).
    pub(super) fn validate_outer_bounds(&self, i: usize, a: &super::AgentSpec) -> Check {
        let ModelSpec::Quadrotor6Dof { thrust_bound, .. } = a.model else { return Ok(()) };
        let p = format!("agents[{i}]");
        let hover = a.model.outer_thrust_offset();
        if !(a.u_min[0] >= 0.0 && a.u_min[0] < hover) {
            return Err(ScenarioError::invalid(
                format!("{p}.u_min[0]"),
                a.u_min[0],
                format!("the thrust setpoint's lower bound must lie in [0, m·g = {hover})"),
            ));
        }
        if !(a.u_max[0] > hover && a.u_max[0] <= thrust_bound) {
            return Err(ScenarioError::invalid(
                format!("{p}.u_max[0]"),
                a.u_max[0],
                format!("the thrust setpoint's upper bound must lie in (m·g = {hover}, F̄ = {thrust_bound}] (5.2)"),
            ));
        }
        for c in 1..4 {
            if a.u_min[c] > 0.0 || a.u_max[c] < 0.0 || a.u_max[c].max(-a.u_min[c]) >= std::f64::consts::FRAC_PI_2 {
                return Err(ScenarioError::invalid(
                    format!("{p}.u_max[{c}]"),
                    a.u_max[c],
                    "angle bounds must contain 0 and stay within ±π/2",
                ));
            }
        }
        Ok(())
    }
}
