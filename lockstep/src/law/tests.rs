//! A law that is not Chapter 6's, with a payload that is not the wire `Estimate`, runs through
//! the same agent step: its payloads pass the link layer, reach `receive`, and its own payload
//! comes out.

use nalgebra::DVector;
use swarm_core::agent::{AgentError, ControlOutput, ObserveReport, PinSample};
use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_msgs::codec::CodecError;
use swarm_msgs::Reject;

use super::{ControlLaw, NeighbourPayload};
use crate::{AgentStep, InEdges, TickInput, WireCounters, WorldStep};

/// One number per agent and tick.
#[derive(Debug, Clone, PartialEq)]
struct Beacon {
    agent: usize,
    tick: u64,
    value: f64,
}

impl NeighbourPayload for Beacon {
    fn tick(&self) -> u64 {
        self.tick
    }

    fn seq(&self) -> u64 {
        self.tick
    }

    fn check(&self, from: usize, _nx: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        if self.agent != from {
            return Err(Reject::Sender);
        }
        if last_seq.is_some_and(|l| self.tick <= l) {
            return Err(Reject::Stale);
        }
        Ok(())
    }

    fn encode(&self) -> Result<Vec<u8>, CodecError> {
        Ok([(self.agent as u64).to_le_bytes(), self.tick.to_le_bytes(), self.value.to_le_bytes()].concat())
    }

    fn decode(bytes: &[u8]) -> Result<Self, CodecError> {
        let word = |i: usize| bytes.get(8 * i..8 * i + 8).and_then(|b| b.try_into().ok()).ok_or(CodecError::Short(bytes.len()));
        Ok(Beacon { agent: u64::from_le_bytes(word(0)?) as usize, tick: u64::from_le_bytes(word(1)?), value: f64::from_le_bytes(word(2)?) })
    }
}

/// Holds a zero input and publishes the sum of what it heard.
#[derive(Default)]
struct Listener {
    id: usize,
    heard: Vec<(usize, u64)>,
    rejoined: bool,
}

impl ControlLaw for Listener {
    type Payload = Beacon;

    fn build(_scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        Ok(Listener { id, ..Listener::default() })
    }

    fn id(&self) -> usize {
        self.id
    }

    fn dims(&self) -> (usize, usize) {
        (6, 4)
    }

    fn is_pinned(&self) -> bool {
        false
    }

    fn is_mpc_instant(&self, _k: u64) -> bool {
        false
    }

    fn receive(&mut self, from: usize, payload: &Beacon) -> bool {
        self.heard.push((from, payload.tick));
        true
    }

    fn rejoin(&mut self) -> bool {
        self.rejoined = true;
        true
    }

    fn control(&mut self, _k: u64, _x: &[f64], _pin: Option<PinSample<'_>>) -> ControlOutput {
        ControlOutput { u: DVector::zeros(4), mpc: None, plan: None }
    }

    fn observe(&mut self, _weights: &[(usize, f64)], _pin: Option<PinSample<'_>>) -> ObserveReport {
        ObserveReport::default()
    }

    fn payload(&self, tick: u64, _t: f64, _isolated: bool) -> Beacon {
        Beacon { agent: self.id, tick, value: self.heard.len() as f64 }
    }
}

#[test]
fn another_law_with_its_own_payload_runs_through_the_agent_step() {
    let text = include_str!("../../../configs/ch6.toml");
    let s = Scenario::from_toml_str(text, &[]).expect("ch6");
    let graph = Graph::from_spec(&s.graph);
    let (header, measurements) = WorldStep::new(&s).tick(0, false, WireCounters::default());
    let weights = vec![1.0; graph.edges().len()];
    // Agent 4 listens to agents 2 and 3.
    let edges = InEdges::new(&graph, 4);
    let mut law = Listener { id: 4, ..Listener::default() };
    let mut step: AgentStep<Listener> = AgentStep::new(&s, &graph, 4, true);
    let neighbours = [Some(Beacon { agent: 2, tick: 0, value: 1.0 }), Some(Beacon { agent: 3, tick: 0, value: 2.0 })];
    let input = TickInput { header: &header, x: &measurements[3].x[..6], weights: &weights, neighbours: &neighbours };
    let out = step.step(&mut law, &edges, &input, &measurements, &crate::WallClock);
    assert_eq!(law.heard, vec![(2, 0), (3, 0)]);
    assert!(law.rejoined);
    assert_eq!(out.estimate, Beacon { agent: 4, tick: 1, value: 2.0 });
    assert_eq!((out.command.agent, out.command.tick, out.stats.mpc_ran), (4, 0, 0));
    assert!(out.plan.is_none());
    assert!(step.health().iter().filter(|h| h.from != 0).all(|h| h.delivered == 1));
}
