//! Where the 3D view looks from, and sending the blueprint with it.

use rerun::EntityPath;
use rerun::blueprint::BlueprintActivation;
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;

use super::blueprint::blueprint_and_3d_view;
use super::timelines::TIMELINE_BLUEPRINT;

/// Where the 3D view looks from and at, in the world frame (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewEye {
    /// The eye's position.
    pub position_m: [f64; 3],
    /// The point it looks at.
    pub look_at_m: [f64; 3],
}

/// The eye's direction from what it looks at: behind, to the right and above, as in the
/// demo (x forward, z up), so the robot's forward axis runs into the screen.
const EYE_DIRECTION: [f64; 3] = [-0.55, -0.75, 0.4];

impl ViewEye {
    /// An eye on the robot: it looks at the middle of the frames that lie within
    /// `robot_extent_m` of their median position (a frame a mistake threw hundreds of
    /// metres away is left out: its hop then runs off the screen, as it should, instead of
    /// shrinking the robot to a dot), from far enough back to see them all. `None` without
    /// a finite position or a positive extent.
    ///
    /// ```
    /// use frame_audit::record::ViewEye;
    ///
    /// // A robot within a metre, and a camera a millimetre mistake put 310 m up.
    /// let frames = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.1], [0.6, 0.1, 0.3], [120.0, 0.0, 310.0]];
    /// let eye = ViewEye::around_robot(&frames, 2.0).expect("an eye");
    /// assert!(eye.look_at_m[2] < 1.0);
    /// let distance_m: f64 =
    ///     (0..3).map(|i| (eye.position_m[i] - eye.look_at_m[i]).powi(2)).sum::<f64>().sqrt();
    /// assert!(distance_m < 10.0);
    ///
    /// // Frames 100 m apart along three axes: their median is near none, the nearest
    /// // frame is looked at, and the eye is finite.
    /// let apart = [[100.0, 0.0, 0.0], [0.0, 100.0, 0.0], [0.0, 0.0, 100.0]];
    /// let eye = ViewEye::around_robot(&apart, 2.0).expect("an eye");
    /// assert!(eye.look_at_m.iter().chain(&eye.position_m).all(|v| v.is_finite()));
    /// assert!(ViewEye::around_robot(&[[f64::MAX, 0.0, 0.0]], 2.0).is_none());
    /// ```
    pub fn around_robot(frames_m: &[[f64; 3]], robot_extent_m: f64) -> Option<ViewEye> {
        if robot_extent_m.is_nan() || robot_extent_m <= 0.0 {
            return None;
        }
        let finite: Vec<[f64; 3]> = frames_m
            .iter()
            .copied()
            .filter(|p| p.iter().all(|v| v.is_finite()))
            .collect();
        if finite.is_empty() {
            return None;
        }
        let median: [f64; 3] = std::array::from_fn(|axis| {
            let mut values: Vec<f64> = finite.iter().map(|p| p[axis]).collect();
            values.sort_by(f64::total_cmp);
            values[values.len() / 2]
        });
        let distance =
            |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
        let mut robot: Vec<[f64; 3]> = finite
            .iter()
            .copied()
            .filter(|p| distance(*p, median) <= robot_extent_m)
            .collect();
        // The median is taken axis by axis, so it may lie near no frame (three frames
        // 100 m apart along three axes): then the frame nearest it is the robot.
        if robot.is_empty()
            && let Some(nearest) = finite
                .iter()
                .copied()
                .min_by(|a, b| distance(*a, median).total_cmp(&distance(*b, median)))
        {
            robot.push(nearest);
        }
        let lowest: [f64; 3] =
            std::array::from_fn(|i| robot.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min));
        let highest: [f64; 3] =
            std::array::from_fn(|i| robot.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max));
        let look_at_m: [f64; 3] = std::array::from_fn(|i| (lowest[i] + highest[i]) / 2.0);
        // Back far enough for the robot's half-diagonal to fill about a quarter of the
        // view; never closer than 3.5 m (the demo's distance), so a small robot still
        // leaves room for the faulty hop's label, 2 m to the left on its leader.
        let radius_m = distance(lowest, highest) / 2.0;
        let back_m = (4.0 * radius_m).max(3.5);
        let norm = distance(EYE_DIRECTION, [0.0; 3]);
        let position_m: [f64; 3] =
            std::array::from_fn(|i| look_at_m[i] + EYE_DIRECTION[i] / norm * back_m);
        // Positions near f64's limits overflow the distances: no eye rather than NaN.
        let finite_eye = position_m.iter().chain(&look_at_m).all(|v| v.is_finite());
        finite_eye.then_some(ViewEye {
            position_m,
            look_at_m,
        })
    }
}

