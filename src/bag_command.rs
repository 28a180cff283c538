//! `frame-audit bag`: a thin wrapper over [`frame_audit::bag`].

use std::path::PathBuf;

use anyhow::Context;
use frame_audit::bag::{self, BagOptions};

/// Arguments of `frame-audit bag`.
#[derive(clap::Args)]
pub struct BagArgs {
    /// Bags: .mcap or .db3 files, rosbag2 directories, or folders of bags.
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// Another tf2_msgs/msg/TFMessage topic to read besides /tf and /tf_static (repeat it).
    #[arg(long = "topic")]
    topics: Vec<String>,
    /// Write a Rerun recording of the audit (one bag only).
    #[arg(long)]
    rrd: Option<PathBuf>,
}

/// Runs the command and returns the exit status: 0 when nothing reaches warning, 1 when
/// something does, 2 when a bag cannot be read.
pub fn run(args: &BagArgs) -> anyhow::Result<i32> {
    let mut options = BagOptions::default();
    options.extra_topics = args.topics.clone();
    let mut paths = Vec::new();
    let mut unreadable = Vec::new();
    for path in &args.paths {
        match bag::expand_bag_paths(path) {
            Ok(found) => paths.extend(found),
            Err(e) => unreadable.push(e),
        }
    }
    let single = paths.len() == 1 && unreadable.is_empty() && args.paths.len() == 1;
    if let Some(rrd) = &args.rrd {
        anyhow::ensure!(single, "--rrd takes exactly one bag");
        return record(&paths, rrd, &options, args.json);
    }
    if single {
        let Some(path) = paths.first() else {
            return Ok(2);
        };
        return match bag::audit_bag(path, &options) {
            Ok(report) => {
                print_one(&report, args.json)?;
                Ok(i32::from(report.has_problems()))
            }
            Err(e) => {
                eprintln!("frame-audit bag: {e}");
                Ok(2)
            }
        };
    }
    let mut fleet = bag::audit_bags(&paths, &options);
    for e in unreadable {
        fleet.errors.push(bag::FleetError {
            bag: e.path().display().to_string(),
            error: e.to_string(),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&fleet)?);
    } else {
        print!("{fleet}");
    }
    for e in &fleet.errors {
        eprintln!("frame-audit bag: {}", e.error);
    }
    Ok(if !fleet.errors.is_empty() {
        2
    } else {
        i32::from(fleet.bags.iter().any(|b| b.has_problems()))
    })
}

fn print_one(report: &bag::BagReport, json: bool) -> anyhow::Result<()> {
    if json {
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
fn record(
    paths: &[PathBuf],
    rrd: &std::path::Path,
    options: &BagOptions,
    json: bool,
) -> anyhow::Result<i32> {
    let Some(path) = paths.first() else {
        return Ok(2);
    };
    match bag::recording::record_bag(path, rrd, options) {
        Ok(report) => {
            print_one(&report, json)?;
            eprintln!("recording: {}", rrd.display());
            Ok(i32::from(report.has_problems()))
        }
        Err(bag::recording::RecordError::Bag(e)) => {
            eprintln!("frame-audit bag: {e}");
            Ok(2)
        }
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(feature = "rerun"))]
fn record(
    _paths: &[PathBuf],
    _rrd: &std::path::Path,
    _options: &BagOptions,
    _json: bool,
) -> anyhow::Result<i32> {
    anyhow::bail!("--rrd needs frame-audit built with the `rerun` feature")
}
