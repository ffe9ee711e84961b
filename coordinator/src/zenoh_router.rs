//! The run's Zenoh router (`--transport zenoh`, `--hosts`): the coordinator's own session.
//! On one host it listens on a free loopback port; with `--hosts` on the file's `router`
//! endpoint, and it connects to every launcher so that their hosts' processes can be started.
//! Every child is told the endpoint to connect to (`--zenoh ENDPOINT`).

use std::sync::Arc;

use crate::children::RemoteSpawner;
use crate::setup::Prepared;
use crate::CoordError;

/// What the launchers' side of a run needs: who starts the processes placed on other hosts.
pub type Remote = Option<Arc<dyn RemoteSpawner>>;

/// The coordinator's session (the router), the endpoint the children connect to, and who
/// starts the processes placed on other hosts.
#[cfg(feature = "zenoh")]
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

/// Without the `zenoh` feature there is no router (validation refuses `--transport zenoh` and
/// `--hosts` before this could be reached).
#[cfg(not(feature = "zenoh"))]
pub fn open(
    _p: &Prepared,
) -> Result<(swarm_transport::Iox<iceoryx2::prelude::ipc::Service>, String, Option<Arc<dyn RemoteSpawner>>), CoordError> {
    Err(CoordError::BadInput(format!("--transport zenoh: {}", swarm_transport::NO_ZENOH)))
}
