//! The run's Zenoh router (`--transport zenoh`): the coordinator's own session, listening on a
//! free loopback port that every child is told to connect to (`--zenoh ENDPOINT`).

use crate::CoordError;

/// The coordinator's session (the router, on a free loopback port) and the endpoint the
/// children connect to.
#[cfg(feature = "zenoh")]
pub fn open(prefix: &str) -> Result<(swarm_transport_zenoh::Zenoh, String), CoordError> {
    let (z, router) = swarm_transport_zenoh::Zenoh::loopback_router(prefix, "coordinator")?;
    tracing::debug!(%router, "zenoh router up");
    Ok((z, router))
}

/// Without the `zenoh` feature there is no router (validation refuses `--transport zenoh`
/// before this could be reached).
#[cfg(not(feature = "zenoh"))]
pub fn open(_prefix: &str) -> Result<(swarm_transport::Iox<iceoryx2::prelude::ipc::Service>, String), CoordError> {
    Err(CoordError::BadInput(format!("--transport zenoh: {}", swarm_transport::NO_ZENOH)))
}
