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
    #[command(flatten)]
    judged: ToleranceArgs,
    /// The net delay of the chain from SOURCE to TARGET, as `tf2_monitor SOURCE TARGET`
    /// gives it (exit 2 when the bag's tree has no such chain).
    #[arg(long, num_args = 2, value_names = ["SOURCE", "TARGET"])]
    chain: Vec<String>,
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
