//! Instrumenting an existing robot loop: a camera sees a cup, the detection is mapped into
//! the odometry frame, and the gripper reaches for it. Three lines change to audit it: make
//! a `Recorder`, and send inserts and lookups through it.
//!
//! ```sh
//! cargo run --release --example robot_loop -- --mistake mm --out recordings/mm_as_m.rrd
//! ```
//!
//! `--mistake` injects one frame mistake (`none`, `mm`, `optical`, `inverted`, `wxyz`,
//! `stale`); the recording shows at which hop the reach goes wrong. The `frame-audit demo`
//! command runs this same loop.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context as _;
use frame_audit::record::{Recorder, RecorderOptions, ViewEye};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{FrameId, LengthUnit, Stamp, Transform, convention};

/// The frame mistakes the loop can inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mistake {
    /// Nothing wrong: the reach lands on the cup.
    None,
    /// The camera mount typed in millimetres, declared as metres.
    Mm,
    /// The camera's optical frame read as its body frame (identity instead of REP 103).
    Optical,
    /// The camera mount stored the other way round (camera_from_base as base_from_camera).
    Inverted,
    /// The mount quaternion given as wxyz but read as xyzw.
    Wxyz,
    /// Odometry stops publishing after one second; lookups use a stale pose.
    Stale,
}

/// Where the cup really is, in odom (metres).
const CUP_IN_ODOM: [f64; 3] = [2.4, 0.6, 0.45];
const MOUNT_RPY: [f64; 3] = [0.0, 0.35, 0.05];
const MOUNT_M: [f64; 3] = [0.12075, 0.0, 0.31];
const TICKS: i64 = 30;
const TICK_NS: i64 = 100_000_000;
const START_NS: i64 = 1_000_000_000;

fn stamp(tick: i64) -> Stamp {
    Stamp::from_nanos(START_NS + tick * TICK_NS)
}

/// The robot drives an arc through odom at 0.5 m/s.
fn odom_from_base(tick: i64, sample_stamp: Stamp) -> anyhow::Result<Transform> {
    let t = tick as f64 * 0.1;
    Ok(Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, 0.08 * t)
        .translation_m([0.5 * t, 0.02 * t * t, 0.0])
        .stamp(sample_stamp)
        .authority("wheel_odometry")
        .build()?)
}

fn correct_mount() -> anyhow::Result<Transform> {
    let [r, p, y] = MOUNT_RPY;
    Ok(Transform::builder("base_link", "camera_link")
        .rpy(r, p, y)
        .translation_m(MOUNT_M)
        .static_edge()
        .authority("robot.urdf")
        .build()?)
}

fn mount(mistake: Mistake) -> anyhow::Result<Transform> {
    let [r, p, y] = MOUNT_RPY;
    let builder = Transform::builder("base_link", "camera_link")
        .static_edge()
        .authority("calibration.yaml");
    Ok(match mistake {
        Mistake::Mm => builder
            .rpy(r, p, y)
            .translation(MOUNT_M.map(|v| v * 1000.0), LengthUnit::Meter)
            .build()?,
        Mistake::Inverted => {
            let camera_from_base = correct_mount()?.inverse()?;
            let m = camera_from_base.linear();
            builder
                .matrix3_row_major(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])))
                .translation_m(camera_from_base.translation_given())
                .build()?
        }
        Mistake::Wxyz => builder
            .quat_xyzw(correct_mount()?.quat_wxyz()?)
            .translation_m(MOUNT_M)
            .build()?,
        _ => builder.rpy(r, p, y).translation_m(MOUNT_M).build()?,
    })
}

fn optical(mistake: Mistake) -> anyhow::Result<Transform> {
    Ok(if mistake == Mistake::Optical {
        Transform::builder("camera_link", "camera_optical_frame")
            .static_edge()
            .authority("camera_driver")
            .build()?
    } else {
        convention::body_from_optical_transform("camera_link", "camera_optical_frame")?
            .with_authority("camera_driver")
    })
}

