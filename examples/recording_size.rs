//! How big a recording is: a 1 kHz loop with one audited 5-edge lookup per cycle, written
//! with the full recorder (no triggered mode), and the file's bytes per audited lookup.
//!
//! ```sh
//! cargo run --release --example recording_size                   # 60 s, no mistake
//! cargo run --release --example recording_size -- --mistake mm   # findings every lookup
//! cargo run --release --example recording_size -- --odom-hz 1000 --lag-ms 0
//! cargo run --release --example recording_size -- --seconds 5 --breakdown
//! ```
//!
//! Wheel odometry (`odom -> base_link`) publishes at 100 Hz (`--odom-hz`); every cycle
//! the loop looks up `odom <- camera_optical_frame` for data 10 ms old (`--lag-ms`), between
//! two odometry samples, through `base_link -> torso`, `torso -> head`, `head ->
//! camera_link` and the optical frame, all static. With `--moving-head` the head's pan
//! joint (`torso -> head`) publishes every cycle too; `--odom-hz 1000 --lag-ms 0` gives
//! every lookup a sample of its own.
//! The recorder has the nominal tree (URDF values) as its reference. The goal: one minute
//! (60,000 lookups) fits in a 25 MB bug-report attachment.
//!
//! `--breakdown` decodes the file again and prints the encoded (compressed) bytes per
//! entity, largest first.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context as _;
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::FrameTree;
use frame_audit::{LengthUnit, Stamp, Transform, convention};

/// The issue's limit for an attachment, in decimal megabytes (GitHub says "25MB"; 25 MiB
/// would be 26,214,400 bytes).
const LIMIT_BYTES: f64 = 25_000_000.0;
const CYCLE_NS: i64 = 1_000_000;

#[derive(clap::Parser)]
struct Args {
    /// Seconds of the 1 kHz loop to record.
    #[arg(long, default_value_t = 60)]
    seconds: i64,
    /// `none`, or `mm`: the camera mount typed in millimetres and declared as metres, so
    /// every lookup has findings.
    #[arg(long, default_value = "none")]
    mistake: String,
    /// Where to write the recording (default: a temporary file, removed afterwards).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the encoded bytes per entity.
    #[arg(long)]
    breakdown: bool,
    /// The head's pan joint publishes every cycle too (two dynamic edges instead of one).
    #[arg(long)]
    moving_head: bool,
    /// How often odometry publishes, Hz (1000: a new sample for every lookup).
    #[arg(long, default_value_t = 100)]
    odom_hz: i64,
    /// How old the data each lookup is for, milliseconds (the lookup is at the cycle's
    /// stamp minus this, between two odometry samples).
    #[arg(long, default_value_t = 10)]
    lag_ms: i64,
}

fn static_edge(
    parent: &str,
    child: &str,
    xyz_m: [f64; 3],
    rpy: [f64; 3],
) -> anyhow::Result<Transform> {
    Ok(Transform::builder(parent, child)
        .rpy(rpy[0], rpy[1], rpy[2])
        .translation_m(xyz_m)
        .static_edge()
        .authority("robot.urdf")
        .build()?)
}

/// The static edges as the URDF has them.
fn urdf_edges() -> anyhow::Result<Vec<Transform>> {
    Ok(vec![
        static_edge("base_link", "torso", [0.0, 0.0, 0.4], [0.0; 3])?,
        static_edge("head", "camera_link", [0.08, 0.0, 0.12], [0.0, 0.3, 0.0])?,
        convention::body_from_optical_transform("camera_link", "camera_optical_frame")?
            .with_authority("camera_driver"),
    ])
}

fn odom_from_base(cycle: i64) -> anyhow::Result<Transform> {
    let t = cycle as f64 * 1e-3;
    Ok(Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, 0.05 * t)
        .translation_m([0.4 * t, 0.01 * t * t, 0.0])
        .stamp(Stamp::from_nanos(cycle * CYCLE_NS))
        .authority("wheel_odometry")
        .build()?)
}

fn torso_from_head(cycle: i64) -> anyhow::Result<Transform> {
    let t = cycle as f64 * 1e-3;
    Ok(Transform::builder("torso", "head")
        .rpy(0.0, 0.0, 0.3 * (0.5 * t).sin())
        .translation_m([0.0, 0.0, 0.6])
        .stamp(Stamp::from_nanos(cycle * CYCLE_NS))
        .authority("joint_states")
        .build()?)
}

