use super::*;
use nalgebra::DMatrix;

/// Three agents on the numerical example's graph, propagated on a fixed graph (no faults): every
/// estimate converges to the leader.
#[test]
fn converges_on_a_fixed_graph() {
    let s0 = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -1.16, -2.0]);
    let delta = [DVector::zeros(3), DVector::from_column_slice(&[0.2, 0.0, 0.0]), DVector::from_column_slice(&[-0.2, 0.0, 0.0])];
    let mut obs: Vec<Observer> = (0..3)
        .map(|_| Observer {
            state: ObserverState { xi: DVector::zeros(3), s: DMatrix::zeros(3, 3), delta: DVector::zeros(3), c_s: 1.0, c_delta: 1.0 },
            c_xi: 2.0,
            substeps: 10,
            hold: SampleHold::Model,
        })
        .collect();
    let dt = 0.01;
    let phi = (&s0 * dt).exp();
    let mut xi0 = DVector::from_column_slice(&[1.0, 0.0, 0.0]);
    for _ in 0..1000 {
        let snap: Vec<ObserverState> = obs.iter().map(|o| o.state.clone()).collect();
        let row_major = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
        let s1 = row_major(&snap[0].s);
        let d21 = &delta[1] - &delta[0];
        let d31 = &delta[2] - &delta[0];
        let nb2 =
            NeighbourEstimate { weight: 1.0, xi: snap[0].xi.as_slice(), s: &s1, delta: snap[0].delta.as_slice(), delta_ij: d21.as_slice() };
        let nb3 = NeighbourEstimate { delta_ij: d31.as_slice(), ..nb2 };
        let link = LeaderLink { weight: 1.0, xi0: xi0.as_slice(), s0: &s0, delta_i: delta[0].as_slice() };
        obs[0].advance(dt, &[], Some(link));
        obs[1].advance(dt, &[nb2], None);
        obs[2].advance(dt, &[nb3], None);
        xi0 = &phi * xi0;
    }
    for (i, o) in obs.iter().enumerate() {
        assert!((&o.state.xi - &xi0).norm() < 1e-4, "agent {} xi err {}", i + 1, (&o.state.xi - &xi0).norm());
        assert!((&o.state.s - &s0).norm() < 1e-4, "agent {} S err", i + 1);
        assert!((&o.state.delta - &delta[i]).norm() < 1e-4, "agent {} Δ err", i + 1);
        assert!(o.state.c_s >= 1.0 && o.state.c_delta >= 1.0);
    }
}

/// Regression (issue 4, 100-agent grid): a large displacement error made the cubic adaptive law
/// (6.11) stiff; with 2 fixed sub-steps per tick Δ̂ blew up to 1e39. Sub-steps now adapt.
#[test]
fn large_consensus_errors_do_not_blow_up_with_few_substeps() {
    let s0 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -0.0676, -0.104]);
    let far = DVector::from_column_slice(&[12.7, 0.0]);
    let mut obs = Observer {
        state: ObserverState { xi: DVector::zeros(2), s: DMatrix::zeros(2, 2), delta: DVector::zeros(2), c_s: 1.0, c_delta: 1.0 },
        c_xi: 1.2,
        substeps: 2,
        hold: SampleHold::Model,
    };
    let xi0 = DVector::from_column_slice(&[10.0, 0.0]);
    for _ in 0..500 {
        let link = LeaderLink { weight: 1.3, xi0: xi0.as_slice(), s0: &s0, delta_i: far.as_slice() };
        obs.advance(0.01, &[], Some(link));
        assert!(obs.state.delta.norm() < 100.0, "Δ̂ diverged: {}", obs.state.delta);
    }
    assert!((&obs.state.delta - &far).norm() < 1e-6);
}
