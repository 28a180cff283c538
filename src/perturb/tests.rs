//! The closed form against finite differences (edges walked both ways), the linearised
//! covariance against Monte Carlo (small noise: agreement within a stated statistical
//! bound; large rotations: where they part), latency against the tree's own lookups, and
//! the errors.

use std::f64::consts::FRAC_PI_2;

use super::chain::PathChain;
use super::sensitivity::jacobians;
use super::*;
use crate::tree::{FrameTree, HopDirection, LookupTime};
use crate::{Stamp, Transform};

fn at(s: f64) -> Stamp {
    Stamp::from_secs_f64(s).unwrap()
}

/// map -> odom (dynamic, moving and turning), odom -> base_link -> camera (static, turned),
/// map -> beacon (static, turned).
fn robot() -> FrameTree {
    let tree = FrameTree::new();
    for (t, x, yaw) in [(1.0, 0.0, 0.0), (2.0, 1.0, 0.4), (3.0, 2.5, 0.9)] {
        tree.set_transform(
            &Transform::builder("map", "odom")
                .translation_m([x, 0.5 * x, 0.0])
                .rpy(0.0, 0.0, yaw)
                .stamp(at(t))
                .build()
                .unwrap(),
        )
        .unwrap();
    }
    for (parent, child, xyz, rpy) in [
        ("odom", "base_link", [0.3, -0.2, 0.1], [0.1, 0.2, 0.7]),
        (
            "base_link",
            "camera",
            [0.2, 0.0, 0.5],
            [-FRAC_PI_2, 0.0, -FRAC_PI_2],
        ),
        ("map", "beacon", [5.0, 2.0, 1.0], [0.3, -0.2, 1.1]),
    ] {
        tree.set_static_transform(
            &Transform::builder(parent, child)
                .translation_m(xyz)
                .rpy(rpy[0], rpy[1], rpy[2])
                .build()
                .unwrap(),
        )
        .unwrap();
    }
    tree
}

/// The landed point with only edge `k` perturbed, exactly.
fn landed_with(chain: &PathChain, k: usize, dt: [f64; 3], dtheta: [f64; 3]) -> [f64; 3] {
    let mut q = chain.point_m;
    for (i, edge) in chain.edges.iter().enumerate() {
        q = if i == k {
            edge.apply_perturbed(q, dt, dtheta)
        } else {
            edge.apply(q)
        };
    }
    q
}

fn assert_close_to_finite_differences(chain: &PathChain) {
    let h = 1e-6;
    for k in 0..chain.edges.len() {
        let (d_translation, d_rotation) = jacobians(chain, k);
        for j in 0..3 {
            let mut e = [0.0; 3];
            for (which, jacobian) in [(0, &d_translation), (1, &d_rotation)] {
                e[j] = h;
                let plus = if which == 0 {
                    landed_with(chain, k, e, [0.0; 3])
                } else {
                    landed_with(chain, k, [0.0; 3], e)
                };
                e[j] = -h;
                let minus = if which == 0 {
                    landed_with(chain, k, e, [0.0; 3])
                } else {
                    landed_with(chain, k, [0.0; 3], e)
                };
                e[j] = 0.0;
                for i in 0..3 {
                    let numeric = (plus[i] - minus[i]) / (2.0 * h);
                    assert!(
                        (numeric - jacobian[i][j]).abs() < 1e-7,
                        "edge {k} ({:?}) {} [{i}][{j}]: closed form {} vs finite difference {numeric}",
                        chain.edges[k].direction,
                        ["dt", "dtheta"][which],
                        jacobian[i][j]
                    );
                }
            }
        }
    }
}

