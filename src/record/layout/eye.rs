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

/// Sends the blueprint, with the 3D view's eye when one is given. Rerun's Rust builder has
/// no setter for the eye, and the viewer's own choice can miss a scene that a mistake has
/// stretched over hundreds of metres, so the eye is logged into the blueprint store as
/// the viewer reads it (`view/<id>/EyeControls3D`).
pub(crate) fn send_blueprint(
    rec: &rerun::RecordingStream,
    application_id: &str,
    eye: Option<ViewEye>,
    has_reference: bool,
) -> Result<(), String> {
    // Rerun's blueprint sender panics when RERUN=off disables its inner stream.
    if !rec.is_enabled() || !rerun::decide_logging_enabled(true) {
        return Ok(());
    }
    let app = rerun::ApplicationId::new_or_unknown(application_id.to_owned());
    let (blueprint, spatial_path) = blueprint_and_3d_view(has_reference);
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