fn main() -> anyhow::Result<()> {
    let args = <Args as clap::Parser>::parse();
    let with_mistake = match args.mistake.as_str() {
        "none" => false,
        "mm" => true,
        other => anyhow::bail!("unknown mistake {other:?}; expected none or mm"),
    };
    let path = args.out.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("frame-audit-size-{}.rrd", std::process::id()))
    });
    let nominal = FrameTree::new();
    for edge in urdf_edges()? {
        nominal.set_static_transform(&edge)?;
    }
    // The loop runs faster than 1 kHz here; instead of the recorder's timer, a flush every
    // `send_every` cycles sends what a real 1 kHz loop sends at the default file interval:
    // the same chunks, so the same bytes.
    let defaults = RecorderOptions::default();
    let send_every = (defaults.file_flush_interval.as_millis() as i64).max(1);
    let options = RecorderOptions {
        nominal: Some(Arc::new(nominal)),
        file_flush_interval: std::time::Duration::from_secs(3600),
        ..defaults
    };
    let recorder =
        Recorder::to_file(&path, options).with_context(|| format!("opening {}", path.display()))?;
    let tree = FrameTree::new();
    tree.attach(&recorder);
    for mut edge in urdf_edges()? {
        if with_mistake && edge.from_frame().as_str() == "camera_link" {
            edge = Transform::builder("head", "camera_link")
                .rpy(0.0, 0.3, 0.0)
                .translation([80.0, 0.0, 120.0], LengthUnit::Meter)
                .static_edge()
                .authority("calibration.yaml")
                .build()?;
        }
        tree.set_static_transform(&edge)?;
    }
    let cycles = args.seconds * 1000;
    let odom_every = (1000 / args.odom_hz.clamp(1, 1000)).max(1);
    for cycle in 0..cycles {
        if cycle % odom_every == 0 {
            tree.set_transform(&odom_from_base(cycle)?)?;
        }
        if args.moving_head {
            tree.set_transform(&torso_from_head(cycle)?)?;
        } else if cycle == 0 {
            tree.set_static_transform(&torso_from_head(0)?.with_static(true))?;
        }
        // The first cycles have no data that old yet.
        let data_ns = (cycle - args.lag_ms).max(0) * CYCLE_NS;
        tree.lookup("odom", "camera_optical_frame", Stamp::from_nanos(data_ns))?;
        if cycle % send_every == send_every - 1 {
            recorder.flush()?;
        }
    }
    recorder.flush()?;
    let stats = recorder.stats();
    drop(recorder);
    let bytes = std::fs::metadata(&path)?.len() as f64;
    let per_lookup = bytes / cycles.max(1) as f64;
    let minute = per_lookup * 60_000.0;
    println!(
        "{cycles} audited 5-edge lookups ({} s at 1 kHz, odometry at {} Hz, {} dynamic edge(s), \
         lookups {} ms behind, mistake {}): {:.0} bytes, {per_lookup:.0} bytes per audited \
         lookup; one minute (60,000 lookups) is {:.1} MB ({}), dropped records: {}",
        args.seconds,
        1000 / odom_every,
        if args.moving_head { 2 } else { 1 },
        args.lag_ms,
        args.mistake,
        bytes,
        minute / 1e6,
        if minute <= LIMIT_BYTES {
            "fits in 25,000,000 bytes"
        } else {
            "does NOT fit in 25,000,000 bytes"
        },
        stats.dropped_records
    );
    if args.breakdown {
        print_breakdown(&path)?;
    }
    if args.out.is_none() {
        let _ = std::fs::remove_file(&path);
    }
    Ok(())
}

/// Re-encodes every message of the file and sums the encoded bytes per entity.
fn print_breakdown(path: &std::path::Path) -> anyhow::Result<()> {
    use rerun::external::re_log_encoding::{DecoderApp, Encoder};
    use rerun::log::{Chunk, LogMsg};
    let file = std::io::BufReader::new(std::fs::File::open(path)?);
    let mut encoder = Encoder::local()?;
    let mut per_entity: HashMap<String, (u64, u64)> = HashMap::new();
    for message in DecoderApp::decode_eager(file)? {
        let message = message?;
        let bytes = encoder.append(&message)?;
        let entity = match &message {
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(arrow)?;
                let prefix = if store.is_blueprint() {
                    "(blueprint) "
                } else {
                    ""
                };
                (format!("{prefix}{}", chunk.entity_path()), chunk.num_rows())
            }
            _ => ("(other messages)".to_owned(), 0),
        };
        let slot = per_entity.entry(entity.0).or_default();
        slot.0 += bytes;
        slot.1 += entity.1 as u64;
    }
    let mut rows: Vec<_> = per_entity.into_iter().collect();
    rows.sort_by_key(|(_, (bytes, _))| std::cmp::Reverse(*bytes));
    println!("{:>12} {:>10}  entity", "bytes", "rows");
    for (entity, (bytes, n)) in rows {
        println!("{bytes:>12} {n:>10}  {entity}");
    }
    Ok(())
}
