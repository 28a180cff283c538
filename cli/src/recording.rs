//! `--rrd PATH` and `--spawn`: a Rerun recording of what a command did.

use crate::input::Loaded;
use crate::output::Output;

#[cfg(feature = "rerun")]
pub use frame_audit::record::Recorder;

/// Without the `rerun` feature nothing records; asking for a recording is an error.
#[cfg(not(feature = "rerun"))]
#[derive(Debug, Clone, Default)]
pub struct Recorder;

#[cfg(not(feature = "rerun"))]
impl Recorder {
    pub fn is_enabled(&self) -> bool {
        false
    }
}

/// The hint printed when `--spawn` finds no viewer.
#[cfg(feature = "rerun")]
pub const VIEWER_HINT: &str = "the Rerun viewer is not installed (no `rerun` on PATH). \
     Install the version this build records for with `pip install rerun-sdk==0.36.3` (or \
     `cargo install rerun-cli --locked --version 0.36.3`), or write a file with --rrd PATH \
     and open it later with `rerun PATH`";

#[cfg(feature = "rerun")]
fn viewer_on_path() -> bool {
    let Some(path) = std::env::var_os("PATH") else {
        return false;
    };
    std::env::split_paths(&path).any(|dir| dir.join("rerun").is_file())
}

/// The recorder the flags ask for: a file, a spawned viewer, or none.
pub fn open(out: &Output, loaded: &Loaded) -> anyhow::Result<Recorder> {
    open_judged(out, loaded, &frame_audit::check::Tolerances::default())
}

/// [`open`], its checks judged with `tolerances` (the command's own, so the recording
/// and the printed report agree, and the eye takes the robot's extent from them).
#[cfg(feature = "rerun")]
pub fn open_judged(
    out: &Output,
    loaded: &Loaded,
    tolerances: &frame_audit::check::Tolerances,
) -> anyhow::Result<Recorder> {
    open_with(
        out,
        loaded,
        frame_audit::record::RecordingLayout::Lookups,
        tolerances,
    )
}

/// [`open`] for `perturb`: the recording opens on the perturbation test.
#[cfg(feature = "rerun")]
pub fn open_perturbation(out: &Output, loaded: &Loaded) -> anyhow::Result<Recorder> {
    open_with(
        out,
        loaded,
        frame_audit::record::RecordingLayout::Perturbation,
        &frame_audit::check::Tolerances::default(),
    )
}

/// [`open`] for `diagnose`: the recording opens on the diagnosis.
#[cfg(feature = "rerun")]
pub fn open_diagnosis(
    out: &Output,
    loaded: &Loaded,
    tolerances: &frame_audit::check::Tolerances,
) -> anyhow::Result<Recorder> {
    open_with(
        out,
        loaded,
        frame_audit::record::RecordingLayout::Diagnosis,
        tolerances,
    )
}

#[cfg(feature = "rerun")]
fn open_with(
    out: &Output,
    loaded: &Loaded,
    layout: frame_audit::record::RecordingLayout,
    tolerances: &frame_audit::check::Tolerances,
) -> anyhow::Result<Recorder> {
    use frame_audit::record::RecorderOptions;
    // The 3D view renders in the root of the file's first tree and looks at the robot.
    let world = world_frame(&loaded.file);
    let view_eye = world.and_then(|world| {
        let frames = frame_positions_m(loaded, world);
        frame_audit::record::ViewEye::around_robot(&frames, tolerances.robot_extent_m)
    });
    // No nominal tree: the file is the only source of values, so a residual against it
    // would be zero at every hop.
    let options = RecorderOptions {
        evidence_json: out.evidence.clone(),
        world_frame: world,
        view_eye,
        layout,
        tolerances: tolerances.clone(),
        ..RecorderOptions::default()
    };
    let recorder = match (&out.rrd, out.spawn) {
        (Some(_), true) => anyhow::bail!("give --rrd PATH or --spawn, not both"),
        (Some(path), false) => Recorder::to_file(path, options)?,
        (None, true) => {
            if !viewer_on_path() {
                anyhow::bail!("{VIEWER_HINT}");
            }
            Recorder::spawn_viewer(options).map_err(|e| anyhow::anyhow!("{e}; {VIEWER_HINT}"))?
        }
        // `--evidence` alone: record into memory for the evidence file only.
        (None, false) if out.evidence.is_some() => Recorder::in_memory(options)?.0,
        (None, false) => Recorder::disabled(),
    };
    if recorder.is_enabled() {
        // Draw the tree: every sample of every edge, as the file gives it.
        let shadow =
            frame_audit::tree::FrameTree::with_config(frame_audit::spec::config_for(&loaded.file));
        for edge in &loaded.file.edges {
            for sample in &edge.samples {
                if let Ok(t) = edge.transform(sample) {
                    // A refusal is recorded with its reason; the command's answers come
                    // from the loaded tree either way.
                    let _ = if edge.is_static {
                        recorder.set_static_transform(&shadow, &t)
                    } else {
                        recorder.set_transform(&shadow, &t)
                    };
                }
            }
        }
        // What reading the file found (a joint outside its limits) is about the file, not
        // an edge's numbers: without these lines the findings panel would be empty for it.
        file_findings(&recorder, &loaded.findings);
    }
    Ok(recorder)
}

