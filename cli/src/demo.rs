//! The demo: a simulated robot (a camera on a mount, an odometry source, a cup 2.4 m
//! ahead) with one injected frame mistake, and its reach loop written as ordinary tf-style
//! code (`tree.set_transform`, `tree.lookup`). The loop knows nothing of recording: [`run`]
//! attaches a recorder to the tree with one line and every insert and lookup is recorded.
//! `frame-audit demo` and `examples/robot_loop.rs` (which includes this file) run it: the
//! demo robot is the command line's, not the library's API.

use std::path::Path;
use std::sync::Arc;

use thiserror::Error;

use frame_audit::convention;
use frame_audit::observe::EventLevel;
use frame_audit::record::{RecordError, Recorder, RecorderOptions, ViewEye};
use frame_audit::tree::{FrameTree, LookupTime, TreeError};
use frame_audit::{FrameError, FrameId, LengthUnit, Stamp};
use frame_audit::{Transform, TransformError};

/// The frame mistakes the demo can inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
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

impl Mistake {
    /// Every mistake, in the order the command line lists them.
    pub const ALL: [Mistake; 6] = [
        Mistake::None,
        Mistake::Mm,
        Mistake::Optical,
        Mistake::Inverted,
        Mistake::Wxyz,
        Mistake::Stale,
    ];

    /// The command-line name (`none`, `mm`, `optical`, `inverted`, `wxyz`, `stale`).
    pub fn name(self) -> &'static str {
        match self {
            Mistake::None => "none",
            Mistake::Mm => "mm",
            Mistake::Optical => "optical",
            Mistake::Inverted => "inverted",
            Mistake::Wxyz => "wxyz",
            Mistake::Stale => "stale",
        }
    }
}

impl std::str::FromStr for Mistake {
    type Err = DemoError;

    fn from_str(name: &str) -> Result<Mistake, DemoError> {
        Mistake::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| DemoError::UnknownMistake {
                given: name.to_owned(),
                known: Mistake::ALL.iter().map(|m| m.name()).collect(),
            })
    }
}

impl std::fmt::Display for Mistake {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Why the demo could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DemoError {
    /// A mistake name that is not one of [`Mistake::ALL`].
    #[error("unknown mistake \"{given}\"; expected one of {}", known.join(", "))]
    UnknownMistake {
        /// The name given.
        given: String,
        /// The names known.
        known: Vec<&'static str>,
    },
    /// A transform of the simulation could not be built.
    #[error(transparent)]
    Transform(#[from] TransformError),
    /// A frame name was refused.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// The tree refused an insert or a lookup failed.
    #[error(transparent)]
    Tree(#[from] TreeError),
    /// The recording could not be opened or flushed.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The recording's directory could not be created.
    #[error("cannot create {path}: {reason}")]
    Directory {
        /// The directory.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
}

/// Where the cup really is, in odom (metres).
pub const CUP_IN_ODOM: [f64; 3] = [2.4, 0.6, 0.45];
const MOUNT_RPY: [f64; 3] = [0.0, 0.35, 0.05];
const MOUNT_M: [f64; 3] = [0.12075, 0.0, 0.31];
/// Ticks of the loop, 10 Hz from 1 s.
pub const TICKS: i64 = 30;
const TICK_NS: i64 = 100_000_000;
const START_NS: i64 = 1_000_000_000;
/// A reach that lands farther than this from the cup is a miss.
pub const MISS_M: f64 = 0.02;

/// The stamp of a tick.
pub fn stamp(tick: i64) -> Stamp {
    Stamp::from_nanos(START_NS + tick * TICK_NS)
}

/// The simulated robot: its true geometry, and the transforms its software publishes
/// (one of them wrong, as chosen).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimulatedRobot {
    /// The injected mistake.
    pub mistake: Mistake,
}

impl SimulatedRobot {
    /// The robot with `mistake` injected.
    pub fn new(mistake: Mistake) -> SimulatedRobot {
        SimulatedRobot { mistake }
    }

    /// Odometry at a tick: the robot drives an arc through odom at 0.5 m/s.
    ///
    /// # Errors
    ///
    /// None in practice (the numbers are finite); the builder's error otherwise.
    pub fn odom_from_base(&self, tick: i64) -> Result<Transform, TransformError> {
        let t = tick as f64 * 0.1;
        Transform::builder("odom", "base_link")
            .rpy(0.0, 0.0, 0.08 * t)
            .translation_m([0.5 * t, 0.02 * t * t, 0.0])
            .stamp(stamp(tick))
            .authority("wheel_odometry")
            .build()
    }

    /// Whether odometry publishes at this tick (it stops at 1 s for [`Mistake::Stale`]).
    pub fn publishes_odometry(&self, tick: i64) -> bool {
        self.mistake != Mistake::Stale || tick < 10
    }

    /// The camera mount as the URDF has it.
    fn correct_mount() -> Result<Transform, TransformError> {
        let [r, p, y] = MOUNT_RPY;
        Transform::builder("base_link", "camera_link")
            .rpy(r, p, y)
            .translation_m(MOUNT_M)
            .static_edge()
            .authority("robot.urdf")
            .build()
    }

    /// The camera mount as the robot's calibration file publishes it.
    ///
    /// # Errors
    ///
    /// The builder's error (none for the mistakes simulated).
    pub fn mount(&self) -> Result<Transform, TransformError> {
        let [r, p, y] = MOUNT_RPY;
        let builder = Transform::builder("base_link", "camera_link")
            .static_edge()
            .authority("calibration.yaml");
        match self.mistake {
            Mistake::Mm => builder
                .rpy(r, p, y)
                .translation(MOUNT_M.map(|v| v * 1000.0), LengthUnit::Meter)
                .build(),
            Mistake::Inverted => {
                let camera_from_base = SimulatedRobot::correct_mount()?.rigid_inverse();
                let m = camera_from_base.linear();
                builder
                    .matrix3_row_major(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])))
                    .translation_m(camera_from_base.translation_given())
                    .build()
            }
            Mistake::Wxyz => builder
                .quat_xyzw(SimulatedRobot::correct_mount()?.quat_wxyz()?)
                .translation_m(MOUNT_M)
                .build(),
            _ => builder.rpy(r, p, y).translation_m(MOUNT_M).build(),
        }
    }

