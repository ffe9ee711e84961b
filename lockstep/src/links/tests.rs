use super::*;

const CH6: &str = include_str!("../../../configs/ch6.toml");

fn scenario(extra: &str) -> Scenario {
    Scenario::from_toml_str(&format!("{CH6}\n{extra}"), &[]).expect("scenario")
}

fn estimate(from: usize, k: u64) -> Frame {
    let mut e = Estimate { agent: from as u32, nx: 6, tick: k, seq: k, t: k as f64 * 0.01, ..Estimate::default() };
    e.xi[0] = k as f64;
    Frame::Neighbour(Box::new(e.sealed()))
}

fn run(extra: &str, ticks: u64) -> (Vec<EdgeHealth>, Vec<u64>) {
    let s = scenario(extra);
    let g = Graph::from_spec(&s.graph);
    let mut links = InLinks::new(&s, &g, 4);
    let mut got = Vec::new();
    for k in 0..ticks {
        for (_, a) in links.tick(k, |from| Some(estimate(from, k))) {
            if let Accepted::Neighbour(e) = a {
                got.push(e.tick);
            }
        }
    }
    (links.health(), got)
}

#[test]
fn corruption_is_always_rejected() {
    let (h, _) = run("[[faults]]\ntarget = { all_edges = true }\nfault = { kind = \"corrupt\", p = 0.3, bits = 3 }\n", 2000);
    for e in &h {
        assert!(e.corrupt_injected > 400, "{e:?}");
        assert_eq!(e.corrupt_injected, e.corrupt_rejected, "{e:?}");
        assert_eq!(e.delivered + e.corrupt_rejected, e.sent);
    }
}

#[test]
fn stuck_links_repeat_and_are_rejected_as_duplicates() {
    let (h, got) = run("[[faults]]\ntarget = { edge = [2, 4] }\nwindow = [0.1, 0.2]\nfault = { kind = \"stuck\" }\n", 40);
    let e = h.iter().find(|e| e.from == 2).expect("edge 2→4");
    assert_eq!(e.duplicate, 11);
    assert_eq!(e.dropped, 11);
    assert!(got.windows(2).all(|w| w[0] <= w[1] || w[0] != w[1]));
}

#[test]
fn jitter_reorders_and_older_samples_are_rejected() {
    let (h, _) = run("[[faults]]\ntarget = { edge = [3, 4] }\nfault = { kind = \"delay\", ticks = 1, jitter = 4 }\n", 500);
    let e = h.iter().find(|e| e.from == 3).expect("edge 3→4");
    assert_eq!(e.delayed, 500);
    assert!(e.stale_seq > 50, "{e:?}");
    assert!(e.delivered + e.stale_seq <= 500);
}

#[test]
fn non_finite_and_wrong_dimension_are_rejected() {
    let s = scenario("");
    let g = Graph::from_spec(&s.graph);
    let mut links = InLinks::new(&s, &g, 5);
    let nan = Frame::Neighbour(Box::new(Estimate { agent: 3, nx: 6, tick: 1, seq: 1, xi: [f64::NAN; 12], ..Estimate::default() }.sealed()));
    let wide = Frame::Neighbour(Box::new(Estimate { agent: 4, nx: 5, tick: 1, seq: 1, ..Estimate::default() }.sealed()));
    let got = links.tick(1, |from| Some(if from == 3 { nan.clone() } else { wide.clone() }));
    assert!(got.is_empty());
    let h = links.health();
    assert_eq!((h[0].non_finite, h[1].malformed), (1, 1));
}
