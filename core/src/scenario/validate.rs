//! Checks that run before any process starts. Every error names the field path and the value.

use super::{ModelSpec, Scenario, ScenarioError};
use crate::graph::Graph;
use crate::model::{Dynamics, PlantModel, StrictFeedback};

pub(super) type Check = Result<(), ScenarioError>;

pub(super) fn positive(field: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, v, "must be a finite number > 0"))
    }
}

pub(super) fn non_negative(field: &str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, v, "must be a finite number ≥ 0"))
    }
}

pub(super) fn finite_vec(field: &str, v: &[f64], len: usize) -> Check {
    if v.len() != len {
        return Err(ScenarioError::invalid(field, v, format!("must have length {len}, has {}", v.len())));
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ScenarioError::invalid(format!("{field}[{i}]"), v[i], "must be finite")),
        None => Ok(()),
    }
}

fn square(field: &str, rows: &[Vec<f64>], n: usize) -> Check {
    if rows.len() != n {
        return Err(ScenarioError::invalid(field, rows.len(), format!("must have {n} rows")));
    }
    for (i, r) in rows.iter().enumerate() {
        finite_vec(&format!("{field}[{i}]"), r, n)?;
    }
    Ok(())
}

/// A 6-DOF quadrotor's parameters: mass and inertia given (or Table 5.1's), every one > 0.
fn validate_six_dof(p: &str, spec: ModelSpec) -> Check {
    let ModelSpec::Quadrotor6Dof { mass, inertia, gravity, arm, kappa, thrust_bound, .. } = spec else { return Ok(()) };
    let table = "Table 5.1 gives UAVs 1..=4 only: set it for this agent";
    let mass = mass.ok_or_else(|| ScenarioError::invalid(format!("{p}.model.mass"), mass, table))?;
    let inertia = inertia.ok_or_else(|| ScenarioError::invalid(format!("{p}.model.inertia"), inertia, table))?;
    positive(&format!("{p}.model.mass"), mass)?;
    for (c, j) in inertia.iter().enumerate() {
        positive(&format!("{p}.model.inertia[{c}]"), *j)?;
    }
    positive(&format!("{p}.model.gravity"), gravity)?;
    positive(&format!("{p}.model.arm"), arm)?;
    positive(&format!("{p}.model.kappa"), kappa)?;
    positive(&format!("{p}.model.thrust_bound"), thrust_bound)
}

/// Whether `k` is (numerically) a positive integer multiple ratio a/b.
pub(super) fn multiple(a: f64, b: f64) -> bool {
    let r = a / b;
    r >= 1.0 - 1e-9 && (r - r.round()).abs() < 1e-6
}

impl Scenario {
    /// Validates every table ([`Scenario::validate_world`], then the law's:
    /// [`Scenario::validate_chapter5`] when `[chapter5]` is present, else
    /// [`Scenario::validate_chapter6`]); the first problem found is returned.
    pub fn validate(&self) -> Check {
        self.validate_world()?;
        self.validate_law()
    }

    /// The checks of the law the scenario selects.
    pub fn validate_law(&self) -> Check {
        match self.law() {
            super::Law::Chapter3 => self.validate_chapter3(),
            super::Law::Chapter5 => self.validate_chapter5(),
            super::Law::Chapter4 => self.validate_chapter4(),
            super::Law::Chapter6 if self.chapter5.is_some() => {
                self.validate_onboard_under_chapter6()?;
                self.validate_chapter6()
            }
            super::Law::Chapter6 => self.validate_chapter6(),
        }
    }

