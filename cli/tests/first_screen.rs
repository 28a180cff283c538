//! What the first screen of each command's recording holds, read from the recording itself
//! without the viewer: the blueprint it carries names the views and the entities each one
//! shows, and every view on the first screen (a tab behind another is not) must have
//! something to draw at the start and at the end of the time panel's timeline, and every
//! entity a 3D view draws must be in a frame with a path to the view's frame at the instant
//! the viewer opens on (else the viewer puts an error badge on the view); a bag's, at every
//! instant. The 3D view of a recording of a tree file or a bag must also carry an eye (the
//! viewer's own choice can miss a robot whose mistake stretched the scene over hundreds of
//! metres, and zoomed in on one sensor of a bag).

mod common;

use std::collections::HashMap;

use common::{data, run};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_log_types::{LogMsg, StoreId};
use rerun::log::Chunk;

/// One view of the active blueprint.
#[derive(Debug)]
struct View {
    id: String,
    class: String,
    name: String,
    origin: String,
    /// `+ /a/**`, `- /b`: the view's query, or `+ origin/**` without one.
    queries: Vec<String>,
    has_eye: bool,
    /// The eye's position and the point it looks at, when the blueprint sets them.
    eye: Option<([f32; 3], [f32; 3])>,
}

/// A recording read back: its data chunks, the active blueprint's views on the first screen
/// and the time panel's timeline.
struct Screen {
    chunks: Vec<Chunk>,
    views: Vec<View>,
    timeline: Option<String>,
    /// The time panel follows the latest data: the viewer opens at the timeline's end,
    /// else at its start.
    follows: bool,
}

fn strings(chunk: &Chunk, component: &str) -> Vec<String> {
    let Some(descriptor) = chunk
        .component_descriptors()
        .find(|d| d.component.as_str() == component)
    else {
        return Vec::new();
    };
    chunk
        .iter_slices::<String>(descriptor.component)
        .flat_map(|batch| batch.into_iter().map(|s| s.to_string()))
        .collect()
}

fn u8s(chunk: &Chunk, component: &str) -> Vec<u8> {
    let Some(descriptor) = chunk
        .component_descriptors()
        .find(|d| d.component.as_str() == component)
    else {
        return Vec::new();
    };
    chunk
        .iter_slices::<u8>(descriptor.component)
        .flat_map(|batch| batch.to_vec())
        .collect()
}

fn read(path: &std::path::Path) -> Screen {
    let bytes = std::fs::read(path).expect("the recording exists");
    let mut data = Vec::new();
    let mut blueprints: HashMap<StoreId, Vec<Chunk>> = HashMap::new();
    let mut active = None;
    for message in DecoderApp::decode_lazy(bytes.as_slice()) {
        match message.expect("the recording decodes") {
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                if store.is_blueprint() {
                    blueprints.entry(store).or_default().push(chunk);
                } else {
                    data.push(chunk);
                }
            }
            LogMsg::BlueprintActivationCommand(command) if command.make_active => {
                active = Some(command.blueprint_id);
            }
            _ => {}
        }
    }
    let active = active.expect("the recording activates a blueprint");
    let chunks = blueprints.remove(&active).unwrap_or_default();
    // Views that are a tab behind the first of their container are not on the first screen.
    let mut hidden: Vec<String> = Vec::new();
    let mut timeline = None;
    let mut follows = false;
    let mut views: HashMap<String, View> = HashMap::new();
    let mut queries: HashMap<String, Vec<String>> = HashMap::new();
    let mut eyes: Vec<String> = Vec::new();
    let mut eye_at: HashMap<String, ([f32; 3], [f32; 3])> = HashMap::new();
    for chunk in &chunks {
        let path = chunk.entity_path().to_string();
        if path.starts_with("/container/") && u8s(chunk, "ContainerBlueprint:container_kind") == [1]
        {
            // ContainerKind 1 is Tabs.
            let contents = strings(chunk, "ContainerBlueprint:contents");
            hidden.extend(contents.into_iter().skip(1));
        }
        if path == "/time_panel" {
            if let Some(name) = strings(chunk, "TimePanelBlueprint:timeline").pop() {
                timeline = Some(name);
            }
            if let Some(state) = u8s(chunk, "TimePanelBlueprint:play_state").pop() {
                // PlayState 3 is Following.
                follows = state == 3;
            }
        }
        if let Some(rest) = path.strip_prefix("/view/") {
            let mut parts = rest.splitn(2, '/');
            let id = parts.next().unwrap_or_default().to_owned();
            match parts.next() {
                None => {
                    let class = strings(chunk, "ViewBlueprint:class_identifier");
                    if let Some(class) = class.first() {
                        views.insert(
                            id.clone(),
                            View {
                                id: id.clone(),
                                class: class.clone(),
                                name: strings(chunk, "ViewBlueprint:display_name")
                                    .pop()
                                    .unwrap_or_default(),
                                origin: strings(chunk, "ViewBlueprint:space_origin")
                                    .pop()
                                    .unwrap_or_else(|| "/".to_owned()),
                                queries: Vec::new(),
                                has_eye: false,
                                eye: None,
                            },
                        );
                    }
                }
                Some("ViewContents") => {
                    queries
                        .entry(id)
                        .or_default()
                        .extend(strings(chunk, "ViewContents:query"));
                }
                Some("EyeControls3D") => {
                    let vector = |component: &str| {
                        let descriptor = chunk
                            .component_descriptors()
                            .find(|d| d.component.as_str() == component)?;
                        chunk
                            .iter_slices::<[f32; 3]>(descriptor.component)
                            .filter_map(|batch| batch.first().copied())
                            .last()
                    };
                    if let (Some(position), Some(look_at)) = (
                        vector("EyeControls3D:position"),
                        vector("EyeControls3D:look_target"),
                    ) {
                        eye_at.insert(id.clone(), (position, look_at));
                    }
                    eyes.push(id);
                }
                Some(_) => {}
            }
        }
    }
    let views = views
        .into_values()
        .filter(|v| !hidden.contains(&format!("/view/{}", v.id)))
        .map(|mut v| {
            v.queries = queries
                .remove(&v.id)
                .filter(|q| !q.is_empty())
                .unwrap_or_else(|| vec![format!("+ {}/**", v.origin.trim_end_matches('/'))]);
            v.has_eye = eyes.contains(&v.id);
            v.eye = eye_at.get(&v.id).copied();
            v
        })
        .collect();
    Screen {
        chunks: data,
        views,
        timeline,
        follows,
    }
}