#[test]
fn the_closed_form_matches_finite_differences_walking_up_and_down() {
    let tree = robot();
    let point = [0.4, -0.3, 2.0];
    for (target, source) in [("camera", "beacon"), ("beacon", "camera")] {
        let chain = PathChain::read(&tree, target, source, point, at(1.7).into()).unwrap();
        let directions: Vec<_> = chain.edges.iter().map(|e| e.direction).collect();
        assert!(directions.contains(&HopDirection::Up) && directions.contains(&HopDirection::Down));
        assert_eq!(chain.edges.len(), 4);
        // The walk lands where the tree's lookup does.
        let looked_up = tree
            .lookup(target, source, at(1.7))
            .unwrap()
            .apply_point(point);
        for (walked, looked) in chain.landed_m().iter().zip(looked_up) {
            assert!((walked - looked).abs() < 1e-12);
        }
        assert_close_to_finite_differences(&chain);
    }
}

#[test]
fn gains_are_one_per_metre_and_the_lever_per_radian_and_the_longest_lever_dominates() {
    let tree = robot();
    let point = [0.4, -0.3, 2.0];
    let sensitivity = sensitivity(&tree, "map", "camera", point, at(2.5)).unwrap();
    let chain = PathChain::read(&tree, "map", "camera", point, at(2.5).into()).unwrap();
    for (k, edge) in sensitivity.edges.iter().enumerate() {
        assert!((edge.translation_gain - 1.0).abs() < 1e-9, "{edge:?}");
        // Walking up, the lever is the point in the child frame, before the hop.
        let q = chain.points_m[k];
        let lever = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        assert!(
            (edge.rotation_gain_m_per_rad - lever).abs() < 1e-9,
            "{edge:?}"
        );
    }
    let gains: Vec<f64> = sensitivity
        .ranked
        .iter()
        .map(|&i| sensitivity.edges[i].rotation_gain_m_per_rad)
        .collect();
    assert!(gains.windows(2).all(|w| w[0] >= w[1]), "{gains:?}");
    let dominant = sensitivity.dominant().unwrap();
    assert_eq!(dominant.rotation_gain_m_per_rad, gains[0]);
    // The edges come in path order from the source.
    assert_eq!(sensitivity.edges[0].child.as_str(), "camera");
    assert_eq!(sensitivity.edges[2].parent.as_str(), "map");
}

/// A 1 m lever on a static arm under map -> odom.
fn lever_tree(lever_m: f64) -> FrameTree {
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("base_link", "arm")
            .translation_m([0.0, 0.0, 0.4])
            .rpy(0.0, 0.3, 0.2)
            .build()
            .unwrap(),
    )
    .unwrap();
    tree.set_static_transform(
        &Transform::builder("arm", "tool")
            .translation_m([lever_m, 0.0, 0.0])
            .build()
            .unwrap(),
    )
    .unwrap();
    tree
}

