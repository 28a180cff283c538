//! No invented mistakes: a correct chain, with exact points or points measured to 5 mm,
//! gets no diagnosis at all, whatever its shape, its motion or the query time.

use frame_audit::diagnose::{self, KnownPoint, Options, Provenance, Query};
use frame_audit::tree::FrameTree;
use frame_audit::{Stamp, Transform};
use proptest::prelude::*;

#[derive(Debug, Clone)]
struct EdgeCase {
    rpy: [f64; 3],
    t: [f64; 3],
    yaw_rate: Option<f64>,
}

fn edge_case() -> impl Strategy<Value = EdgeCase> {
    let angle = -3.1f64..3.1;
    let length = -2.0f64..2.0;
    (
        [angle.clone(), angle.clone(), angle],
        [length.clone(), length.clone(), length],
        proptest::option::of(-1.0f64..1.0),
    )
        .prop_map(|(rpy, t, yaw_rate)| EdgeCase { rpy, t, yaw_rate })
}

/// A chain `f0 -> f1 -> ...`, dynamic edges sampled every 50 ms over 2 s.
fn build(edges: &[EdgeCase]) -> FrameTree {
    let tree = FrameTree::new();
    for (k, e) in edges.iter().enumerate() {
        let (parent, child) = (format!("f{k}"), format!("f{}", k + 1));
        let at = |time_s: f64| {
            let yaw = e.rpy[2] + e.yaw_rate.unwrap_or(0.0) * time_s;
            Transform::builder(parent.as_str(), child.as_str())
                .rpy(e.rpy[0], e.rpy[1], yaw)
                .translation_m(e.t)
                .stamp(Stamp::from_secs_f64(time_s).unwrap())
                .build()
                .unwrap()
        };
        match e.yaw_rate {
            None => tree.set_static_transform(&at(0.0)).unwrap(),
            Some(_) => {
                for s in 0..=40 {
                    tree.set_transform(&at(s as f64 * 0.05)).unwrap();
                }
            }
        }
    }
    tree
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn a_correct_chain_gets_no_diagnosis(
        edges in proptest::collection::vec(edge_case(), 1..9),
        point in [-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0],
        query_s in 0.0f64..2.0,
        noise in [-0.005f64..0.005, -0.005f64..0.005, -0.005f64..0.005],
        observed_noise in proptest::option::of([-0.005f64..0.005, -0.005f64..0.005, -0.005f64..0.005]),
        points in 1usize..4,
    ) {
        let tree = build(&edges);
        let target = "f0";
        let source = format!("f{}", edges.len());
        let query = Stamp::from_secs_f64(query_s).unwrap();
        let truth = tree.lookup(target, source.as_str(), query).unwrap();
        let known: Vec<KnownPoint> = (0..points)
            .map(|i| {
                let p = [point[0] + i as f64, point[1] - 0.5 * i as f64, point[2]];
                let expected = truth.apply_point(p);
                let mut known = KnownPoint::new(p, std::array::from_fn(|j| expected[j] + noise[j]));
                if let Some(n) = observed_noise {
                    known = known.observed(std::array::from_fn(|j| expected[j] - n[j]));
                }
                known
            })
            .collect();
        for exact in [true, false] {
            let used: Vec<KnownPoint> = if exact {
                known.iter().map(|k| KnownPoint::new(k.source_m, truth.apply_point(k.source_m))).collect()
            } else {
                known.clone()
            };
            let q = Query::new(target, source.as_str(), query).unwrap();
            let d = diagnose::diagnose(&tree, &q, &used, &Provenance::new(), &Options::default()).unwrap();
            prop_assert!(d.chain_is_correct(), "{d}");
            prop_assert!(d.hypotheses.is_empty() && !d.explained);
            prop_assert_eq!(serde_json::to_string(&d).unwrap(), r#"{"explained":false,"hypotheses":[]}"#);
        }
    }
}