/// Whether `entity` is picked by the query expression `rule` (`/a/**` or `/a`).
fn matches(rule: &str, entity: &str) -> bool {
    match rule.strip_suffix("/**") {
        Some(root) => root.is_empty() || entity == root || entity.starts_with(&format!("{root}/")),
        None => entity == rule,
    }
}

fn shows(view: &View, entity: &str) -> bool {
    let mut shown = false;
    for query in &view.queries {
        let query = query.replace("$origin", view.origin.trim_end_matches('/'));
        let query = query.trim();
        if let Some(rule) = query.strip_prefix("+ ") {
            shown |= matches(rule.trim(), entity);
        } else if let Some(rule) = query.strip_prefix("- ") {
            shown &= !matches(rule.trim(), entity);
        } else {
            // A rule without a sign includes.
            shown |= matches(query, entity);
        }
    }
    shown
}

/// The components a view of `class` draws; metadata such as `parent` or
/// `CoordinateFrame:frame` alone draws nothing.
fn draws(class: &str, component: &str) -> bool {
    let prefixes: &[&str] = match class {
        "3D" => &[
            "Points3D:positions",
            "LineStrips3D:strips",
            "TransformAxes3D:",
            "Arrows3D:vectors",
            "Boxes3D:",
        ],
        "TimeSeries" => &["Scalars:scalars"],
        "TextLog" => &["TextLog:text"],
        "TextDocument" => &["TextDocument:text"],
        _ => &[""],
    };
    prefixes.iter().any(|p| component.starts_with(p))
}

fn time_column<'a>(chunk: &'a Chunk, timeline: &str) -> Option<&'a rerun::TimeColumn> {
    chunk
        .timelines()
        .iter()
        .find(|(name, _)| name.as_str() == timeline)
        .map(|(_, column)| column)
}

/// Whether the view has something to draw at `time` on `timeline`: a 3D view or a text
/// document shows the latest row at or before the time (or a static one); a plot, a log
/// or a table shows every row on the timeline, so for them "at the start" and "at the
/// end" are one question: is any row of theirs on it. At the end a latest-at view is
/// empty only after a `Clear`, which no frame-audit recording logs; the start is where a
/// 3D view or a document can fail (a hop panel written only after the first lookup).
fn has_data_at(screen: &Screen, view: &View, timeline: &str, time: i64) -> bool {
    let latest_at = matches!(view.class.as_str(), "3D" | "TextDocument");
    screen.chunks.iter().any(|chunk| {
        if !shows(view, &chunk.entity_path().to_string()) {
            return false;
        }
        if !chunk
            .component_descriptors()
            .any(|d| draws(&view.class, d.component.as_str()))
        {
            return false;
        }
        if chunk.is_static() {
            return true;
        }
        let Some(column) = time_column(chunk, timeline) else {
            return false;
        };
        !latest_at || column.times_raw().iter().any(|t| *t <= time)
    })
}