#[test]
fn linearised_and_monte_carlo_covariances_agree_on_small_noise() {
    let tree = robot();
    let noise = NoiseModel::new(EdgeSigma::from_mm_deg(2.0, 0.2))
        .unwrap()
        .with_edge(
            crate::FrameId::new("map").unwrap(),
            crate::FrameId::new("odom").unwrap(),
            EdgeSigma::from_mm_deg(10.0, 0.5),
        )
        .unwrap();
    let request = PerturbRequest {
        target: crate::FrameId::new("camera").unwrap(),
        source: crate::FrameId::new("beacon").unwrap(),
        point_m: [0.5, 0.2, 1.0],
        at_ns: Some(at(2.2).nanos()),
        noise,
        draws: Draws {
            samples: 40_000,
            seed: 19,
        },
        latency_ms: None,
    };
    let result = Perturbation::run(&tree, &request).unwrap();
    let (linear, sampled) = (
        result.linearized.covariance_m2,
        result.monte_carlo.covariance_m2,
    );
    // A sample covariance of n normal draws has Var(S_ij) = (Σ_ii Σ_jj + Σ_ij²)/(n - 1);
    // 5 standard errors is a false alarm once in 1.7 million per element.
    let n = request.draws.samples as f64;
    for i in 0..3 {
        for j in 0..3 {
            let standard_error =
                ((linear[i][i] * linear[j][j] + linear[i][j].powi(2)) / (n - 1.0)).sqrt();
            assert!(
                (sampled[i][j] - linear[i][j]).abs() < 5.0 * standard_error,
                "[{i}][{j}]: Monte Carlo {} vs linearised {} (standard error {standard_error})",
                sampled[i][j],
                linear[i][j]
            );
        }
        // And the mean stays on the nominal point within 5 standard errors.
        let mean_error = (linear[i][i] / n).sqrt();
        assert!(
            (result.monte_carlo.mean_m[i] - result.sensitivity.landed_m[i]).abs()
                < 5.0 * mean_error
        );
    }
    // The noisiest edge, map -> odom, takes the largest share; the shares sum to 1.
    let shares = &result.monte_carlo.variance_share;
    let total: f64 = shares.iter().map(|s| s.share).sum();
    assert!((total - 1.0).abs() < 1e-12);
    let largest = shares
        .iter()
        .max_by(|a, b| a.share.total_cmp(&b.share))
        .unwrap();
    assert_eq!(
        (largest.parent.as_str(), largest.child.as_str()),
        ("map", "odom")
    );
    // The shares agree with the linearised terms' traces.
    let linear_total: f64 = result
        .linearized
        .per_edge_covariance_m2
        .iter()
        .map(super::mat3::trace)
        .sum();
    for (share, term) in shares.iter().zip(&result.linearized.per_edge_covariance_m2) {
        assert!((share.share - super::mat3::trace(term) / linear_total).abs() < 0.03);
    }
}

#[test]
fn on_large_rotations_of_a_long_lever_monte_carlo_parts_from_the_closed_form() {
    let tree = lever_tree(1.0);
    let noise = NoiseModel::new(EdgeSigma::from_mm_deg(0.0, 30.0)).unwrap();
    let draws = Draws {
        samples: 20_000,
        seed: 3,
    };
    let point = [0.0; 3];
    let run = monte_carlo(
        &tree,
        "base_link",
        "tool",
        point,
        LookupTime::Latest,
        &noise,
        draws,
    )
    .unwrap();
    let sensitivity = sensitivity(&tree, "base_link", "tool", point, LookupTime::Latest).unwrap();
    let linear = Linearized::of(&sensitivity, &noise);
    let n = draws.samples as f64;
    // To first order the mean stays on the nominal point; 30 degrees swing the tool's tip
    // on an arc, so the real mean is pulled towards the joints by about σ² per metre of lever.
    let landed = sensitivity.landed_m;
    let pulled = ((0..3)
        .map(|i| (run.mean_m[i] - landed[i]).powi(2))
        .sum::<f64>())
    .sqrt();
    let standard_error = (super::mat3::trace(&linear.covariance_m2) / n).sqrt();
    assert!(
        pulled > 20.0 * standard_error,
        "mean moved {pulled} m, standard error {standard_error}"
    );
    // And the spread is smaller than the tangent-line prediction: the arc bends back.
    let (sampled_trace, linear_trace) = (
        super::mat3::trace(&run.covariance_m2),
        super::mat3::trace(&linear.covariance_m2),
    );
    let trace_error = linear_trace * (2.0 / n).sqrt();
    assert!(
        linear_trace - sampled_trace > 10.0 * trace_error,
        "Monte Carlo trace {sampled_trace}, linearised {linear_trace}"
    );
    // On small rotations the same lever agrees (the bound of the test above).
    let small = NoiseModel::new(EdgeSigma::from_mm_deg(0.0, 0.3)).unwrap();
    let run = monte_carlo(
        &tree,
        "base_link",
        "tool",
        point,
        LookupTime::Latest,
        &small,
        draws,
    )
    .unwrap();
    let linear = Linearized::of(&sensitivity, &small);
    let (sampled_trace, linear_trace) = (
        super::mat3::trace(&run.covariance_m2),
        super::mat3::trace(&linear.covariance_m2),
    );
    assert!((linear_trace - sampled_trace).abs() < 5.0 * linear_trace * (2.0 / n).sqrt());
}

