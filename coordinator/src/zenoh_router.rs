//! The run's Zenoh router (`--transport zenoh`, `--hosts`): the coordinator's own session.
//! On one host it listens on a free loopback port; with `--hosts` on the file's `router`
//! endpoint, and it connects to every launcher so that their hosts' processes can be started.
//! Every child is told the endpoint to connect to (`--zenoh ENDPOINT`).

#![cfg(feature = "zenoh")]

use std::sync::Arc;

use crate::children::RemoteSpawner;
use crate::setup::Prepared;
use crate::CoordError;

/// What the launchers' side of a run needs: who starts the processes placed on other hosts.
pub type Remote = Option<Arc<dyn RemoteSpawner>>;

/// The coordinator's session (the router), the endpoint the children connect to, and who
/// starts the processes placed on other hosts.
pub fn open(p: &Prepared) -> Result<(swarm_transport_zenoh::Zenoh, String, Remote), CoordError> {
    use swarm_transport_zenoh::{Place, Zenoh};
    let Some(hosts) = &p.hosts else {
        let (z, router) = Zenoh::loopback_router(&p.prefix, "coordinator")?;
        tracing::debug!(%router, "zenoh router up");
        return Ok((z, router, None));
    };
    let place = Place::Router { listen: vec![hosts.router.clone()], connect: hosts.hosts.iter().map(|h| h.launcher.clone()).collect() };
    let z = Zenoh::open(&p.prefix, "coordinator", &place)
        .map_err(|e| CoordError::Failed(format!("the Zenoh router cannot listen on {} (--hosts router): {e}", hosts.router)))?;
    let scenario = std::fs::read_to_string(&p.scenario_path).map_err(|e| CoordError::io(&p.scenario_path, e))?;
    let placement = crate::remote::Placement::connect(z.session(), &p.prefix, hosts.clone(), scenario)?;
    Ok((z, hosts.router.clone(), Some(Arc::new(placement))))
}

/// What the readers of a Zenoh run report about the network (`swarm_transport_zenoh::netstats`),
/// gathered while the run goes on and written as `network.json` at its end.
pub struct NetSink {
    reports: Arc<std::sync::Mutex<Vec<swarm_transport_zenoh::netstats::Report>>>,
    _sub: swarm_transport_zenoh::zenoh::pubsub::Subscriber<()>,
}

impl NetSink {
    /// Starts gathering the reports of the run `prefix` through the router's session.
    pub fn open(z: &swarm_transport_zenoh::Zenoh, prefix: &str) -> Result<Self, CoordError> {
        use swarm_transport_zenoh::zenoh::Wait as _;
        let reports: Arc<std::sync::Mutex<Vec<_>>> = Arc::default();
        let sink = reports.clone();
        let _sub = z
            .session()
            .declare_subscriber(swarm_transport_zenoh::Keys::new(prefix).all_netstats())
            .callback(move |s| {
                if let Ok(r) = serde_json::from_slice(&s.payload().to_bytes()) {
                    sink.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(r);
                }
            })
            .wait()
            .map_err(|e| CoordError::Failed(format!("network reports: {e}")))?;
        Ok(NetSink { reports, _sub })
    }

    /// Writes `network.json`: per channel and reader, the writer and both hosts, whether the
    /// edge crosses hosts, messages, messages lost by the network, latency p50/p99/max (µs).
    pub fn write(&self, p: &Prepared) -> Result<(), CoordError> {
        // The last reports leave with their processes: give them a moment to arrive.
        std::thread::sleep(std::time::Duration::from_millis(200));
        let mut reports = self.reports.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone();
        reports.sort_by(|a, b| (&a.channel, &a.reader).cmp(&(&b.channel, &b.reader)));
        let host = |process: &str| -> String {
            let placed = p.hosts.as_ref().and_then(|h| match process.strip_prefix("agent-").and_then(|i| i.parse().ok()) {
                Some(i) => h.agent_host(i),
                None if process == "world" => h.world_host(),
                None => None,
            });
            placed.map_or("coordinator".into(), |h| h.name.clone())
        };
        let edges: Vec<serde_json::Value> = reports
            .iter()
            .map(|r| {
                let writer = writer_of(&r.channel);
                let (wh, rh) = (host(&writer), host(&r.reader));
                let mut v = serde_json::to_value(r).unwrap_or_default();
                if let Some(o) = v.as_object_mut() {
                    o.insert("writer".into(), writer.into());
                    o.insert("cross_host".into(), (wh != rh).into());
                    o.insert("writer_host".into(), wh.into());
                    o.insert("reader_host".into(), rh.into());
                }
                v
            })
            .collect();
        crate::write_json(&p.out_dir.join("network.json"), &serde_json::json!({ "transport": "zenoh", "edges": edges }))
    }
}

/// The process that writes `channel` (`agent/3/estimate` → `agent-3`).
fn writer_of(channel: &str) -> String {
    let mut parts = channel.split('/');
    match (parts.next(), parts.next()) {
        (Some("agent"), Some(i)) => format!("agent-{i}"),
        (Some("world"), _) => "world".into(),
        (Some("agents"), _) => "agents".into(),
        _ => "coordinator".into(),
    }
}
