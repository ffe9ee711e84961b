//! What Chapter 5's law needs (spec §2): 6-DOF quadrotors tracking a translational leader
//! (ζ₀, v₀), one outer round per period (`comm_dt = mpc_dt`), per-agent gains of Table 5.3, and
//! an inner period that fits the world step and the period.

use super::validate::{finite_vec, multiple, non_negative, positive, Check};
use super::{ModelSpec, Scenario, ScenarioError};

impl Scenario {
    /// Chapter 5's checks; the first problem found is returned.
    pub fn validate_chapter5(&self) -> Check {
        let Some(c5) = &self.chapter5 else {
            return Err(ScenarioError::invalid("chapter5", "missing", "Chapter 5's law needs the [chapter5] table"));
        };
        let m = self.n_agents();
        for (i, a) in self.agents.iter().enumerate() {
            if !matches!(a.model, ModelSpec::Quadrotor6Dof { .. }) {
                return Err(ScenarioError::invalid(
                    format!("agents[{i}].model.kind"),
                    a.model.name(),
                    "Chapter 5's law flies 6-DOF quadrotors (kind = \"quadrotor_6dof\")",
                ));
            }
        }
        let t = &self.timing;
        if (t.comm_dt - t.mpc_dt).abs() > 1e-12 {
            return Err(ScenarioError::invalid(
                "timing.mpc_dt",
                t.mpc_dt,
                format!("Chapter 5 has one round per period (5.19): must equal timing.comm_dt = {}", t.comm_dt),
            ));
        }
        for (name, v) in [("lambda", &c5.lambda), ("c_zeta", &c5.c_zeta), ("c_eta", &c5.c_eta), ("c_omega", &c5.c_omega)] {
            let field = format!("chapter5.{name}");
            finite_vec(&field, v, m)?;
            for (i, g) in v.iter().enumerate() {
                positive(&format!("{field}[{i}]"), *g)?;
            }
        }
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
        non_negative("chapter5.k_zeta", c5.k_zeta)?;
        for (name, v) in [
            ("k_zeta_add", &c5.k_zeta_add),
            ("k_zeta_mismatch", &c5.k_zeta_mismatch),
            ("k_omega", &c5.k_omega),
            ("k_omega_add", &c5.k_omega_add),
        ] {
            for (i, g) in v.iter().enumerate() {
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
        positive("chapter5.inner_period", c5.inner_period)?;
        if !multiple(c5.inner_period, t.world_dt) || !multiple(t.comm_dt, c5.inner_period) {
            return Err(ScenarioError::invalid(
                "chapter5.inner_period",
                c5.inner_period,
                format!("must be a whole multiple of timing.world_dt = {} and divide timing.comm_dt = {}", t.world_dt, t.comm_dt),
            ));
        }
        self.validate_chapter5_controller()
    }

    fn validate_chapter5_controller(&self) -> Check {
        let c = &self.controller;
        if !c.lambda.is_empty() || c.c != 0.0 {
            return Err(ScenarioError::invalid(
                if c.lambda.is_empty() { "controller.c" } else { "controller.lambda" },
                if c.lambda.is_empty() { format!("{}", c.c) } else { format!("{:?}", c.lambda) },
                "Chapter 5 sets these per agent: chapter5.lambda and chapter5.c_zeta",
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