/// The views on the first screen that have nothing to draw at the timeline's start or
/// end, in words; empty when every view is filled.
fn empty_views(screen: &Screen) -> Vec<String> {
    let Some(timeline) = screen.timeline.as_deref() else {
        return vec!["the blueprint names no timeline for the time panel".to_owned()];
    };
    let times: Vec<i64> = screen
        .chunks
        .iter()
        .filter_map(|c| time_column(c, timeline))
        .flat_map(|c| c.times_raw().iter().copied())
        .collect();
    let (Some(start), Some(end)) = (times.iter().min(), times.iter().max()) else {
        return vec![format!("no row is on the timeline {timeline}")];
    };
    let mut empty = Vec::new();
    if std::env::var_os("FIRST_SCREEN_DEBUG").is_some() {
        for c in &screen.chunks {
            let comps: Vec<String> = c
                .component_descriptors()
                .map(|d| d.component.as_str().to_owned())
                .collect();
            eprintln!(
                "{} static={} {:?} {:?}",
                c.entity_path(),
                c.is_static(),
                comps,
                c.timelines().keys().collect::<Vec<_>>()
            );
        }
    }
    for view in &screen.views {
        for (when, time) in [("start", *start), ("end", *end)] {
            if !has_data_at(screen, view, timeline, time) {
                empty.push(format!(
                    "{} view \"{}\" ({}) is empty at the {when} of {timeline}",
                    view.class,
                    view.name,
                    view.queries.join(", ")
                ));
            }
        }
    }
    empty.sort();
    empty
}

fn record(name: &str, args: &[&str]) -> (Screen, std::path::PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let rrd = dir.path().join(format!("{name}.rrd"));
    let rrd_arg = rrd.display().to_string();
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--rrd", &rrd_arg]);
    let ran = run(&all);
    assert!(
        ran.status == 0 || ran.status == 1,
        "{name}: exit {}: {}",
        ran.status,
        ran.stderr
    );
    (read(&rrd), rrd, dir)
}

fn assert_filled(name: &str, screen: &Screen) {
    assert!(
        !screen.views.is_empty(),
        "{name}: the blueprint shows no view"
    );
    let empty = empty_views(screen);
    assert!(empty.is_empty(), "{name}: {}", empty.join("\n"));
    let lost = unplaceable(screen);
    assert!(lost.is_empty(), "{name}: {}", lost.join("\n"));
}

/// One row of a component: its entity, its time on a timeline (`None`: static), its row
/// id (which orders rows of one time) and its value.
struct Row<T> {
    entity: String,
    time: Option<i64>,
    row: rerun::log::RowId,
    value: T,
}

/// The rows of `component` on `timeline` (static rows too; a temporal row not on the
/// timeline is not shown on it), each turned into a value by `read`.
fn rows<T>(
    screen: &Screen,
    timeline: &str,
    component: &str,
    mut read: impl FnMut(&Chunk, rerun::ComponentIdentifier) -> Vec<T>,
) -> Vec<Row<T>> {
    let mut out = Vec::new();
    for chunk in &screen.chunks {
        let Some(descriptor) = chunk
            .component_descriptors()
            .find(|d| d.component.as_str() == component)
        else {
            continue;
        };
        // A static chunk's rows hold on every timeline; a temporal one's only on its own.
        let name = if chunk.is_static() {
            rerun::TimelineName::log_tick()
        } else {
            match chunk.timelines().keys().find(|n| n.as_str() == timeline) {
                Some(name) => *name,
                None => continue,
            }
        };
        let indices = chunk.iter_component_indices(name, descriptor.component);
        for ((time, row), value) in indices.zip(read(chunk, descriptor.component)) {
            out.push(Row {
                entity: chunk.entity_path().to_string(),
                time: (!time.is_static()).then(|| time.as_i64()),
                row,
                value,
            });
        }
    }
    out
}

fn string_rows(screen: &Screen, timeline: &str, component: &str) -> Vec<Row<String>> {
    rows(screen, timeline, component, |chunk, c| {
        chunk
            .iter_slices::<String>(c)
            .map(|batch| batch.first().map(|s| s.to_string()).unwrap_or_default())
            .collect()
    })
}

/// The latest row of each entity at `time`, as the viewer's latest-at query picks it: a
/// static row wins over every temporal one.
fn latest_at<T>(rows: &[Row<T>], time: i64) -> HashMap<&str, &T> {
    let mut best: HashMap<&str, (bool, i64, rerun::log::RowId, &T)> = HashMap::new();
    for r in rows {
        let key = match r.time {
            None => (true, i64::MIN, r.row),
            Some(t) if t <= time => (false, t, r.row),
            Some(_) => continue,
        };
        let better = best
            .get(r.entity.as_str())
            .is_none_or(|(s, t, id, _)| key > (*s, *t, *id));
        if better {
            best.insert(&r.entity, (key.0, key.1, key.2, &r.value));
        }
    }
    best.into_iter().map(|(e, (_, _, _, v))| (e, v)).collect()
}

