//! `frame-audit trace`: a point pushed through a lookup hop by hop, and where it lands
//! against where it should.

use frame_audit::check;
use frame_audit::tree::LookupTime;
use serde_json::json;

use super::{parse_point, parse_time};
use crate::answer;
use crate::input::{InputArgs, ToleranceArgs};
use crate::output::{Outcome, Output, Status};
use crate::recording;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// The frame the point ends in.
    #[arg(long)]
    target: String,
    /// The frame the point is given in.
    #[arg(long)]
    source: String,
    /// The point in the source frame, metres: `X,Y,Z`.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    point: [f64; 3],
    /// Where the point is known to be in the target frame, metres: `X,Y,Z`.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    expect: Option<[f64; 3]>,
    /// When: `latest`, seconds or nanoseconds (`1500000000ns`).
    #[arg(long, default_value = "latest", value_parser = parse_time)]
    at: LookupTime,
    #[command(flatten)]
    judged: ToleranceArgs,
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let loaded = self.input.load()?;
        let tolerances = self.judged.tolerances()?;
        let recorder = recording::open_judged(out, &loaded, &tolerances)?;
        let trace =
            match loaded
                .tree
                .lookup_traced(self.target.as_str(), self.source.as_str(), self.at)
            {
                Ok(trace) => trace,
                Err(e) => {
                    answer::print_tree_error(out, "trace failed", &e);
                    return Ok(Status::Findings);
                }
            };
        let chain = trace.chain();
        let query = answer::check_time(self.at, trace.stamp, loaded.newest_dynamic_stamp());
        let mut findings = answer::file_findings(&loaded.findings, &answer::chain_of(&trace));
        findings.extend(answer::chain_findings(&chain, Some(query), &tolerances));
        // Without an expected point the replay is only shown: expect where it lands.
        let landed = trace.transform.apply_point(self.point);
        let expected = self.expect.unwrap_or(landed);
        let report = if chain.is_empty() {
            None
        } else {
            recording::known_point(&recorder, &chain, self.point, expected);
            Some(check::known_point(
                &chain,
                self.point,
                expected,
                None,
                &tolerances,
            )?)
        };
        let hops = report.as_ref().map_or_else(Vec::new, |r| r.hops.clone());
        let residual_m = self.expect.map(|e| distance(landed, e));
        let missed = residual_m.is_some_and(|r| r > tolerances.known_point_m);
        if out.json {
            let hop_rows: Vec<_> = hops
                .iter()
                .map(|h| {
                    json!({
                        "hop": h.hop,
                        "edge": {"parent": h.edge.into.as_str(), "child": h.edge.from.as_str()},
                        "frame": h.frame.as_str(),
                        "point_m": h.point_m,
                    })
                })
                .collect();
            let document = json!({
                "ok": !missed,
                "target": self.target,
                "source": self.source,
                "stamp_ns": trace.stamp.nanos(),
                "point_m": self.point,
                "hops": hop_rows,
                "landed_m": landed,
                "expected_m": self.expect,
                "residual_m": residual_m,
                "tolerance_m": tolerances.known_point_m,
                "findings": findings,
            });
            println!("{document}");
        } else {
            println!(
                "{} at {}",
                out.bold(&format!("{}_from_{}", self.target, self.source)),
                trace.stamp
            );
            println!("  start in {}: {}", self.source, point_text(self.point));
            for (step, h) in hops.iter().enumerate() {
                println!(
                    "  hop {}: via edge {} -> {}, in {}: {}",
                    step + 1,
                    h.edge.into,
                    h.edge.from,
                    h.frame,
                    point_text(h.point_m)
                );
            }
            println!("  landed in {}: {}", self.target, point_text(landed));
            if let (Some(expected), Some(residual)) = (self.expect, residual_m) {
                let verdict = if missed {
                    out.severity(frame_audit::check::Severity::Error, "MISS")
                } else {
                    "ok".to_owned()
                };
                println!(
                    "  expected: {}  residual {residual:.6} m (tolerance {} m) {verdict}",
                    point_text(expected),
                    tolerances.known_point_m
                );
            }
            answer::print_findings(out, &findings);
        }
        recording::finish(&recorder, out)?;
        Ok(if missed {
            Status::Findings
        } else {
            Status::Clean
        })
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn point_text(p: [f64; 3]) -> String {
    format!("[{:.6}, {:.6}, {:.6}]", p[0], p[1], p[2])
}