#[test]
fn a_seed_reproduces_the_run_bit_for_bit_and_another_seed_does_not() {
    let tree = robot();
    let noise = NoiseModel::new(EdgeSigma::from_mm_deg(5.0, 1.0)).unwrap();
    let draws = |seed| Draws { samples: 500, seed };
    let run = |seed| {
        monte_carlo(
            &tree,
            "camera",
            "beacon",
            [1.0, 2.0, 3.0],
            at(1.5),
            &noise,
            draws(seed),
        )
        .unwrap()
    };
    let (a, b, c) = (run(11), run(11), run(12));
    let bits = |m: &MonteCarlo| {
        m.points_m
            .iter()
            .flat_map(|p| p.map(f64::to_bits))
            .collect::<Vec<u64>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn an_edge_without_noise_has_no_share() {
    let tree = lever_tree(0.8);
    let noise = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.5))
        .unwrap()
        .with_edge(
            crate::FrameId::new("arm").unwrap(),
            crate::FrameId::new("tool").unwrap(),
            EdgeSigma::from_mm_deg(0.0, 0.0),
        )
        .unwrap();
    let run = monte_carlo(
        &tree,
        "base_link",
        "tool",
        [0.1, 0.0, 0.0],
        LookupTime::Latest,
        &noise,
        Draws {
            samples: 1000,
            seed: 5,
        },
    )
    .unwrap();
    let shares: Vec<(&str, f64)> = run
        .variance_share
        .iter()
        .map(|s| (s.child.as_str(), s.share))
        .collect();
    assert_eq!(shares[0], ("tool", 0.0));
    assert_eq!(shares[1].0, "arm");
    assert!((shares[1].1 - 1.0).abs() < 1e-12);
}

#[test]
fn a_latency_moves_the_point_as_a_lookup_at_the_earlier_time_would() {
    let tree = robot();
    let point = [0.4, -0.3, 2.0];
    let result = latency(&tree, "map", "camera", point, at(2.5), 30.0).unwrap();
    // Only map -> odom is dynamic; alone it is all of it.
    assert_eq!(result.per_edge.len(), 1);
    assert_eq!(result.per_edge[0].child.as_str(), "odom");
    assert_eq!(result.per_edge[0].read_at_ns, at(2.5).nanos() - 30_000_000);
    let now = tree
        .lookup("map", "camera", at(2.5))
        .unwrap()
        .apply_point(point);
    let then = tree
        .lookup(
            "map",
            "camera",
            Stamp::from_nanos(at(2.5).nanos() - 30_000_000),
        )
        .unwrap()
        .apply_point(point);
    let moved = ((0..3).map(|i| (now[i] - then[i]).powi(2)).sum::<f64>()).sqrt();
    assert!(
        (result.moved_m - moved).abs() < 1e-12,
        "{} vs {moved}",
        result.moved_m
    );
    assert!((result.per_edge[0].moved_m - moved).abs() < 1e-12);
    // Between 2 s and 3 s odom moves 1.5 m and 0.75 m a second, and turns: 30 ms is
    // centimetres, not nothing.
    assert!(
        result.moved_m > 0.04 && result.moved_m < 0.2,
        "{}",
        result.moved_m
    );
    let static_only = latency(&tree, "base_link", "camera", point, at(2.5), 30.0).unwrap();
    assert_eq!((static_only.moved_m, static_only.per_edge.len()), (0.0, 0));
}