/// The frame relations at `time`: each entity's latest `Transform3D` parent and child.
fn edges_at(parents: &[Row<String>], children: &[Row<String>], time: i64) -> Vec<(String, String)> {
    let parents = latest_at(parents, time);
    let children = latest_at(children, time);
    parents
        .iter()
        .filter_map(|(entity, parent)| {
            children
                .get(entity)
                .map(|child| ((*parent).clone(), (*child).clone()))
        })
        .collect()
}

fn reached_from(root: &str, edges: &[(String, String)]) -> Vec<String> {
    let mut reached = vec![root.to_owned()];
    loop {
        let before = reached.len();
        for (parent, child) in edges {
            if reached.contains(parent) && !reached.contains(child) {
                reached.push(child.clone());
            } else if reached.contains(child) && !reached.contains(parent) {
                reached.push(parent.clone());
            }
        }
        if reached.len() == before {
            return reached;
        }
    }
}

/// The entities a 3D view draws that, at some instant of `timeline`, are in a frame with
/// no path to the frame the view renders in (its origin's `CoordinateFrame`): the viewer
/// then puts a red error badge on the view ("No transform path from ... to the view's
/// target frame"). An entity whose `CoordinateFrame` is not logged yet at that instant is
/// in the frame its path implies (`tf#/frames/map`), which nothing connects.
fn unplaceable_at(screen: &Screen, timeline: &str, instants: &[i64]) -> Vec<String> {
    let frames = string_rows(screen, timeline, "CoordinateFrame:frame");
    let parents = string_rows(screen, timeline, "Transform3D:parent_frame");
    let children = string_rows(screen, timeline, "Transform3D:child_frame");
    let start = timeline_range(screen, timeline).map_or(i64::MIN, |(start, _)| start);
    let mut lost = Vec::new();
    for view in screen.views.iter().filter(|v| v.class == "3D") {
        let drawn: Vec<String> = {
            let mut drawn: Vec<String> = screen
                .chunks
                .iter()
                .filter(|c| {
                    shows(view, &c.entity_path().to_string())
                        && c.component_descriptors()
                            .any(|d| draws(&view.class, d.component.as_str()))
                })
                .map(|c| c.entity_path().to_string())
                .collect();
            drawn.sort();
            drawn.dedup();
            drawn
        };
        for &time in instants {
            let frame_of = latest_at(&frames, time);
            let Some(root) = frame_of.get(view.origin.as_str()) else {
                continue;
            };
            let reached = reached_from(root, &edges_at(&parents, &children, time));
            for entity in &drawn {
                let frame = frame_of
                    .get(entity.as_str())
                    .map(|f| (*f).clone())
                    .unwrap_or_else(|| format!("tf#{entity} (no CoordinateFrame yet)"));
                if !reached.contains(&frame) {
                    let when = if time == start {
                        " (the first instant)"
                    } else {
                        ""
                    };
                    lost.push(format!(
                        "3D view \"{}\" at {time}{when} on {timeline} shows {entity} in \
                         {frame}, which has no path to {root}",
                        view.name
                    ));
                }
            }
        }
    }
    lost.sort();
    lost.dedup();
    lost
}

/// The first and last time of any row on `timeline`.
fn timeline_range(screen: &Screen, timeline: &str) -> Option<(i64, i64)> {
    let times = screen
        .chunks
        .iter()
        .filter_map(|c| time_column(c, timeline))
        .flat_map(|c| c.times_raw().iter().copied());
    times.fold(None, |range, t| match range {
        None => Some((t, t)),
        Some((lo, hi)) => Some((t.min(lo), t.max(hi))),
    })
}

/// Every instant of `timeline` at which what a 3D view can place may change: its first and
/// last, and every time a frame relation or an entity's frame is logged.
fn every_instant(screen: &Screen, timeline: &str) -> Vec<i64> {
    let Some((start, end)) = timeline_range(screen, timeline) else {
        return Vec::new();
    };
    let mut instants = vec![start, end];
    for component in [
        "CoordinateFrame:frame",
        "Transform3D:parent_frame",
        "Transform3D:child_frame",
    ] {
        instants.extend(
            string_rows(screen, timeline, component)
                .iter()
                .filter_map(|r| r.time),
        );
    }
    instants.sort_unstable();
    instants.dedup();
    instants
}

/// [`unplaceable_at`] the instant the viewer opens the recording on: the time panel's
/// timeline's end when it follows the latest data, else its start.
fn unplaceable(screen: &Screen) -> Vec<String> {
    let Some(timeline) = screen.timeline.as_deref() else {
        return Vec::new();
    };
    let Some((start, end)) = timeline_range(screen, timeline) else {
        return Vec::new();
    };
    let opening = if screen.follows { end } else { start };
    unplaceable_at(screen, timeline, &[opening])
}

/// [`unplaceable_at`] every instant of `timeline`.
fn unplaceable_throughout(screen: &Screen, timeline: &str) -> Vec<String> {
    unplaceable_at(screen, timeline, &every_instant(screen, timeline))
}

type Pose = ([f64; 4], [f64; 3]);

fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let p = quat_mul(
        quat_mul(q, [v[0], v[1], v[2], 0.0]),
        [-q[0], -q[1], -q[2], q[3]],
    );
    [p[0], p[1], p[2]]
}

/// `a * b` for poses `(rotation xyzw, translation)`.
fn compose(a: Pose, b: Pose) -> Pose {
    let t = rotate(a.0, b.1);
    (
        quat_mul(a.0, b.0),
        [t[0] + a.1[0], t[1] + a.1[1], t[2] + a.1[2]],
    )
}

fn invert(a: Pose) -> Pose {
    let q = [-a.0[0], -a.0[1], -a.0[2], a.0[3]];
    let t = rotate(q, a.1);
    (q, [-t[0], -t[1], -t[2]])
}

/// The view's root frame at `time` on `timeline` and the origin of each frame it can
/// place then, in the root's frame (metres), from the recording's `Transform3D` rows.
fn origins_at(
    screen: &Screen,
    view: &View,
    timeline: &str,
    time: i64,
) -> Option<(String, HashMap<String, [f64; 3]>)> {
    let frames = string_rows(screen, timeline, "CoordinateFrame:frame");
    let root = latest_at(&frames, time)
        .get(view.origin.as_str())?
        .to_string();
    let parents = string_rows(screen, timeline, "Transform3D:parent_frame");
    let children = string_rows(screen, timeline, "Transform3D:child_frame");
    let translations = rows(screen, timeline, "Transform3D:translation", |chunk, c| {
        chunk
            .iter_slices::<[f32; 3]>(c)
            .map(|b| b.first().map_or([0.0; 3], |t| t.map(f64::from)))
            .collect()
    });
    let rotations = rows(screen, timeline, "Transform3D:quaternion", |chunk, c| {
        chunk
            .iter_slices::<[f32; 4]>(c)
            .map(|b| b.first().map_or([0.0, 0.0, 0.0, 1.0], |q| q.map(f64::from)))
            .collect()
    });
    let (parents, children) = (latest_at(&parents, time), latest_at(&children, time));
    let (translations, rotations) = (latest_at(&translations, time), latest_at(&rotations, time));
    // parent_from_child per relation.
    let edges: Vec<(String, String, Pose)> = parents
        .iter()
        .filter_map(|(entity, parent)| {
            let child = children.get(entity)?;
            let t = translations.get(entity).map_or([0.0; 3], |t| **t);
            let q = rotations.get(entity).map_or([0.0, 0.0, 0.0, 1.0], |q| **q);
            Some(((*parent).clone(), (*child).clone(), (q, t)))
        })
        .collect();
    let mut placed: HashMap<String, Pose> =
        HashMap::from([(root.clone(), ([0.0, 0.0, 0.0, 1.0], [0.0; 3]))]);
    loop {
        let before = placed.len();
        for (parent, child, parent_from_child) in &edges {
            match (placed.get(parent).copied(), placed.get(child).copied()) {
                (Some(root_from_parent), None) => {
                    placed.insert(child.clone(), compose(root_from_parent, *parent_from_child));
                }
                (None, Some(root_from_child)) => {
                    placed.insert(
                        parent.clone(),
                        compose(root_from_child, invert(*parent_from_child)),
                    );
                }
                _ => {}
            }
        }
        if placed.len() == before {
            break;
        }
    }
    Some((root, placed.into_iter().map(|(f, p)| (f, p.1)).collect()))
}

/// The 3D view opens looking at the robot: `robot` and every frame within a metre of it
/// (its sensors), as the view places them at the first instant of the time panel's
/// timeline, lie within 25 degrees of the eye's line of sight, from at most 12 m away.
fn assert_eye_on_the_robot(name: &str, screen: &Screen, robot: &str) {
    let timeline = screen.timeline.as_deref().expect("a timeline");
    let start = screen
        .chunks
        .iter()
        .filter_map(|c| time_column(c, timeline))
        .flat_map(|c| c.times_raw().iter().copied())
        .min()
        .expect("rows on the timeline");
    for view in screen.views.iter().filter(|v| v.class == "3D") {
        let (position, look_at) = view
            .eye
            .unwrap_or_else(|| panic!("{name}: the 3D view \"{}\" has no eye", view.name));
        let (position, look_at) = (position.map(f64::from), look_at.map(f64::from));
        let (root, origins) = origins_at(screen, view, timeline, start)
            .unwrap_or_else(|| panic!("{name}: the 3D view renders in no frame"));
        let robot_at = *origins
            .get(robot)
            .unwrap_or_else(|| panic!("{name}: {robot} has no path to {root} at the start"));
        let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let sight = sub(look_at, position);
        assert!(
            norm(sight) <= 12.0,
            "{name}: the eye is {:.1} m from what it looks at",
            norm(sight)
        );
        let mut near: Vec<(&String, &[f64; 3])> = origins
            .iter()
            .filter(|(_, p)| norm(sub(**p, robot_at)) <= 1.0)
            .collect();
        near.sort_by(|a, b| a.0.cmp(b.0));
        assert!(
            near.len() >= 2,
            "{name}: {robot} has no sensor near it: {origins:?}"
        );
        for (frame, at) in near {
            let to = sub(*at, position);
            let cos =
                (to[0] * sight[0] + to[1] * sight[1] + to[2] * sight[2]) / (norm(to) * norm(sight));
            let angle_deg = cos.clamp(-1.0, 1.0).acos().to_degrees();
            assert!(
                angle_deg <= 25.0,
                "{name}: {frame} (at {at:?} in {root}) is {angle_deg:.0} degrees off the eye's \
                 line of sight (eye {position:?}, looking at {look_at:?})"
            );
        }
    }
}