/// The nominal tree (URDF values): the reference for the residual per hop.
fn nominal_tree() -> anyhow::Result<FrameTree> {
    let nominal = FrameTree::new();
    nominal.set_static_transform(&correct_mount()?)?;
    nominal.set_static_transform(&optical(Mistake::None)?)?;
    Ok(nominal)
}

/// What the camera really sees: the cup in the optical frame, from the true geometry.
fn detect(tick: i64) -> anyhow::Result<[f64; 3]> {
    let truth = FrameTree::new();
    truth.set_transform(&odom_from_base(tick, stamp(tick))?)?;
    truth.set_static_transform(&correct_mount()?)?;
    truth.set_static_transform(&optical(Mistake::None)?)?;
    let optical_from_odom = truth.lookup("camera_optical_frame", "odom", stamp(tick))?;
    Ok(optical_from_odom.apply_point(CUP_IN_ODOM))
}

/// Runs the loop, recording to `out`; returns the worst reach error in metres.
pub fn run(mistake: Mistake, out: &Path) -> anyhow::Result<f64> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    // Instrumentation, line 1: a recorder with the nominal tree as the reference, and the
    // typical detection (1.5 m ahead of the camera) as the probe point.
    let options = RecorderOptions {
        nominal: Some(Arc::new(nominal_tree()?)),
        probe_m: [0.1, 0.05, 1.5],
        world_frame: Some(FrameId::new("odom")?),
        // Behind and above the robot's start, looking down its path towards the cup.
        view_eye: Some(ViewEye {
            position_m: [-2.5, -3.0, 2.5],
            look_at_m: [1.2, 0.3, 0.3],
        }),
        ..RecorderOptions::default()
    };
    let recorder =
        Recorder::to_file(out, options).with_context(|| format!("opening {}", out.display()))?;

    let tree = FrameTree::new();
    // Instrumentation, line 2: inserts go through the recorder.
    recorder.set_static_transform(&tree, &mount(mistake)?)?;
    recorder.set_static_transform(&tree, &optical(mistake)?)?;
    let mut worst_m = 0.0f64;
    for tick in 0..TICKS {
        let publishing = mistake != Mistake::Stale || tick < 10;
        if publishing {
            recorder.set_transform(&tree, &odom_from_base(tick, stamp(tick))?)?;
        }
        let seen_in_optical = detect(tick)?;
        // Instrumentation, line 3: the lookup goes through the recorder. The stale variant
        // uses the latest transform for an image stamped now: the bug that passes silently
        // in tf2; the recorder checks the edges' ages against the image's stamp.
        let odom_from_optical = if mistake == Mistake::Stale {
            recorder.lookup_latest_for(&tree, "odom", "camera_optical_frame", stamp(tick))?
        } else {
            recorder.lookup(
                &tree,
                "odom",
                "camera_optical_frame",
                LookupTime::At(stamp(tick)),
            )?
        };
        let target = odom_from_optical.apply_point(seen_in_optical);
        let miss_m = target
            .iter()
            .zip(CUP_IN_ODOM)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        worst_m = worst_m.max(miss_m);
    }
    recorder.flush()?;
    let stats = recorder.stats();
    if stats.dropped_records > 0 {
        eprintln!("recorder dropped {} records", stats.dropped_records);
    }
    Ok(worst_m)
}

#[derive(clap::Parser)]
struct Args {
    /// The frame mistake to inject.
    #[arg(long, value_enum, default_value = "mm")]
    mistake: Mistake,
    /// Where to write the recording.
    #[arg(long, default_value = "recordings/robot_loop.rrd")]
    out: PathBuf,
}

#[allow(dead_code)] // the binary includes this file for its demo command
fn main() -> anyhow::Result<()> {
    let args = <Args as clap::Parser>::parse();
    let worst_m = run(args.mistake, &args.out)?;
    println!(
        "mistake {:?}: the gripper misses the cup by up to {worst_m:.3} m; recording written to {}",
        args.mistake,
        args.out.display()
    );
    Ok(())
}