/// The root of the tree the file's first edge belongs to.
#[cfg(feature = "rerun")]
fn world_frame(file: &frame_audit::spec::TreeFile) -> Option<frame_audit::FrameId> {
    let first = file.edges.first()?;
    let mut frame = first.parent.as_str();
    // A validated file has no cycle; the bound only guards a file that was not.
    for _ in 0..=file.edges.len() {
        match file.edges.iter().find(|e| e.child == frame) {
            Some(up) => frame = up.parent.as_str(),
            None => break,
        }
    }
    frame_audit::FrameId::new(frame).ok()
}

/// Where every frame of the file is in `world` at the latest common time, metres (frames
/// the tree cannot place are left out).
#[cfg(feature = "rerun")]
fn frame_positions_m(loaded: &Loaded, world: frame_audit::FrameId) -> Vec<[f64; 3]> {
    let mut names: Vec<&str> = loaded
        .file
        .edges
        .iter()
        .flat_map(|e| [e.parent.as_str(), e.child.as_str()])
        .collect();
    names.sort_unstable();
    names.dedup();
    names
        .into_iter()
        .filter_map(|frame| {
            let found = loaded
                .tree
                .lookup(world.as_str(), frame, frame_audit::tree::LookupTime::Latest)
                .ok()?;
            Some(found.apply_point([0.0; 3]))
        })
        .collect()
}

/// Records findings about the file (not about one transform's numbers) as lines in the
/// findings panel, one per finding, at the current lookup.
#[cfg(feature = "rerun")]
pub fn file_findings(recorder: &Recorder, findings: &[frame_audit::spec::FileFinding]) {
    use frame_audit::check::Severity;
    use frame_audit::observe::EventLevel;
    if !recorder.is_enabled() {
        return;
    }
    for finding in findings {
        let level = match finding.severity {
            Severity::Info => EventLevel::Info,
            Severity::Warn => EventLevel::Warn,
            Severity::Error => EventLevel::Error,
        };
        let subject = match (&finding.parent, &finding.child) {
            (Some(parent), Some(child)) => format!("{parent} -> {child}"),
            (None, Some(frame)) => format!("frame {frame}"),
            _ => "the file".to_owned(),
        };
        recorder.log_event(
            level,
            format!(
                "[{}] {} on {subject}: {}",
                finding.severity, finding.check, finding.message
            ),
            frame_audit::Stamp::ZERO,
        );
    }
}

#[cfg(not(feature = "rerun"))]
pub fn file_findings(_recorder: &Recorder, _findings: &[frame_audit::spec::FileFinding]) {}

/// Records a diagnosis: the diagnosed lookup hop by hop (the hop panel), then the
/// diagnosis's own scene, findings line and report.
#[cfg(feature = "rerun")]
pub fn diagnosis(
    recorder: &Recorder,
    tree: &frame_audit::tree::FrameTree,
    diagnosis: &frame_audit::diagnose::Diagnosis,
    top: usize,
) -> anyhow::Result<()> {
    if !recorder.is_enabled() {
        return Ok(());
    }
    // A failed lookup is recorded with its error; the diagnosis stands either way.
    let _ = recorder.lookup(
        tree,
        diagnosis.target.as_str(),
        diagnosis.source.as_str(),
        frame_audit::tree::LookupTime::At(diagnosis.query),
    );
    if let Some(rec) = recorder.recording_stream() {
        frame_audit::record::log_diagnosis_rows(rec, diagnosis, top)?;
    }
    Ok(())
}

#[cfg(not(feature = "rerun"))]
pub fn diagnosis(
    _recorder: &Recorder,
    _tree: &frame_audit::tree::FrameTree,
    _diagnosis: &frame_audit::diagnose::Diagnosis,
    _top: usize,
) -> anyhow::Result<()> {
    Ok(())
}

#[cfg(not(feature = "rerun"))]
pub fn open_diagnosis(
    out: &Output,
    loaded: &Loaded,
    tolerances: &frame_audit::check::Tolerances,
) -> anyhow::Result<Recorder> {
    open_judged(out, loaded, tolerances)
}