fn assert_eye_on_3d(name: &str, screen: &Screen) {
    let views_3d: Vec<&View> = screen.views.iter().filter(|v| v.class == "3D").collect();
    assert!(!views_3d.is_empty(), "{name}: no 3D view");
    for view in views_3d {
        assert!(
            view.has_eye,
            "{name}: the 3D view \"{}\" has no eye",
            view.name
        );
    }
}

/// The text of every row of `entity`'s text log.
fn log_lines(screen: &Screen, entity: &str) -> Vec<String> {
    screen
        .chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
        .flat_map(|c| strings(c, "TextLog:text"))
        .collect()
}

#[test]
fn lookup_on_a_tree_file_opens_on_the_robot_with_every_view_filled() {
    let file = data("mistakes.yaml");
    let (screen, _, _dir) = record(
        "lookup",
        &[
            "lookup",
            &file,
            "--target",
            "map",
            "--source",
            "camera_optical_frame",
        ],
    );
    assert_filled("lookup", &screen);
    assert_eye_on_3d("lookup", &screen);
}

#[test]
fn trace_opens_with_every_view_filled() {
    let file = data("mistakes.yaml");
    let (screen, _, _dir) = record(
        "trace",
        &[
            "trace",
            &file,
            "--target",
            "map",
            "--source",
            "camera_link",
            "--point",
            "1,0,0",
            "--expect",
            "1.5,0,0.3",
        ],
    );
    assert_filled("trace", &screen);
    assert_eye_on_3d("trace", &screen);
}

#[test]
fn check_on_a_tree_file_opens_with_every_view_filled() {
    let file = data("mistakes.yaml");
    let (screen, _, _dir) = record("check", &["check", &file]);
    assert_filled("check", &screen);
    assert_eye_on_3d("check", &screen);
}

#[test]
fn check_of_a_urdf_puts_the_file_findings_in_the_findings_panel() {
    // A joint outside its limits is a finding of the file (the joint), not of an edge's
    // numbers: it used to reach the report and not the recording.
    let file = data("urdf/arm.urdf");
    let urdf = std::fs::read_to_string(&file).expect("the arm");
    let (joint, upper) = first_joint_with_upper_limit(&urdf);
    // Just past the limit: far past a full turn it would read as degrees instead.
    let value = format!("{joint}={}", upper + 0.001);
    let (screen, _, _dir) = record("check_urdf", &["check", &file, "--joint", &value]);
    assert_filled("check of a URDF", &screen);
    let lines = log_lines(&screen, "/findings/program");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("joint_limit") && l.contains(&joint)),
        "no joint_limit line for {joint} in {lines:?}"
    );
}

/// The first revolute or prismatic joint with a `<limit upper=..>`, and that limit.
fn first_joint_with_upper_limit(urdf: &str) -> (String, f64) {
    let mut name = None;
    for line in urdf.lines() {
        let line = line.trim();
        if line.starts_with("<joint ") && (line.contains("revolute") || line.contains("prismatic"))
        {
            name = attribute(line, "name");
        }
        if line.starts_with("<limit")
            && let (Some(joint), Some(upper)) = (&name, attribute(line, "upper"))
            && let Ok(upper) = upper.parse::<f64>()
        {
            return (joint.clone(), upper);
        }
    }
    panic!("the URDF has no limited joint");
}

fn attribute(line: &str, key: &str) -> Option<String> {
    let start = line.find(&format!("{key}=\""))? + key.len() + 2;
    let end = line.get(start..)?.find('"')? + start;
    line.get(start..end).map(str::to_owned)
}

