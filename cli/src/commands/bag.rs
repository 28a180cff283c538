//! `frame-audit bag`: a thin wrapper over [`frame_audit::bag`]. One bag gets its report;
//! several (or a folder of them) are audited in parallel into one combined report.

use std::path::{Path, PathBuf};

use anyhow::Context;
use frame_audit::bag::{self, BagOptions};

use crate::input::ToleranceArgs;
use crate::output::{BadInput, Outcome, Output, Status};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bags: .mcap or .db3 files, rosbag2 directories, or folders of bags.
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// Another tf2_msgs/msg/TFMessage topic to read besides /tf and /tf_static (repeat it).
    #[arg(long = "topic")]
    topics: Vec<String>,
    /// Look every sensor message up into this frame (repeat it); default: the root of the
    /// message's frame in the tree at the end of the bag.
    #[arg(long = "target-frame", value_name = "T")]
    target_frames: Vec<String>,
    /// tf2's cache length for the sensor audit, seconds [default: 10].
    #[arg(long = "cache", value_name = "SECONDS", allow_negative_numbers = true)]
    cache_s: Option<f64>,
    /// How long a sensor message may wait after its arrival for its transform,
    /// milliseconds [default: 0, a lookup on arrival].
    #[arg(long = "wait", value_name = "MS", allow_negative_numbers = true)]
    wait_ms: Option<f64>,
    /// Read this topic as a sensor topic, its messages' std_msgs/Header (repeat it).
    #[arg(long = "sensor-topic", value_name = "TOPIC")]
    sensor_topics: Vec<String>,
    #[command(flatten)]
    judged: ToleranceArgs,
    /// The net delay of the chain from SOURCE to TARGET, as `tf2_monitor SOURCE TARGET`
    /// gives it (exit 2 when the bag's tree has no such chain).
    #[arg(long, num_args = 2, value_names = ["SOURCE", "TARGET"])]
    chain: Vec<String>,
}

/// A non-negative duration given in `unit` (`ns_per_unit` nanoseconds each), refused with a
/// sentence naming the flag and the value otherwise.
fn duration_ns(flag: &str, value: f64, ns_per_unit: f64, unit: &str) -> Result<i64, BadInput> {
    let ns = value * ns_per_unit;
    if !(value.is_finite() && value >= 0.0 && ns < i64::MAX as f64) {
        return Err(BadInput(anyhow::anyhow!(
            "{flag} {value}: expected a duration in {unit}, zero or more"
        )));
    }
    Ok(ns.round() as i64)
}

fn status_of(has_problems: bool) -> Status {
    if has_problems {
        Status::Findings
    } else {
        Status::Clean
    }
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let mut options = BagOptions::default();
        options.extra_topics = self.topics.clone();
        options.tolerances = self.judged.tolerances()?;
        if let [source, target] = self.chain.as_slice() {
            options.chain = Some((source.clone(), target.clone()));
        }
        if let Some(cache_s) = self.cache_s {
            options.cache_ns = duration_ns("--cache", cache_s, 1e9, "seconds")?;
        }
        if let Some(wait_ms) = self.wait_ms {
            options.wait_ns = duration_ns("--wait", wait_ms, 1e6, "milliseconds")?;
        }
        for frame in &self.target_frames {
            if frame.is_empty() {
                return Err(BadInput(anyhow::anyhow!(
                    "--target-frame \"\": expected a frame name"
                )));
            }
        }
        options.target_frames = self.target_frames.clone();
        options.sensor_topics = self.sensor_topics.clone();
        let mut paths = Vec::new();
        let mut unreadable = Vec::new();
        for path in &self.paths {
            match bag::expand_bag_paths(path) {
                Ok(found) => paths.extend(found),
                Err(e) => unreadable.push(e),
            }
        }
        let single = paths.len() == 1 && unreadable.is_empty() && self.paths.len() == 1;
        if let Some(rrd) = &out.rrd {
            if !single {
                return Err(BadInput(anyhow::anyhow!("--rrd takes exactly one bag")));
            }
            return record(&paths, rrd, &options, out);
        }
        if single {
            let Some(path) = paths.first() else {
                return Ok(Status::Unreadable);
            };
            let report = bag::audit_bag(path, &options)?;
            print_one(&report, out)?;
            return Ok(status_of(report.has_problems()));
        }
        let mut fleet = bag::audit_bags(&paths, &options);
        for e in unreadable {
            fleet.errors.push(bag::FleetError {
                bag: e.path().display().to_string(),
                error: e.to_string(),
            });
        }
        if out.json {
            println!("{}", serde_json::to_string_pretty(&fleet)?);
        } else {
            print!("{fleet}");
        }
        for e in &fleet.errors {
            eprintln!("frame-audit bag: {}", e.error);
        }
        if !fleet.errors.is_empty() {
            return Ok(Status::Unreadable);
        }
        Ok(status_of(fleet.bags.iter().any(|b| b.has_problems())))
    }
}

fn print_one(report: &bag::BagReport, out: &Output) -> anyhow::Result<()> {
    if out.json {
        println!(
            "{}",
            serde_json::to_string_pretty(report).context("serialising the report")?
        );
    } else {
        print!("{report}");
    }
    Ok(())
}

#[cfg(feature = "rerun")]
fn record(paths: &[PathBuf], rrd: &Path, options: &BagOptions, out: &Output) -> Outcome {
    let Some(path) = paths.first() else {
        return Ok(Status::Unreadable);
    };
    match frame_audit::record::record_bag(path, rrd, options) {
        Ok(report) => {
            print_one(&report, out)?;
            eprintln!("recording: {}", rrd.display());
            Ok(status_of(report.has_problems()))
        }
        Err(e) => Err(BadInput(e.into())),
    }
}

#[cfg(not(feature = "rerun"))]
fn record(_paths: &[PathBuf], _rrd: &Path, _options: &BagOptions, _out: &Output) -> Outcome {
    Err(BadInput(anyhow::anyhow!(
        "--rrd needs frame-audit built with the `rerun` feature"
    )))
}