/// Sends the blueprint, with the 3D view's eye when one is given. Rerun's Rust builder has
/// no setter for the eye, and the viewer's own choice can miss a scene that a mistake has
/// stretched over hundreds of metres, so the eye is logged into the blueprint store as
/// the viewer reads it (`view/<id>/EyeControls3D`).
pub(crate) fn send_blueprint(
    rec: &rerun::RecordingStream,
    application_id: &str,
    eye: Option<ViewEye>,
    has_reference: bool,
    layout: super::RecordingLayout,
) -> Result<(), String> {
    let (blueprint, spatial_path) = match layout {
        super::RecordingLayout::Lookups => blueprint_and_3d_view(has_reference),
        super::RecordingLayout::Perturbation => {
            super::blueprint::perturbation_blueprint_and_3d_view(has_reference)
        }
        // The diagnosis's scene is drawn around its points: the viewer's own eye fits it.
        super::RecordingLayout::Diagnosis => (
            super::super::diagnosis::diagnosis_blueprint_with_hops(),
            None,
        ),
    };
    send_blueprint_with_eye(rec, application_id, blueprint, spatial_path, eye)
}

/// Sends `blueprint` (active and default), with `eye` on its 3D view at `spatial_path`
/// when both are given.
pub(crate) fn send_blueprint_with_eye(
    rec: &rerun::RecordingStream,
    application_id: &str,
    blueprint: rerun::blueprint::Blueprint,
    spatial_path: Option<EntityPath>,
    eye: Option<ViewEye>,
) -> Result<(), String> {
    // Rerun's blueprint sender panics when RERUN=off disables its inner stream.
    if !rec.is_enabled() || !rerun::decide_logging_enabled(true) {
        return Ok(());
    }
    let app = rerun::ApplicationId::new_or_unknown(application_id.to_owned());
    let (scratch, storage) = rerun::RecordingStreamBuilder::new(app.clone())
        .memory()
        .map_err(|e| e.to_string())?;
    blueprint
        .send(
            &scratch,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )
        .map_err(|e| e.to_string())?;
    let mut messages = Vec::new();
    let mut activation = None;
    for message in storage.take() {
        match message {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            other if other.store_id().is_blueprint() => messages.push(other),
            _ => {}
        }
    }
    let Some(activation) = activation else {
        return Err("the blueprint produced no activation command".to_owned());
    };
    if let (Some(eye), Some(path)) = (eye, spatial_path) {
        messages.extend(eye_messages(app, &activation, eye, &path)?);
    }
    rec.send_blueprint(messages, activation);
    Ok(())
}

fn eye_messages(
    app: rerun::ApplicationId,
    activation: &BlueprintActivationCommand,
    eye: ViewEye,
    view_path: &EntityPath,
) -> Result<Vec<LogMsg>, String> {
    let (stream, storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(activation.blueprint_id.recording_id().clone())
        .blueprint()
        .memory()
        .map_err(|e| e.to_string())?;
    // The viewer reads blueprint data on this timeline.
    stream.set_time_sequence(TIMELINE_BLUEPRINT, 0);
    let f32s = |v: [f64; 3]| v.map(|x| x as f32);
    stream
        .log(
            format!("{view_path}/EyeControls3D"),
            &EyeControls3D::new()
                .with_position(f32s(eye.position_m))
                .with_look_target(f32s(eye.look_at_m))
                .with_eye_up([0.0_f32, 0.0, 1.0]),
        )
        .map_err(|e| e.to_string())?;
    Ok(storage
        .take()
        .into_iter()
        .filter(|m| matches!(m, LogMsg::ArrowMsg(..)))
        .collect())
}