#[test]
fn diagnose_opens_on_the_chain_the_points_and_the_named_edge() {
    let file = data("diagnose/inverted_mount.yaml");
    let (screen, _, _dir) = record(
        "diagnose",
        &[
            "diagnose",
            &file,
            "--target",
            "odom",
            "--source",
            "camera_link",
            "--at",
            "2",
            "--point",
            "1.5,0.2,-0.1",
            "--expect",
            "2.899,1.130,-0.229",
        ],
    );
    assert_filled("diagnose", &screen);
    let lines = log_lines(&screen, "/findings");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("base_link -> camera_link") && l.contains("inverted_edge")),
        "the findings do not name the edge: {lines:?}"
    );
    // The named edge is drawn, red and labelled with its hop and mistake, on the screen.
    let labels: Vec<String> = screen
        .chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/diagnosis/chain/named_edge")
        .flat_map(|c| strings(c, "LineStrips3D:labels"))
        .collect();
    assert!(
        labels
            .iter()
            .any(|l| l.starts_with("hop ") && l.contains("base_link -> camera_link: inverted_edge")),
        "no labelled named edge: {labels:?}"
    );
    assert!(
        screen
            .views
            .iter()
            .any(|v| shows(v, "/diagnosis/chain/named_edge")),
        "no view shows the named edge"
    );
}

#[test]
fn bag_opens_with_every_view_filled_on_a_clean_bag_too() {
    // A bag of two trees (`disconnected`) too: the view shows the tree it can place.
    for bag in [
        "bags/clean.mcap",
        "bags/fault_clock_domain.mcap",
        "bags/fault_disconnected.mcap",
    ] {
        let file = data(bag);
        let (screen, _, _dir) = record("bag", &["bag", &file]);
        assert_filled(bag, &screen);
    }
}

#[test]
fn bag_plots_an_edge_on_another_clock_apart() {
    let file = data("bags/fault_clock_domain.mcap");
    let (screen, _, _dir) = record("bag_clock", &["bag", &file]);
    // The delay plot of the edges on the bag's clock holds no value near 1e9 s.
    let delay_view = screen
        .views
        .iter()
        .find(|v| v.class == "TimeSeries" && v.name.contains("delay") && !v.name.contains("clock"))
        .expect("a delay plot");
    let worst_s = screen
        .chunks
        .iter()
        .filter(|c| shows(delay_view, &c.entity_path().to_string()))
        .flat_map(|c| {
            let descriptor = c
                .component_descriptors()
                .find(|d| d.component.as_str() == "Scalars:scalars")
                .map(|d| d.component);
            descriptor
                .map(|d| c.iter_slices::<f64>(d).flat_map(|s| s.to_vec()).collect())
                .unwrap_or_else(Vec::new)
        })
        .fold(0.0_f64, |a, b| a.max(b.abs()));
    assert!(worst_s > 0.0, "the delay plot has no value");
    assert!(
        worst_s < 1e6,
        "the delay plot runs to {worst_s} s: an edge on another clock squashes the others"
    );
    // And the other clock's edge has its own plot, filled.
    assert!(
        screen
            .views
            .iter()
            .any(|v| v.class == "TimeSeries" && v.name.contains("clock")),
        "no plot for the edge on another clock: {:?}",
        screen.views.iter().map(|v| &v.name).collect::<Vec<_>>()
    );
}

#[test]
fn demo_opens_with_every_view_filled() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let rrd = dir.path().join("demo.rrd");
    let out = rrd.display().to_string();
    let ran = run(&["demo", "--out", &out]);
    assert!(ran.status == 0 || ran.status == 1, "demo: {}", ran.stderr);
    let screen = read(&rrd);
    assert_filled("demo", &screen);
    assert_eye_on_3d("demo", &screen);
}

#[test]
fn an_empty_view_is_caught() {
    // The reader must be able to fail: a blueprint whose 3D view shows an entity nothing
    // was logged on is reported empty.
    let dir = tempfile::tempdir().expect("a temporary directory");
    let rrd = dir.path().join("empty_view.rrd");
    let file = data("mistakes.yaml");
    let out = rrd.display().to_string();
    let ran = run(&[
        "lookup",
        &file,
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--rrd",
        &out,
    ]);
    assert!(ran.status == 0 || ran.status == 1, "{}", ran.stderr);
    let mut screen = read(&rrd);
    for view in &mut screen.views {
        view.queries = vec!["+ /nothing/here/**".to_owned()];
    }
    assert!(!empty_views(&screen).is_empty());
}

#[test]
fn every_bag_of_the_suite_opens_with_every_view_filled_and_placeable() {
    // Every fault the bag audit knows (re-parenting, a frame in no tree, stalls, ...):
    // none may leave a view empty or a frame the 3D view cannot place on the screen it
    // opens on. (Scrubbed into `fault_cycle`'s cycle, map and odom lose their path to the
    // view's base_link whenever base_link flips under camera_link, as they do in tf2.)
    let bags = bags_in("bags");
    let mut audited = 0;
    for bag in &bags {
        let out = tempfile::tempdir().expect("a temporary directory");
        let rrd = out.path().join("bag.rrd");
        let ran = run(&[
            "bag",
            &bag.display().to_string(),
            "--rrd",
            &rrd.display().to_string(),
        ]);
        if ran.status == 2 {
            continue; // not a bag it can read: no recording
        }
        audited += 1;
        let name = bag.display().to_string();
        let screen = read(&rrd);
        assert_filled(&name, &screen);
    }
    assert!(audited >= 20, "only {audited} bags were read");
}

