//! Coordinator → agents: service `links/weights`, the faulty weight of every edge for one tick.
//!
//! User header [`LinkHeader`] + slice payload `[f64]` in `Graph::edges()` order.

use iceoryx2::prelude::*;

/// Header of the weight vector of tick `tick`.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm.LinkHeader.v1")]
pub struct LinkHeader {
    pub tick: u64,
    pub n_edges: u32,
    pub _pad: u32,
}