    /// The camera's optical frame as its driver publishes it.
    ///
    /// # Errors
    ///
    /// The builder's error (none for the mistakes simulated).
    pub fn optical(&self) -> Result<Transform, TransformError> {
        if self.mistake == Mistake::Optical {
            Transform::builder("camera_link", "camera_optical_frame")
                .static_edge()
                .authority("camera_driver")
                .build()
        } else {
            Ok(
                convention::body_from_optical_transform("camera_link", "camera_optical_frame")?
                    .with_authority("camera_driver"),
            )
        }
    }

    /// The nominal tree (URDF values): the reference for the residual per hop.
    ///
    /// # Errors
    ///
    /// The tree's error (none for this geometry).
    pub fn nominal_tree() -> Result<FrameTree, DemoError> {
        let nominal = FrameTree::new();
        nominal.set_static_transform(&SimulatedRobot::correct_mount()?)?;
        nominal.set_static_transform(&SimulatedRobot::new(Mistake::None).optical()?)?;
        Ok(nominal)
    }

    /// What the camera really sees at a tick: the cup in the optical frame, from the
    /// true geometry (computed without a tree, so nothing of it is recorded).
    ///
    /// # Errors
    ///
    /// A composition error (none for this geometry).
    pub fn detect(&self, tick: i64) -> Result<[f64; 3], TransformError> {
        let truth = SimulatedRobot::new(Mistake::None);
        let odom_from_optical = frame_audit::observe::quiet(|| {
            self.odom_from_base(tick)?
                .compose(&SimulatedRobot::correct_mount()?)?
                .compose(&truth.optical()?)
        })?;
        Ok(odom_from_optical.rigid_inverse().apply_point(CUP_IN_ODOM))
    }
}

/// One reach: where the gripper was sent and where the cup was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// The tick's stamp.
    pub stamp: Stamp,
    /// Where the chain put the detection, in odom: where the gripper went.
    pub target_in_odom_m: [f64; 3],
    /// Where the cup really was, in odom.
    pub cup_in_odom_m: [f64; 3],
    /// The distance between the two.
    pub miss_m: f64,
}

/// The robot's loop, as its software would have it: publish the mount, then each tick
/// publish odometry, look up `odom_from_camera_optical_frame` for the detection and send
/// the gripper there. Plain tree calls only; `on_reach` sees every reach.
///
/// # Errors
///
/// The tree's refusal or lookup error.
pub fn reach_loop(
    tree: &FrameTree,
    robot: &SimulatedRobot,
    mut on_reach: impl FnMut(&Reach),
) -> Result<f64, DemoError> {
    tree.set_static_transform(&robot.mount()?)?;
    tree.set_static_transform(&robot.optical()?)?;
    let mut worst_m = 0.0f64;
    for tick in 0..TICKS {
        if robot.publishes_odometry(tick) {
            tree.set_transform(&robot.odom_from_base(tick)?)?;
        }
        let seen_in_optical = robot.detect(tick)?;
        // The stale variant asks for the latest transform for an image stamped now: the
        // bug that passes silently in tf2.
        let at = if robot.mistake == Mistake::Stale {
            LookupTime::Latest
        } else {
            LookupTime::At(stamp(tick))
        };
        let odom_from_optical = tree.lookup("odom", "camera_optical_frame", at)?;
        let target = odom_from_optical.apply_point(seen_in_optical);
        let miss_m = target
            .iter()
            .zip(CUP_IN_ODOM)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        worst_m = worst_m.max(miss_m);
        on_reach(&Reach {
            stamp: stamp(tick),
            target_in_odom_m: target,
            cup_in_odom_m: CUP_IN_ODOM,
            miss_m,
        });
    }
    Ok(worst_m)
}