#[test]
fn check_of_a_correct_arm_says_so_in_the_findings_panel() {
    let file = data("urdf/arm.urdf");
    let (screen, _, _dir) = record("check_arm", &["check", &file]);
    assert_filled("check of a correct arm", &screen);
    assert_eye_on_3d("check of a correct arm", &screen);
    let lines = log_lines(&screen, "/findings");
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("no findings: every check passed")),
        "{lines:?}"
    );
    // And a wrong one does not.
    let mistakes = data("mistakes.yaml");
    let (screen, _, _dir) = record("check_mistakes", &["check", &mistakes]);
    let lines = log_lines(&screen, "/findings");
    assert!(
        !lines.iter().any(|l| l.starts_with("no findings")),
        "{lines:?}"
    );
}

#[test]
fn a_sensor_bag_plots_each_topics_wait_and_logs_each_failure() {
    let file = data("bags/sensors/camera_ahead.mcap");
    let (screen, _, _dir) = record("bag_sensors", &["bag", &file]);
    assert_filled("a sensor bag", &screen);
    let audit = run(&["bag", "--json", &file]);
    let report: serde_json::Value = serde_json::from_str(&audit.stdout).expect("JSON");
    let images = report["sensors"]
        .as_array()
        .expect("sensors")
        .iter()
        .find(|s| s["topic"] == "/camera/color/image_raw")
        .expect("the images' entry")
        .clone();
    // One line per late or never image, and the never ones say why.
    let lines: Vec<String> = screen
        .chunks
        .iter()
        .filter(|c| {
            let path = c.entity_path().to_string();
            path.starts_with("/sensor_failures/") && path.contains("image_raw")
        })
        .flat_map(|c| strings(c, "TextLog:text"))
        .collect();
    let never: u64 = images["never"]
        .as_object()
        .expect("never")
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(
        lines.len() as u64,
        images["late"].as_u64().unwrap() + never,
        "{lines:#?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("never (extrapolation_future)")),
        "{lines:#?}"
    );
    // The wait plot holds the images' waits, up to the report's largest.
    let wait_view = screen
        .views
        .iter()
        .find(|v| v.class == "TimeSeries" && v.name.contains("sensor message wait"))
        .expect("a sensor wait plot");
    let waits: Vec<f64> = screen
        .chunks
        .iter()
        .filter(|c| {
            let path = c.entity_path().to_string();
            shows(wait_view, &path) && path.contains("image_raw")
        })
        .flat_map(|c| {
            let descriptor = c
                .component_descriptors()
                .find(|d| d.component.as_str() == "Scalars:scalars")
                .map(|d| d.component);
            descriptor
                .map(|d| c.iter_slices::<f64>(d).flat_map(|s| s.to_vec()).collect())
                .unwrap_or_else(Vec::new)
        })
        .collect();
    assert_eq!(
        waits.len() as u64,
        images["ready"].as_u64().unwrap() + images["late"].as_u64().unwrap()
    );
    let max = waits.iter().copied().fold(0.0_f64, f64::max);
    let reported = images["wait_ms"]["max"].as_f64().unwrap();
    assert!((max - reported).abs() < 1e-9, "{max} vs {reported}");
}

/// The sensor bags, the clean bags of the older suite, and every other bag of the suite.
fn bags_in(dir: &str) -> Vec<std::path::PathBuf> {
    let mut bags: Vec<std::path::PathBuf> = std::fs::read_dir(data(dir))
        .expect("the bags")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap" || x == "db3"))
        .collect();
    bags.sort();
    bags
}

#[test]
fn a_bag_opens_looking_at_the_robot_with_every_frame_placeable_at_every_instant() {
    // The sensor bags' moving edges start after the bag (map -> odom 7 ms in; in startup
    // 0.6 s and 1.0 s in): before, their frames' axes and segments had no CoordinateFrame,
    // the viewer put them in their entity paths' frames, and the 3D view opened with an
    // error badge, its eye (the viewer's own) on the laser.
    let mut bags = bags_in("bags/sensors");
    bags.extend(bags_in("bags").into_iter().filter(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("clean"))
    }));
    assert!(bags.len() >= 15, "{bags:?}");
    for bag in &bags {
        let name = bag.display().to_string();
        let (screen, _, _dir) = record("bag_robot", &["bag", &name]);
        assert_filled(&name, &screen);
        // At every instant, on the log time and on the stamps: a person scrubs the tree.
        for timeline in ["bag_log_time", "stamp"] {
            let lost = unplaceable_throughout(&screen, timeline);
            assert!(lost.is_empty(), "{name}: {}", lost.join("\n"));
        }
        assert_eye_on_the_robot(&name, &screen, "base_link");
    }
}