#[test]
fn bad_input_gives_typed_errors_that_name_the_numbers() {
    let tree = robot();
    let point = [0.0; 3];
    let good = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 1.0)).unwrap();
    let draws = Draws {
        samples: 100,
        seed: 0,
    };
    let negative = NoiseModel::new(EdgeSigma::from_mm_deg(-1.0, 1.0)).unwrap_err();
    assert!(
        matches!(negative, PerturbError::BadSigma { kind: SigmaKind::TranslationM, value, .. } if value == -0.001)
    );
    assert!(negative.to_string().contains("every edge"), "{negative}");
    let nan = good
        .clone()
        .with_edge(
            crate::FrameId::new("map").unwrap(),
            crate::FrameId::new("odom").unwrap(),
            EdgeSigma::from_mm_deg(1.0, f64::NAN),
        )
        .unwrap_err();
    assert!(nan.to_string().contains("edge map -> odom"), "{nan}");
    let none = monte_carlo(
        &tree,
        "map",
        "camera",
        point,
        at(2.0),
        &good,
        Draws {
            samples: 0,
            seed: 0,
        },
    );
    assert_eq!(
        none.unwrap_err(),
        PerturbError::TooFewSamples { samples: 0 }
    );
    assert!(matches!(
        sensitivity(&tree, "camera", "camera", point, at(2.0)),
        Err(PerturbError::NoEdges { .. })
    ));
    assert!(matches!(
        sensitivity(&tree, "map", "camera", [f64::NAN, 0.0, 0.0], at(2.0)),
        Err(PerturbError::NonFinitePoint { .. })
    ));
    tree.set_static_transform(&Transform::builder("elsewhere", "island").build().unwrap())
        .unwrap();
    assert!(matches!(
        sensitivity(&tree, "map", "island", point, at(2.0)),
        Err(PerturbError::Tree(_))
    ));
    // Outside map -> odom's samples (1 s .. 3 s): the lookup refuses to extrapolate.
    assert!(matches!(
        monte_carlo(&tree, "map", "camera", point, at(3.5), &good, draws),
        Err(PerturbError::Tree(_))
    ));
    let early = latency(&tree, "map", "camera", point, at(1.01), 30.0).unwrap_err();
    assert!(
        matches!(
            early,
            PerturbError::LatencyExtrapolation {
                read_at_ns: 980_000_000,
                ..
            }
        ),
        "{early:?}"
    );
    assert!(early.to_string().contains("map -> odom"), "{early}");
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            latency(&tree, "map", "camera", point, at(2.0), bad),
            Err(PerturbError::BadLatency { .. })
        ));
    }
}

#[test]
fn a_rerun_from_the_recorded_path_reproduces_the_result_bit_for_bit() {
    let tree = robot();
    let request = PerturbRequest {
        target: crate::FrameId::new("camera").unwrap(),
        source: crate::FrameId::new("beacon").unwrap(),
        point_m: [0.5, 0.2, 1.0],
        at_ns: None,
        noise: NoiseModel::new(EdgeSigma::from_mm_deg(2.0, 0.2)).unwrap(),
        draws: Draws {
            samples: 2000,
            seed: 77,
        },
        latency_ms: Some(40.0),
    };
    let first = Perturbation::run(&tree, &request).unwrap();
    // The latest common time is map -> odom's newest stamp; 40 ms earlier is interpolated.
    assert_eq!(first.sensitivity.at_ns, at(3.0).nanos());
    let odom = first
        .path
        .iter()
        .find(|h| h.child.as_str() == "odom")
        .unwrap();
    assert_eq!(odom.late.as_ref().unwrap().samples.len(), 2);
    assert!(
        first
            .path
            .iter()
            .filter(|h| h.is_static)
            .all(|h| h.late.is_none())
    );
    // Through JSON, as the evidence record keeps it.
    let json = serde_json::to_string(&first).unwrap();
    let back: Perturbation = serde_json::from_str(&json).unwrap();
    let again = back.rerun().unwrap();
    assert!(first.same_bits(&again));
    // A different seed is a different run.
    let mut other = back.clone();
    other.request.draws.seed = 78;
    assert!(!first.same_bits(&other.rerun().unwrap()));
}