/// The program's own view of its reaches, logged on the recording's timelines: the
/// gripper's goal and the cup as points, a line when the reaches start missing, and a
/// summary at the end (one line, not one per reach).
#[derive(Debug)]
pub struct ReachLog<'a> {
    recorder: &'a Recorder,
    misses: usize,
    last: Option<Stamp>,
}

impl<'a> ReachLog<'a> {
    /// A log into `recorder`.
    pub fn new(recorder: &'a Recorder) -> ReachLog<'a> {
        ReachLog {
            recorder,
            misses: 0,
            last: None,
        }
    }

    /// Logs one reach.
    pub fn reach(&mut self, reach: &Reach) {
        let r = self.recorder;
        // The frame names are constants, so these cannot fail.
        let _ = r.log_target("gripper goal", "odom", reach.target_in_odom_m, reach.stamp);
        let _ = r.log_observed("cup", "odom", reach.cup_in_odom_m, reach.stamp);
        if reach.miss_m > MISS_M {
            if self.misses == 0 {
                r.log_event(
                    EventLevel::Warn,
                    format!(
                        "reach at {}: the gripper went {:.3} m from the cup",
                        reach.stamp, reach.miss_m
                    ),
                    reach.stamp,
                );
            }
            self.misses += 1;
        }
        self.last = Some(reach.stamp);
    }

    /// Logs the summary line.
    pub fn finish(self, worst_miss_m: f64) {
        let Some(stamp) = self.last else {
            return;
        };
        let level = if self.misses > 0 {
            EventLevel::Warn
        } else {
            EventLevel::Info
        };
        self.recorder.log_event(
            level,
            format!(
                "{} of {TICKS} reaches missed the cup by more than {MISS_M} m (worst {worst_miss_m:.3} m)",
                self.misses
            ),
            stamp,
        );
    }
}

/// What a demo run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoOutcome {
    /// The worst distance between the gripper and the cup, metres.
    pub worst_miss_m: f64,
    /// Records the recorder dropped (0 unless the machine could not keep up).
    pub dropped_records: u64,
}

/// The recorder options of the demo: the nominal tree as the reference, a typical
/// detection (2 m ahead of the camera and half a metre to its right, where its label
/// clears the frame names at the default eye) as the probe point, and a view from behind
/// and above the robot's start, looking down its path towards the cup.
///
/// # Errors
///
/// The nominal tree's error (none for this geometry).
pub fn recorder_options() -> Result<RecorderOptions, DemoError> {
    Ok(RecorderOptions {
        nominal: Some(Arc::new(SimulatedRobot::nominal_tree()?)),
        probe_m: [0.5, 0.05, 2.0],
        world_frame: Some(FrameId::new("odom")?),
        view_eye: Some(ViewEye {
            position_m: [-0.4, -2.4, 1.7],
            look_at_m: [1.5, 0.3, 0.35],
        }),
        ..RecorderOptions::default()
    })
}

/// Runs the loop with `mistake` injected, recording to `out` (and the evidence record to
/// `evidence_json`, when given): one line attaches the recorder to the loop's tree; each
/// reach adds the target, the cup and a line saying whether it missed.
///
/// # Errors
///
/// [`DemoError::Directory`] or [`DemoError::Record`] when the recording cannot be
/// written; the loop's errors otherwise.
pub fn run(
    mistake: Mistake,
    out: &Path,
    evidence_json: Option<&Path>,
) -> Result<DemoOutcome, DemoError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| DemoError::Directory {
            path: dir.display().to_string(),
            reason: e.to_string(),
        })?;
    }
    let options = RecorderOptions {
        evidence_json: evidence_json.map(Path::to_path_buf),
        ..recorder_options()?
    };
    let recorder = Recorder::to_file(out, options)?;
    let tree = FrameTree::new();
    tree.attach(&recorder); // the audit: one line
    let mut log = ReachLog::new(&recorder);
    let worst_miss_m = reach_loop(&tree, &SimulatedRobot::new(mistake), |reach| {
        log.reach(reach)
    })?;
    log.finish(worst_miss_m);
    recorder.flush()?;
    Ok(DemoOutcome {
        worst_miss_m,
        dropped_records: recorder.stats().dropped_records,
    })
}
