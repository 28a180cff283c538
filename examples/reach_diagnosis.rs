//! The classic failure, diagnosed: a mobile manipulator drives past a table at 0.5 m/s,
//! its camera sees a cup, and the arm reaches 20 cm beside it. The odometry stopped
//! publishing 0.4 s before the reach, and the pipeline asked the tree for the latest
//! transform instead of the one at the camera's time, so it used a pose 0.4 s old.
//!
//! One known point is enough to say so: the cup's position on the table (surveyed in the
//! map) and where the pipeline put it. The diagnosis names the edge (`odom ->
//! base_link`), the mistake (`stale_timestamp`, the newest sample at 9.6 s used for a
//! query at 10 s) and ranks the alternatives; the recording shows the observed point,
//! the true point, where the top hypotheses put it and the findings line.
//!
//! ```sh
//! cargo run --example reach_diagnosis -- recordings/reach_diagnosis.rrd
//! ```

use std::path::PathBuf;

use anyhow::Context as _;
use frame_audit::diagnose::{self, KnownPoint, Options, Provenance, Query};
use frame_audit::record::log_diagnosis;
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{Stamp, Transform, convention};

/// The robot drives along map x at this speed (m/s), from x = 1 m at t = 5 s.
const SPEED_M_S: f64 = 0.5;
/// Odometry publishes at 100 Hz from 5 s and stops at 9.6 s.
const ODOMETRY_STOPS_S: f64 = 9.6;
/// The camera frame the cup is detected in, and the time the arm reaches.
const REACH_S: f64 = 10.0;

fn odom_from_base(time_s: f64) -> anyhow::Result<Transform> {
    Ok(Transform::builder("odom", "base_link")
        .translation_m([1.0 + SPEED_M_S * (time_s - 5.0), 0.0, 0.0])
        .stamp(Stamp::from_secs_f64(time_s)?)
        .authority("wheel_odometry")
        .build()?)
}

fn base_from_camera() -> anyhow::Result<Transform> {
    // The camera looks to the left of the robot, at the table it drives past.
    Ok(Transform::builder("base_link", "camera_link")
        .rpy(0.0, 0.35, std::f64::consts::FRAC_PI_2)
        .translation_m([0.1, 0.15, 1.1])
        .authority("robot.urdf")
        .build()?)
}

fn build_tree() -> anyhow::Result<FrameTree> {
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("map", "odom")
            .translation_m([0.5, -0.2, 0.0])
            .authority("localisation")
            .build()?,
    )?;
    tree.set_static_transform(&base_from_camera()?)?;
    tree.set_static_transform(&convention::body_from_optical_transform(
        "camera_link",
        "camera_optical_frame",
    )?)?;
    let mut k = 0;
    loop {
        let time_s = 5.0 + k as f64 * 0.01;
        if time_s > ODOMETRY_STOPS_S + 1e-9 {
            break;
        }
        tree.set_transform(&odom_from_base(time_s)?)?;
        k += 1;
    }
    Ok(tree)
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args().nth(1).map_or_else(
        || PathBuf::from("recordings/reach_diagnosis.rrd"),
        PathBuf::from,
    );
    let tree = build_tree()?;

    // The cup, detected 1.3 m in front of the camera at 10 s.
    let cup_in_optical = [0.05, 0.1, 1.3];
    // The bug: "latest" instead of the detection's time, so the pose is 0.4 s old.
    let map_from_optical = tree.lookup("map", "camera_optical_frame", LookupTime::Latest)?;
    let reached = map_from_optical.apply_point(cup_in_optical);
    // Where the cup really is: the robot kept driving (surveyed ground truth).
    let true_map_from_base = Transform::builder("map", "odom")
        .translation_m([0.5, -0.2, 0.0])
        .build()?
        .compose(&odom_from_base(REACH_S)?)?;
    let cup_in_base = base_from_camera()?.apply_point(
        convention::body_from_optical_transform("camera_link", "camera_optical_frame")?
            .apply_point(cup_in_optical),
    );
    let cup_in_map = true_map_from_base.apply_point(cup_in_base);
    let miss_m = (0..3)
        .map(|i| (reached[i] - cup_in_map[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    println!(
        "the arm reached {reached:.3?} in map; the cup is at {cup_in_map:.3?}: {:.0} cm beside it",
        miss_m * 100.0
    );

    let query = Query::new(
        "map",
        "camera_optical_frame",
        Stamp::from_secs_f64(REACH_S)?,
    )?;
    let point = KnownPoint::new(cup_in_optical, cup_in_map).observed(reached);
    let diagnosis = diagnose::diagnose(
        &tree,
        &query,
        &[point],
        &Provenance::new(),
        &Options::default(),
    )?;
    print!("{diagnosis}");
    println!("{}", serde_json::to_string_pretty(&diagnosis)?);

    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let rec = rerun::RecordingStreamBuilder::new("frame-audit reach diagnosis")
        .save(&out)
        .with_context(|| format!("opening {}", out.display()))?;
    log_diagnosis(&rec, &diagnosis, 3)?;
    rec.flush_blocking()?;
    println!("wrote {}", out.display());
    Ok(())
}