#[cfg(not(feature = "rerun"))]
pub fn open_judged(
    out: &Output,
    _loaded: &Loaded,
    _tolerances: &frame_audit::check::Tolerances,
) -> anyhow::Result<Recorder> {
    if out.rrd.is_some() || out.spawn || out.evidence.is_some() {
        anyhow::bail!(
            "this frame-audit was built without the rerun feature; --rrd, --spawn and \
             --evidence need it"
        );
    }
    Ok(Recorder)
}

/// Writes everything recorded before the command returns.
#[cfg(feature = "rerun")]
pub fn finish(recorder: &Recorder, out: &Output) -> anyhow::Result<()> {
    if recorder.is_enabled() {
        recorder.flush()?;
        if let Some(path) = &out.rrd
            && !out.json
        {
            eprintln!(
                "recording: {} (open it with `rerun {}`)",
                path.display(),
                path.display()
            );
        }
    }
    Ok(())
}

#[cfg(not(feature = "rerun"))]
pub fn finish(_recorder: &Recorder, _out: &Output) -> anyhow::Result<()> {
    Ok(())
}

/// Records a lookup (its chain hop by hop); the answer is the tree's either way.
#[cfg(feature = "rerun")]
pub fn lookup(
    recorder: &Recorder,
    tree: &frame_audit::tree::FrameTree,
    target: &str,
    source: &str,
    at: frame_audit::tree::LookupTime,
) {
    if recorder.is_enabled() {
        let _ = recorder.lookup(tree, target, source, at);
    }
}

/// Records a time-travel lookup (`--fixed`), as [`lookup`] records a plain one.
#[cfg(feature = "rerun")]
pub fn lookup_at_times(
    recorder: &Recorder,
    tree: &frame_audit::tree::FrameTree,
    (target, target_at): (&str, frame_audit::tree::LookupTime),
    (source, source_at): (&str, frame_audit::tree::LookupTime),
    fixed: &str,
) {
    if recorder.is_enabled() {
        let _ = recorder.lookup_at_times(tree, target, target_at, source, source_at, fixed);
    }
}

#[cfg(not(feature = "rerun"))]
pub fn lookup_at_times(
    _recorder: &Recorder,
    _tree: &frame_audit::tree::FrameTree,
    _target: (&str, frame_audit::tree::LookupTime),
    _source: (&str, frame_audit::tree::LookupTime),
    _fixed: &str,
) {
}

#[cfg(not(feature = "rerun"))]
pub fn lookup(
    _recorder: &Recorder,
    _tree: &frame_audit::tree::FrameTree,
    _target: &str,
    _source: &str,
    _at: frame_audit::tree::LookupTime,
) {
}

/// Records findings the command computed itself (a sample against its nominal value).
#[cfg(feature = "rerun")]
pub fn findings(recorder: &Recorder, findings: &[frame_audit::check::Finding]) {
    if recorder.is_enabled() && !findings.is_empty() {
        recorder.log_findings(findings);
    }
}

#[cfg(not(feature = "rerun"))]
pub fn findings(_recorder: &Recorder, _findings: &[frame_audit::check::Finding]) {}

/// Records the checks of one transform.
#[cfg(feature = "rerun")]
pub fn check(recorder: &Recorder, transform: &frame_audit::Transform) {
    if recorder.is_enabled() {
        let _ = recorder.check(transform);
    }
}

#[cfg(not(feature = "rerun"))]
pub fn check(_recorder: &Recorder, _transform: &frame_audit::Transform) {}

/// Records a chain's audit.
#[cfg(feature = "rerun")]
pub fn chain(
    recorder: &Recorder,
    chain: &[frame_audit::Transform],
    query: Option<frame_audit::Stamp>,
) {
    if recorder.is_enabled() {
        let _ = recorder.audit_chain(chain, query, None);
    }
}

#[cfg(not(feature = "rerun"))]
pub fn chain(
    _recorder: &Recorder,
    _chain: &[frame_audit::Transform],
    _query: Option<frame_audit::Stamp>,
) {
}

/// Records a known point pushed through a chain.
#[cfg(feature = "rerun")]
pub fn known_point(
    recorder: &Recorder,
    chain: &[frame_audit::Transform],
    point_m: [f64; 3],
    expected_m: [f64; 3],
) {
    if recorder.is_enabled() {
        let _ = recorder.known_point(chain, point_m, expected_m, None);
    }
}

#[cfg(not(feature = "rerun"))]
pub fn known_point(
    _recorder: &Recorder,
    _chain: &[frame_audit::Transform],
    _point_m: [f64; 3],
    _expected_m: [f64; 3],
) {
}
