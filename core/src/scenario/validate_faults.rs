//! Validation of `[[faults]]`: targets, windows, link-fault parameters, process faults that
//! the lockstep can execute, and actuator faults on vehicles with rotors.

use super::validate::{positive, Check};
use super::{Scenario, ScenarioError};
use crate::graph::Graph;

impl Scenario {
    pub(super) fn validate_faults(&self) -> Check {
        use super::{FaultKind as K, FaultTarget as T};
        let graph = Graph::from_spec(&self.graph);
        let edges = graph.edges();
        let m = self.n_agents();
        for (k, f) in self.faults.iter().enumerate() {
            let p = format!("faults[{k}]");
            match f.target {
                T::Edge(e) if !edges.contains(&crate::graph::Edge { from: e[0], to: e[1] }) => {
                    return Err(ScenarioError::invalid(format!("{p}.target.edge"), e, "is not an edge of the graph"));
                }
                T::Agent(a) if a == 0 || a > m => {
                    return Err(ScenarioError::invalid(format!("{p}.target.agent"), a, format!("must be in 1..={m}")))
                }
                T::AllEdges(false) => return Err(ScenarioError::invalid(format!("{p}.target.all_edges"), false, "must be true")),
                _ => {}
            }
            if let Some([a, b]) = f.window {
                if !(a.is_finite() && b.is_finite() && a >= 0.0 && b >= a) {
                    return Err(ScenarioError::invalid(format!("{p}.window"), [a, b], "must be [start, end] with 0 ≤ start ≤ end"));
                }
            }
            match &f.fault {
                K::Crash | K::Hang | K::Restart => self.validate_process_fault(&p, f)?,
                K::Actuator { loss, bias } => self.validate_actuator_fault(&p, k, f, loss, bias)?,
                K::Input { theta, offset, .. } => self.validate_input_fault(&p, k, f, theta, offset)?,
                _ => validate_link_fault(&p, f, &graph)?,
            }
        }
        Ok(())
    }

    /// A crash, hang or restart: aimed at one agent; a restart needs an earlier crash or hang of
    /// it, and after a hang it must come once the hang is detected (at the first sync tick at or
    /// after it, when the world gives the agent up), since only then is the agent gone.
    fn validate_process_fault(&self, p: &str, f: &super::FaultSpec) -> Check {
        use super::{FaultKind as K, FaultTarget as T};
        let T::Agent(a) = f.target else {
            return Err(ScenarioError::invalid(
                format!("{p}.target"),
                f.target,
                format!("a {} fault needs target = {{ agent = i }}", f.fault.name()),
            ));
        };
        if !matches!(f.fault, K::Restart) {
            return Ok(());
        }
        // The tick the lockstep executes the fault at (`faults::process_events`).
        let tick = |g: &super::FaultSpec| crate::faults::ticks_of(self, g.window).0;
        let start = tick(f);
        let earlier = self.faults.iter().filter(|g| matches!(g.fault, K::Crash | K::Hang) && g.target == T::Agent(a) && tick(g) < start);
        let Some(last) = earlier.max_by_key(|g| tick(g)) else {
            return Err(ScenarioError::invalid(
                format!("{p}.window"),
                f.window,
                format!("restart of agent {a} needs an earlier crash or hang of it"),
            ));
        };
        let gone = match last.fault {
            K::Hang => (tick(last)..).find(|&k| self.is_sync_tick(k)).unwrap_or(tick(last)),
            _ => tick(last),
        };
        if start <= gone {
            let t = gone as f64 * self.timing.comm_dt;
            return Err(ScenarioError::invalid(
                format!("{p}.window"),
                f.window,
                format!("agent {a} hangs before it and is given up only at the sync tick of t = {t} s: restart it after that"),
            ));
        }
        Ok(())
    }
}

impl Scenario {
    /// An actuator fault: aimed at one agent whose model has rotors, each loss in [0, 1), each
    /// bias finite, a window of positive length that overlaps no other actuator fault of it.
    fn validate_actuator_fault(&self, p: &str, k: usize, f: &super::FaultSpec, loss: &[f64; 4], bias: &[f64; 4]) -> Check {
        let super::FaultTarget::Agent(a) = f.target else {
            return Err(ScenarioError::invalid(format!("{p}.target"), f.target, "an actuator fault needs target = { agent = i }"));
        };
        let model = self.agents[a - 1].model;
        if !model.has_rotors() {
            return Err(ScenarioError::invalid(
                format!("{p}.target.agent"),
                a,
                format!("agent {a}'s model `{}` has no rotors (an actuator fault needs `quadrotor_6dof`)", model.name()),
            ));
        }
        for j in 0..4 {
            if !(0.0..1.0).contains(&loss[j]) {
                return Err(ScenarioError::invalid(format!("{p}.fault.loss[{j}]"), loss[j], "must be in [0, 1)"));
            }
            if !bias[j].is_finite() {
                return Err(ScenarioError::invalid(format!("{p}.fault.bias[{j}]"), bias[j], "must be finite (N)"));
            }
        }
        let span = |g: &super::FaultSpec| g.window.unwrap_or([0.0, f64::INFINITY]);
        let [start, end] = span(f);
        if end <= start {
            return Err(ScenarioError::invalid(format!("{p}.window"), f.window, "an actuator fault needs start < end"));
        }
        let same = |g: &super::FaultSpec| matches!(g.fault, super::FaultKind::Actuator { .. }) && g.target == f.target;
        if let Some(j) = self.faults[..k].iter().position(|g| same(g) && span(g)[0] < end && start < span(g)[1]) {
            return Err(ScenarioError::invalid(
                format!("{p}.window"),
                f.window,
                format!("overlaps faults[{j}], an actuator fault of agent {a}"),
            ));
        }
        Ok(())
    }
}