    /// What the world needs: name, clocks, leader, agents and their models, graph, links and
    /// `[[faults]]` (any model, the 6-DOF quadrotor included).
    pub fn validate_world(&self) -> Check {
        if self.name.is_empty() || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(ScenarioError::invalid("name", &self.name, "must be non-empty ASCII letters, digits, '-' or '_'"));
        }
        positive("duration", self.duration)?;
        self.validate_timing()?;
        if self.agents.is_empty() {
            return Err(ScenarioError::invalid("agents", 0, "needs at least one follower"));
        }
        let nx = self.leader.xi0.len();
        if nx == 0 {
            return Err(ScenarioError::invalid("leader.xi0", &self.leader.xi0, "must not be empty"));
        }
        finite_vec("leader.xi0", &self.leader.xi0, nx)?;
        square("leader.s0", &self.leader.s0, nx)?;
        if let Some(c0) = &self.leader.output {
            if c0.is_empty() {
                return Err(ScenarioError::invalid("leader.output", c0.len(), "must have at least one row"));
            }
            for (i, r) in c0.iter().enumerate() {
                finite_vec(&format!("leader.output[{i}]"), r, nx)?;
            }
        }
        let nx = self.leader.reference_dim();
        self.validate_waypoints()?;
        for (i, a) in self.agents.iter().enumerate() {
            self.validate_agent(i, a, nx)?;
        }
        self.validate_graph()?;
        self.validate_links()?;
        self.validate_disturbances()?;
        self.validate_faults()
    }

    /// What Chapter 6's law (the only law the schedulers run) needs: every agent of the form
    /// (6.1), the observer, the controller and the work bounds. The 6-DOF quadrotor has no form
    /// (6.1) and is refused here until Chapter 5's law exists.
    pub fn validate_chapter6(&self) -> Check {
        if self.leader.output.is_some() {
            return Err(ScenarioError::invalid(
                "leader.output",
                "given",
                "Chapter 6's observer tracks ξ₀ itself: only Chapter 3 takes an output map",
            ));
        }
        for (i, a) in self.agents.iter().enumerate() {
            if self.chapter6_model(i).is_err() {
                return Err(ScenarioError::invalid(
                    format!("agents[{i}].model.kind"),
                    a.model.name(),
                    "has no strict-feedback form (6.1), which Chapter 6's law needs (add a [chapter5] table: Chapter 5's law, or with outer = \"chapter6\" Chapter 6's law over Chapter 5's onboard layers)",
                ));
            }
            self.validate_outer_bounds(i, a)?;
        }
        self.validate_observer(self.leader.xi0.len())?;
        self.validate_controller()?;
        self.validate_costs()
    }

    fn validate_timing(&self) -> Check {
        let t = &self.timing;
        positive("timing.world_dt", t.world_dt)?;
        positive("timing.comm_dt", t.comm_dt)?;
        positive("timing.mpc_dt", t.mpc_dt)?;
        positive("timing.tick_deadline", t.tick_deadline)?;
        if !multiple(t.comm_dt, t.world_dt) {
            return Err(ScenarioError::invalid(
                "timing.comm_dt",
                t.comm_dt,
                format!("must be a whole multiple of timing.world_dt = {}", t.world_dt),
            ));
        }
        if !multiple(t.mpc_dt, t.comm_dt) {
            return Err(ScenarioError::invalid(
                "timing.mpc_dt",
                t.mpc_dt,
                format!("must be a whole multiple of timing.comm_dt = {}", t.comm_dt),
            ));
        }
        Ok(())
    }

    fn validate_agent(&self, i: usize, a: &super::AgentSpec, nx: usize) -> Check {
        let p = format!("agents[{i}]");
        if let ModelSpec::Uav { mass, gravity } = a.model {
            positive(&format!("{p}.model.mass"), mass)?;
            positive(&format!("{p}.model.gravity"), gravity)?;
        }
        validate_six_dof(&p, a.model)?;
        let m = PlantModel::new(a.model);
        if m.reference_dim() != nx {
            return Err(ScenarioError::invalid(
                format!("{p}.model"),
                a.model,
                format!("tracks a leader of dimension {} but the leader's reference (xi0, or output's rows) has {nx}", m.reference_dim()),
            ));
        }
        finite_vec(&format!("{p}.x0"), &a.x0, m.nx())?;
        finite_vec(&format!("{p}.displacement"), &a.displacement, nx)?;
        finite_vec(&format!("{p}.u_min"), &a.u_min, m.nu())?;
        finite_vec(&format!("{p}.u_max"), &a.u_max, m.nu())?;
        for c in 0..m.nu() {
            if a.u_min[c] >= a.u_max[c] {
                return Err(ScenarioError::invalid(
                    format!("{p}.u_min[{c}]"),
                    a.u_min[c],
                    format!("must be below u_max[{c}] = {}", a.u_max[c]),
                ));
            }
        }
        if let ModelSpec::Uav { mass, gravity } = a.model {
            if mass * gravity + a.u_min[0] <= 0.0 {
                return Err(ScenarioError::invalid(format!("{p}.u_min[0]"), a.u_min[0], "thrust m·g + u_F,min must stay positive"));
            }
            for c in 1..3 {
                if a.u_min[c] >= 0.0 || a.u_max[c] <= 0.0 || a.u_max[c].max(-a.u_min[c]) >= std::f64::consts::FRAC_PI_2 {
                    return Err(ScenarioError::invalid(
                        format!("{p}.u_max[{c}]"),
                        a.u_max[c],
                        "tilt bounds must contain 0 and stay within ±π/2",
                    ));
                }
            }
            if a.u_min[3] > 0.0 || a.u_max[3] < 0.0 {
                return Err(ScenarioError::invalid(format!("{p}.u_min[3]"), a.u_min[3], "yaw bounds must contain ψ = 0"));
            }
        } else if !a.model.has_rotors() && (a.u_min[0] > 0.0 || a.u_max[0] < 0.0) {
            return Err(ScenarioError::invalid(format!("{p}.u_min"), &a.u_min, "bounds must contain 0 (3.19)"));
        }
        Ok(())
    }

    fn validate_links(&self) -> Check {
        let graph = Graph::from_spec(&self.graph);
        let edges = graph.edges();
        for (k, f) in self.links.faults.iter().enumerate() {
            let p = format!("links.faults[{k}]");
            let e = crate::graph::Edge { from: f.edge[0], to: f.edge[1] };
            if !edges.contains(&e) {
                return Err(ScenarioError::invalid(
                    format!("{p}.edge"),
                    f.edge,
                    "is not an edge of the graph (from 0 = leader; agents count from 1)",
                ));
            }
            if self.links.faults[..k].iter().any(|g| g.edge == f.edge) {
                return Err(ScenarioError::invalid(format!("{p}.edge"), f.edge, "is listed twice"));
            }
            for (name, v) in [("amplitude", f.amplitude), ("omega", f.omega), ("phase", f.phase), ("bias", f.bias)] {
                if !v.is_finite() {
                    return Err(ScenarioError::invalid(format!("{p}.{name}"), v, "must be finite"));
                }
            }
            positive(&format!("{p}.rand_interval"), f.rand_interval)?;
            // Assumption 6.2: the faulty weight keeps the sign of the nominal one.
            let worst = graph.weight(e) + f.bias - f.amplitude.abs();
            if worst <= 0.0 {
                return Err(ScenarioError::invalid(
                    format!("{p}.amplitude"),
                    f.amplitude,
                    format!("weight could reach {worst} ≤ 0 and change sign (Assumption 6.2)"),
                ));
            }
        }
        if let Some(r) = &self.links.rule {
            positive("links.rule.rand_interval", r.rand_interval)?;
            let lightest = edges.iter().map(|e| graph.weight(*e)).fold(f64::INFINITY, f64::min);
            let worst = lightest + r.bias - r.amplitude.abs();
            if worst <= 0.0 || !r.amplitude.is_finite() || !r.omega.is_finite() {
                return Err(ScenarioError::invalid(
                    "links.rule.amplitude",
                    r.amplitude,
                    format!("the lightest edge could reach {worst} ≤ 0 and change sign (Assumption 6.2)"),
                ));
            }
        }
        Ok(())
    }

    fn validate_observer(&self, nx: usize) -> Check {
        let Some(o) = &self.observer else {
            return Err(ScenarioError::invalid("observer", "missing", "Chapter 6's law needs the [observer] table (6.6)-(6.13)"));
        };
        positive("observer.c_xi", o.c_xi)?;
        if !(o.c_s0 >= 1.0 && o.c_s0.is_finite()) {
            return Err(ScenarioError::invalid("observer.c_s0", o.c_s0, "must be ≥ 1 (6.8)"));
        }
        if !(o.c_delta0 >= 1.0 && o.c_delta0.is_finite()) {
            return Err(ScenarioError::invalid("observer.c_delta0", o.c_delta0, "must be ≥ 1 (6.11)"));
        }
        if let Some(v) = &o.xi_hat0 {
            finite_vec("observer.xi_hat0", v, nx)?;
        }
        if let Some(v) = &o.delta_hat0 {
            finite_vec("observer.delta_hat0", v, nx)?;
        }
        if let Some(s) = &o.s_hat0 {
            square("observer.s_hat0", s, nx)?;
        }
        if o.substeps == 0 {
            return Err(ScenarioError::invalid("observer.substeps", o.substeps, "must be ≥ 1"));
        }
        Ok(())
    }

    pub(super) fn validate_controller(&self) -> Check {
        let c = &self.controller;
        let chapter6 = |i: usize| {
            let spec = self.agents[i].model;
            self.chapter6_model(i).map_err(|e| ScenarioError::invalid(format!("agents[{i}].model.kind"), spec.name(), e.to_string()))
        };
        let model = chapter6(0)?;
        positive("controller.horizon", c.horizon)?;
        if c.horizon < self.timing.mpc_dt - 1e-12 {
            return Err(ScenarioError::invalid(
                "controller.horizon",
                c.horizon,
                format!("T must be ≥ δ = timing.mpc_dt = {}", self.timing.mpc_dt),
            ));
        }
        if !multiple(c.horizon, self.timing.mpc_dt) {
            return Err(ScenarioError::invalid("controller.horizon", c.horizon, "must be a whole multiple of timing.mpc_dt"));
        }
        positive("controller.c", c.c)?;
        non_negative("controller.k_s", c.k_s)?;
        for (i, a) in self.agents.iter().enumerate() {
            let m = chapter6(i)?;
            if (m.n(), m.r(), m.nu()) != (model.n(), model.r(), model.nu()) {
                return Err(ScenarioError::invalid(
                    format!("agents[{i}].model"),
                    a.model,
                    "all agents share one controller table, so their dimensions must match",
                ));
            }
        }
        finite_vec("controller.lambda", &c.lambda, model.r() - 1)?;
        for (i, l) in c.lambda.iter().enumerate() {
            positive(&format!("controller.lambda[{i}]"), *l)?;
        }
        finite_vec("controller.q", &c.q, model.n())?;
        for (i, q) in c.q.iter().enumerate() {
            positive(&format!("controller.q[{i}]"), *q)?;
        }
        finite_vec("controller.r", &c.r, model.nu())?;
        for (i, r) in c.r.iter().enumerate() {
            non_negative(&format!("controller.r[{i}]"), *r)?;
        }
        if c.quadrature == 0 {
            return Err(ScenarioError::invalid("controller.quadrature", c.quadrature, "must be ≥ 1"));
        }
        positive("controller.solver.tol", c.solver.tol)?;
        if let Some(limit) = c.solver.time_limit {
            positive("controller.solver.time_limit", limit)?;
        }
        if c.solver.max_iter == 0 {
            return Err(ScenarioError::invalid("controller.solver.max_iter", 0, "must be ≥ 1"));
        }
        Ok(())
    }
}