impl Scenario {
    /// Chapter 3's input fault: aimed at one vehicle without rotors, one Θ entry (> 0) and one
    /// ϑ⁰ entry (finite) per input channel, start < end, not overlapping another of its kind.
    fn validate_input_fault(&self, p: &str, k: usize, f: &super::FaultSpec, theta: &[f64], offset: &[f64]) -> Check {
        let super::FaultTarget::Agent(a) = f.target else {
            return Err(ScenarioError::invalid(format!("{p}.target"), f.target, "an input fault needs target = { agent = i }"));
        };
        let spec = &self.agents[a - 1];
        if spec.model.has_rotors() {
            return Err(ScenarioError::invalid(format!("{p}.fault.kind"), "input", "a vehicle with rotors takes kind = \"actuator\""));
        }
        let nu = crate::model::PlantModel::new(spec.model);
        let nu = crate::model::Dynamics::nu(&nu);
        super::validate::finite_vec(&format!("{p}.fault.theta"), theta, nu)?;
        for (c, t) in theta.iter().enumerate() {
            positive(&format!("{p}.fault.theta[{c}]"), *t)?;
        }
        if !offset.is_empty() {
            super::validate::finite_vec(&format!("{p}.fault.offset"), offset, nu)?;
        }
        let span = |g: &super::FaultSpec| g.window.unwrap_or([0.0, f64::INFINITY]);
        let [start, end] = span(f);
        if end <= start {
            return Err(ScenarioError::invalid(format!("{p}.window"), f.window, "an input fault needs start < end"));
        }
        let same = |g: &super::FaultSpec| matches!(g.fault, super::FaultKind::Input { .. }) && g.target == f.target;
        if let Some(j) = self.faults[..k].iter().position(|g| same(g) && span(g)[0] < end && start < span(g)[1]) {
            return Err(ScenarioError::invalid(
                format!("{p}.window"),
                f.window,
                format!("overlaps faults[{j}], an input fault of agent {a}"),
            ));
        }
        Ok(())
    }
}

/// A link fault's parameters: probabilities in [0, 1], bit counts, delays, and weight faults that
/// keep every covered weight positive (Assumption 6.2) unless sign flips are asked for.
fn validate_link_fault(p: &str, f: &super::FaultSpec, graph: &Graph) -> Check {
    use super::FaultKind as K;
    let prob = |name: &str, v: f64| {
        if (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            Err(ScenarioError::invalid(format!("{p}.fault.{name}"), v, "must be a probability in [0, 1]"))
        }
    };
    match &f.fault {
        K::Drop { p: q } => prob("p", *q)?,
        K::Corrupt { p: q, bits } => {
            prob("p", *q)?;
            if *bits == 0 || *bits > 64 {
                return Err(ScenarioError::invalid(format!("{p}.fault.bits"), bits, "must be in 1..=64"));
            }
        }
        K::BurstDrop { p_good_to_bad, p_bad_to_good, loss_good, loss_bad } => {
            prob("p_good_to_bad", *p_good_to_bad)?;
            prob("p_bad_to_good", *p_bad_to_good)?;
            prob("loss_good", *loss_good)?;
            prob("loss_bad", *loss_bad)?;
        }
        // Widened: `ticks + jitter` in u32 wraps (4294967295 + 1 = 0 passed the check).
        K::Delay { ticks, jitter } if u64::from(*ticks) + u64::from(*jitter) > 1000 => {
            return Err(ScenarioError::invalid(format!("{p}.fault.ticks"), ticks, "delay plus jitter must be ≤ 1000 ticks"));
        }
        K::Weight { amplitude, bias, allow_sign_flip, rand_interval, .. } => {
            positive(&format!("{p}.fault.rand_interval"), *rand_interval)?;
            for e in graph.edges().iter().filter(|e| crate::faults::covers(&f.target, **e)) {
                let worst = graph.weight(*e) + bias - amplitude.abs();
                if worst <= 0.0 && !allow_sign_flip {
                    return Err(ScenarioError::invalid(
                        format!("{p}.fault.amplitude"),
                        amplitude,
                        format!(
                            "edge {}→{} could reach {worst} ≤ 0 (Assumption 6.2); set allow_sign_flip = true to study it",
                            e.from, e.to
                        ),
                    ));
                }
            }
        }
        _ => {}
    }
    Ok(())
}
