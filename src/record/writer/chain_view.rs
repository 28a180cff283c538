//! What the viewer shows of an audited chain: each hop as a segment from frame origin to
//! frame origin, coloured by its residual and labelled at the faulty hop; the probe where
//! the chain and the reference put it; the residual and the edge checks as one series per
//! hop and unit; the hop table and the latest lookup's hops as a table. All of it is
//! written when it changes ([`super::thin`]), not once per lookup.

use rerun::EntityPath;

use super::super::layout::{self, colours};
use super::super::model::{ChainRecord, HopRecord};
use super::super::rows::{LineRows, PointRows, ScalarRows, TimePoint};
use super::Writer;
use super::thin::{Thinned, moved};
use crate::check::{Finding, Severity};
use crate::frame::FrameId;
use crate::tree::HopDirection;

/// A residual below this does not count as a change of the plot or the table (metres).
const RESIDUAL_RESOLUTION_M: f64 = 1e-4;
/// Geometry that moves less than this is not drawn again (metres).
const DRAWING_RESOLUTION_M: f64 = 0.01;
/// The plotted translation length and age move in steps of this (metres, seconds).
const TRANSLATION_RESOLUTION_M: f64 = 0.01;
const AGE_RESOLUTION_S: f64 = 0.01;
/// Determinant and `|R^T R - I|`: well below their tolerances (1e-6), above float noise.
const ROTATION_RESOLUTION: f64 = 1e-7;

/// A chain's lookups: kind, target, source.
pub(crate) type ChainKey = (&'static str, FrameId, FrameId);

/// A row of the hop table.
#[derive(Debug, Clone)]
pub(crate) struct HopRow {
    pub(crate) lookup: i64,
    pub(crate) hop: i64,
    pub(crate) order: String,
    pub(crate) parent: &'static str,
    pub(crate) child: &'static str,
    pub(crate) direction: &'static str,
    pub(crate) unit: &'static str,
    pub(crate) authority: String,
    pub(crate) kind: &'static str,
    pub(crate) edge_stamp_ns: i64,
    pub(crate) factor: f64,
    pub(crate) residual_m: f64,
    pub(crate) determinant: f64,
    pub(crate) orthonormality: f64,
    pub(crate) translation_m: f64,
    pub(crate) age_s: f64,
}

/// The stamp, the interpolation factor and the lookup number change with every sample (a
/// lookup between two samples, or on one); the row is written again when anything else
/// does.
fn hop_row_differs(a: &HopRow, b: &HopRow) -> bool {
    a.order != b.order
        || a.parent != b.parent
        || a.child != b.child
        || a.direction != b.direction
        || a.unit != b.unit
        || a.authority != b.authority
        || a.kind != b.kind
        || moved(a.residual_m, b.residual_m, RESIDUAL_RESOLUTION_M)
        || moved(a.determinant, b.determinant, ROTATION_RESOLUTION)
        || moved(a.orthonormality, b.orthonormality, ROTATION_RESOLUTION)
        || moved(a.translation_m, b.translation_m, TRANSLATION_RESOLUTION_M)
        || moved(a.age_s, b.age_s, AGE_RESOLUTION_S)
}

/// Line strips of one entity in one row.
#[derive(Debug, Clone)]
pub(crate) struct LineRow {
    pub(crate) frame: &'static str,
    pub(crate) strips: Vec<[[f32; 3]; 2]>,
    pub(crate) colors: Vec<[u8; 3]>,
    pub(crate) labels: Vec<String>,
}

/// Whether a drawn point moved: by 1 cm, or by a thousandth of its distance from the
/// frame's origin when a mistake threw it far (a point 300 m out swings metres with every
/// small turn of the robot, and a drawing need not follow each).
fn points_moved(a: &[f32; 3], b: &[f32; 3]) -> bool {
    let norm = |p: &[f32; 3]| p.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
    let resolution = DRAWING_RESOLUTION_M.max(1e-3 * norm(a).max(norm(b)));
    a.iter()
        .zip(b)
        .any(|(x, y)| moved(f64::from(*x), f64::from(*y), resolution))
}

fn line_differs(a: &LineRow, b: &LineRow) -> bool {
    a.frame != b.frame
        || a.colors != b.colors
        || a.labels != b.labels
        || a.strips.len() != b.strips.len()
        || a.strips
            .iter()
            .zip(&b.strips)
            .any(|(s, t)| points_moved(&s[0], &t[0]) || points_moved(&s[1], &t[1]))
}

/// The probe at the end of a chain, the reference's, and the miss's label.
#[derive(Debug, Clone)]
pub(crate) struct ProbeRow {
    pub(crate) frame: &'static str,
    pub(crate) probe: [f32; 3],
    pub(crate) reference: [f32; 3],
    pub(crate) label: String,
    pub(crate) probe_label: &'static str,
    pub(crate) reference_label: &'static str,
}

/// One labelled point.
#[derive(Debug, Clone)]
pub(crate) struct PointRow {
    pub(crate) frame: &'static str,
    pub(crate) position: [f32; 3],
    /// Where the label hangs from (the point itself, or above it).
    pub(crate) label_at: [f32; 3],
    pub(crate) label: String,
    pub(crate) color: [u8; 3],
}

/// Thinned rows, by entity (and, for the hop table, by chain and hop).
#[derive(Default)]
pub(crate) struct ChainViews {
    hops: std::collections::HashMap<(ChainKey, usize), Thinned<HopRow>>,
    scalars: std::collections::HashMap<EntityPath, Thinned<Vec<f64>>>,
    lines: std::collections::HashMap<EntityPath, (f32, Thinned<LineRow>)>,
    probes: std::collections::HashMap<EntityPath, Thinned<ProbeRow>>,
    named_series: std::collections::HashSet<EntityPath>,
    summary: String,
}

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// Whether a warning-or-worse finding names hop `k` (application order) of `n`.
fn names_hop(finding: &Finding, hop: &HopRecord, k: usize, n: usize) -> bool {
    if finding.severity < Severity::Warn {
        return false;
    }
    match finding.hop {
        // A finding's hop counts in composition order.
        Some(h) if h < n => n - 1 - h == k,
        _ => {
            let s = &finding.subject;
            (s.into == hop.into && s.from == hop.from)
                || (s.into == hop.parent && s.from == hop.child)
        }
    }
}

/// The first hop (application order) whose residual leaves the tolerance or whose edge a
/// warning names.
pub(crate) fn first_faulty_hop(chain: &ChainRecord) -> Option<usize> {
    let n = chain.hops.len();
    chain.hops.iter().enumerate().position(|(k, hop)| {
        hop.residual_m
            .is_some_and(|r| r.is_nan() || r > chain.residual_tolerance_m)
            || chain.findings.iter().any(|f| names_hop(f, hop, k, n))
    })
}

/// The `into_from_from` name of a hop as applied.
fn order(hop: &HopRecord) -> String {
    format!("{}_from_{}", hop.into, hop.from)
}

/// Where the hop's `from` frame's origin is, in its `into` frame.
fn from_origin_in_into(hop: &HopRecord) -> [f64; 3] {
    let t = hop.parent_from_child_m;
    match hop.direction {
        HopDirection::Up => t,
        HopDirection::Down => {
            let r = &hop.parent_from_child_rows;
            // -R^T t
            std::array::from_fn(|i| -(r[0][i] * t[0] + r[1][i] * t[1] + r[2][i] * t[2]))
        }
    }
}

/// A direction given in the chain's target frame, seen from hop `k`'s `into` frame and
/// normalised: the partial transforms give `into_k_from_source` and `target_from_source`.
fn target_direction_in_into(chain: &ChainRecord, k: usize, in_target: [f64; 3]) -> [f64; 3] {
    let (Some(hop), Some(last)) = (chain.hops.get(k), chain.hops.last()) else {
        return in_target;
    };
    let mut seen = [0.0; 3];
    for (j, axis) in hop.partial_axes.iter().enumerate() {
        // The direction's component along the source frame's axis j.
        let weight: f64 = (0..3).map(|i| last.partial_axes[j][i] * in_target[i]).sum();
        for (u, a) in seen.iter_mut().zip(axis) {
            *u += weight * a;
        }
    }
    let norm = seen.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm.is_finite() && norm > 1e-9 {
        seen.map(|v| v / norm)
    } else {
        in_target
    }
}

/// Where the faulty hop's leader points, in the target frame: up (REP 103's z), and when
/// the recording sets the eye in the target frame, also to the left of the screen, where a
/// view framed on the robot has room for a label.
fn leader_in_target(
    chain: &ChainRecord,
    eye: Option<layout::ViewEye>,
    world: Option<FrameId>,
) -> [f64; 3] {
    let up = [0.0, 0.0, 1.4];
    let Some(eye) = eye.filter(|_| world == Some(chain.target)) else {
        return up;
    };
    let forward: [f64; 3] = std::array::from_fn(|i| eye.look_at_m[i] - eye.position_m[i]);
    // up x forward points left on the screen.
    let left = [-forward[1], forward[0], 0.0];
    let norm = (left[0] * left[0] + left[1] * left[1]).sqrt();
    if !norm.is_finite() || norm < 1e-9 {
        return up;
    }
    [2.0 * left[0] / norm, 2.0 * left[1] / norm, up[2]]
}

fn bar(residual_m: f64, largest_m: f64) -> String {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(largest_m) || !positive(residual_m) {
        return String::new();
    }
    let n = ((residual_m / largest_m) * 8.0).ceil().clamp(1.0, 8.0) as usize;
    "#".repeat(n)
}

impl Writer {
    /// One row of a plot with one series per hop (`names`), thinned at `resolution`.
    fn offer_series(
        &mut self,
        entity: EntityPath,
        names: impl FnOnce() -> Vec<String>,
        time: TimePoint,
        values: Vec<f64>,
        resolution: f64,
    ) {
        if self.views.named_series.insert(entity.clone()) {
            let _ = self.rec.log_static(
                entity.clone(),
                &rerun::SeriesLines::new().with_names(names()),
            );
        }
        let mut out = Vec::new();
        self.views
            .scalars
            .entry(entity.clone())
            .or_insert_with(Thinned::holding)
            .offer(
                time,
                values,
                |a, b| {
                    a.len() != b.len() || a.iter().zip(b).any(|(x, y)| moved(*x, *y, resolution))
                },
                &mut out,
            );
        self.push_scalars(&entity, out);
    }

    fn push_scalars(&mut self, entity: &EntityPath, rows: Vec<(TimePoint, Vec<f64>)>) {
        if rows.is_empty() {
            return;
        }
        let target: &mut ScalarRows = self.batch.scalars.entry(entity.clone()).or_default();
        for (time, values) in rows {
            target.times.push(time);
            target.counts.push(values.len());
            target.values.extend(values);
            self.batch.rows += 1;
        }
    }

    fn offer_line(&mut self, entity: EntityPath, time: TimePoint, row: LineRow, radius_ui: f32) {
        let mut out = Vec::new();
        self.views
            .lines
            .entry(entity.clone())
            .or_insert_with(|| (radius_ui, Thinned::default()))
            .1
            .offer(time, row, line_differs, &mut out);
        self.push_lines(&entity, out, radius_ui);
    }

    fn push_lines(&mut self, entity: &EntityPath, rows: Vec<(TimePoint, LineRow)>, radius_ui: f32) {
        if rows.is_empty() {
            return;
        }
        let target: &mut LineRows = self.batch.lines.entry(entity.clone()).or_default();
        target.radius_ui = radius_ui;
        for (time, row) in rows {
            target.times.push(time);
            target.frame.push(row.frame);
            target.strips.push(row.strips);
            target.colors.push(row.colors);
            target.labels.push(row.labels);
            self.batch.rows += 1;
        }
    }

    pub(super) fn push_points(&mut self, entity: &EntityPath, rows: Vec<(TimePoint, PointRow)>) {
        if rows.is_empty() {
            return;
        }
        let target: &mut PointRows = self.batch.points.entry(entity.clone()).or_default();
        for (time, row) in rows {
            target.times.push(time);
            target.frame.push(row.frame);
            target.position.push(row.position);
            target.label_at.push(row.label_at);
            target.label.push(row.label);
            target.color.push(row.color);
            self.batch.rows += 1;
        }
    }

    fn push_hop_rows(&mut self, rows: Vec<(TimePoint, HopRow)>) {
        let h = &mut self.batch.hops;
        for (time, row) in rows {
            h.times.push(time);
            h.lookup.push(row.lookup);
            h.hop.push(row.hop);
            h.order.push(row.order);
            h.parent.push(row.parent);
            h.child.push(row.child);
            h.direction.push(row.direction);
            h.unit.push(row.unit);
            h.authority.push(row.authority);
            h.kind.push(row.kind);
            h.edge_stamp_ns.push(row.edge_stamp_ns);
            h.factor.push(row.factor);
            h.residual_m.push(row.residual_m);
            h.determinant.push(row.determinant);
            h.orthonormality.push(row.orthonormality);
            h.translation_m.push(row.translation_m);
            h.age_s.push(row.age_s);
            self.batch.rows += 1;
        }
    }

    /// Writes the plots' held samples, so their lines reach the newest lookup (drawings
    /// and tables hold nothing: the latest row is the current one).
    pub(super) fn flush_views(&mut self) {
        let mut scalars = Vec::new();
        for (entity, thin) in &mut self.views.scalars {
            let mut out = Vec::new();
            thin.flush(&mut out);
            if !out.is_empty() {
                scalars.push((entity.clone(), out));
            }
        }
        for (entity, out) in scalars {
            self.push_scalars(&entity, out);
        }
    }

    /// The viewer's rows of one chain: segments, probe, plots, hop table, summary.
    pub(super) fn view_chain(&mut self, chain: &ChainRecord, faulty: Option<usize>) {
        let n = chain.hops.len();
        if n == 0 {
            return;
        }
        let stamp_ns = chain.query.nanos();
        let key: ChainKey = (chain.kind, chain.target, chain.source);
        let chain_name = format!("{}_from_{}", chain.target, chain.source);
        let last_time = (stamp_ns, chain.lookup_seq, chain.first_step + n as i64 - 1);
        let mut labelled_before = 0_usize;
        for (k, hop) in chain.hops.iter().enumerate() {
            let time = (stamp_ns, chain.lookup_seq, chain.first_step + k as i64);
            let order = order(hop);
            let residual = hop.residual_m.unwrap_or(f64::NAN);
            // The segment, from the into frame's origin to the from frame's.
            let color = match faulty {
                Some(f) if k >= f => colours::HOP_FAULTY,
                _ if hop.residual_m.is_some() => colours::HOP_MATCHES,
                _ => colours::HOP_UNKNOWN,
            };
            let far_end = f32s(from_origin_in_into(hop));
            let mut row = LineRow {
                frame: hop.into.as_str(),
                strips: vec![[[0.0; 3], far_end]],
                colors: vec![color],
                labels: vec![String::new()],
            };
            let mut checks: Vec<&'static str> = chain
                .findings
                .iter()
                .filter(|f| names_hop(f, hop, k, n))
                .map(|f| f.check.name())
                .collect();
            checks.dedup();
            // The faulty hop, and the next hop a finding names: the faulty hop's own end can
            // lie where an earlier mistake threw it, hundreds of metres out of view, while
            // the next named hop (the millimetre mount under an optical frame read as a
            // body frame) starts on the robot. One more label at most: more would print
            // over each other where their hops start together.
            let labelled = faulty == Some(k)
                || (labelled_before == 1 && faulty.is_some_and(|f| k > f) && !checks.is_empty());
            if labelled {
                // The second label higher and less far out than the first.
                let fan = labelled_before as f64;
                labelled_before += 1;
                // The edge on the first line, what is wrong with it on the second: half
                // the width of one line, so it crowds fewer other labels.
                let mut label = format!("hop {}: {}_from_{}", k + 1, hop.parent, hop.child);
                let mut wrong: Vec<String> = checks.iter().map(|c| (*c).to_owned()).collect();
                if residual > chain.residual_tolerance_m {
                    wrong.push(format!("{residual:.3} m off the reference"));
                }
                if !wrong.is_empty() {
                    label.push('\n');
                    label.push_str(&wrong.join(", "));
                }
                // A leader line from the segment's middle, so the label clears the frame
                // names even when the segment has no length (a pure rotation).
                // Near the into frame's end: a mistake can throw the other end hundreds of
                // metres out of view.
                let toward =
                    leader_in_target(chain, self.options.view_eye, self.options.world_frame);
                let out_scale = (1.0 - 0.35 * fan).max(0.0);
                let toward = [
                    toward[0] * out_scale,
                    toward[1] * out_scale,
                    toward[2] + 0.4 * fan,
                ];
                let length_m = toward.iter().map(|v| v * v).sum::<f64>().sqrt();
                let leader = target_direction_in_into(chain, k, toward).map(|v| v * length_m);
                let length = far_end.iter().map(|v| v * v).sum::<f32>().sqrt();
                let along = if length > 0.0 {
                    (0.5 * length).min(0.25) / length
                } else {
                    0.0
                };
                let middle = far_end.map(|v| v * along);
                // Long enough that the label, at the leader's middle, clears the names of
                // frames on a short mount.
                let tip: [f32; 3] = std::array::from_fn(|i| middle[i] + leader[i] as f32);
                row.strips.push([middle, tip]);
                row.colors.push(colours::HOP_FAULTY);
                row.labels = vec![String::new(), label];
            }
            self.offer_line(
                layout::under(layout::CHAIN, &[&chain_name, &order]),
                time,
                row,
                3.0,
            );
            let row = HopRow {
                lookup: chain.lookup_seq,
                hop: k as i64 + 1,
                order,
                parent: hop.parent.as_str(),
                child: hop.child.as_str(),
                direction: match hop.direction {
                    HopDirection::Up => "up (parent_from_child)",
                    HopDirection::Down => "down (child_from_parent)",
                },
                unit: hop.unit.symbol(),
                authority: hop.authority.as_deref().unwrap_or("").to_owned(),
                kind: if hop.is_static { "static" } else { "dynamic" },
                edge_stamp_ns: hop.edge_stamp.nanos(),
                factor: hop.factor.unwrap_or(f64::NAN),
                residual_m: residual,
                determinant: hop.determinant,
                orthonormality: hop.orthonormality,
                translation_m: hop.translation_length_m,
                age_s: hop.age_s.unwrap_or(f64::NAN),
            };
            let mut out = Vec::new();
            self.views.hops.entry((key, k)).or_default().offer(
                time,
                row,
                hop_row_differs,
                &mut out,
            );
            self.push_hop_rows(out);
        }
        self.view_plots(chain, &chain_name, last_time);
        self.view_probe(chain, &chain_name, last_time);
        self.view_summary(chain, faulty, last_time);
    }

    /// The plots of one chain: per unit, one series per hop, named by its edge.
    fn view_plots(&mut self, chain: &ChainRecord, chain_name: &str, time: TimePoint) {
        let hops = &chain.hops;
        let edge = |h: &HopRecord| format!("{}_from_{}", h.parent, h.child);
        if hops.iter().any(|h| h.residual_m.is_some()) {
            self.offer_series(
                layout::under(layout::RESIDUAL, &[chain_name]),
                || {
                    hops.iter()
                        .enumerate()
                        .map(|(k, h)| format!("hop {}: {}", k + 1, edge(h)))
                        .collect()
                },
                time,
                hops.iter()
                    .map(|h| h.residual_m.unwrap_or(f64::NAN))
                    .collect(),
                RESIDUAL_RESOLUTION_M,
            );
        }
        let names = || hops.iter().map(edge).collect::<Vec<_>>();
        self.offer_series(
            layout::under(layout::EDGE_TRANSLATION, &[chain_name]),
            names,
            time,
            hops.iter().map(|h| h.translation_length_m).collect(),
            TRANSLATION_RESOLUTION_M,
        );
        // Static edges have no age: they hold at every time.
        if hops.iter().any(|h| h.age_s.is_some()) {
            let dynamic: Vec<&HopRecord> = hops.iter().filter(|h| h.age_s.is_some()).collect();
            self.offer_series(
                layout::under(layout::EDGE_AGE, &[chain_name]),
                || dynamic.iter().map(|h| edge(h)).collect(),
                time,
                dynamic.iter().filter_map(|h| h.age_s).collect(),
                AGE_RESOLUTION_S,
            );
        }
        self.offer_series(
            layout::under(layout::EDGE_DETERMINANT, &[chain_name]),
            || hops.iter().map(|h| format!("det {}", edge(h))).collect(),
            time,
            hops.iter().map(|h| h.determinant).collect(),
            ROTATION_RESOLUTION,
        );
        self.offer_series(
            layout::under(layout::EDGE_ORTHONORMALITY, &[chain_name]),
            || {
                hops.iter()
                    .map(|h| format!("|R^T R - I| {}", edge(h)))
                    .collect()
            },
            time,
            hops.iter().map(|h| h.orthonormality).collect(),
            ROTATION_RESOLUTION,
        );
    }

    /// Where the chain and the reference put the probe at the end, and the miss between:
    /// one entity, so one row when it moves.
    fn view_probe(&mut self, chain: &ChainRecord, chain_name: &str, time: TimePoint) {
        let Some(last) = chain.hops.last() else {
            return;
        };
        let Some(reference) = last.reference_m else {
            return;
        };
        let frame = last.into.as_str();
        let (probe, reference) = (f32s(last.point_m), f32s(reference));
        let miss_m = last.residual_m.unwrap_or(f64::NAN);
        // Where the two coincide, one label says so (two would print over each other).
        let misses = miss_m.is_nan() || miss_m > chain.residual_tolerance_m;
        // The faulty hop's label gives the distance already.
        let (label, probe_label, reference_label) = if misses {
            (String::new(), "the chain's probe", "the reference's probe")
        } else {
            (String::new(), "probe = reference", "")
        };
        let mut out = Vec::new();
        self.views
            .probes
            .entry(layout::under(layout::PROBE, &[chain_name]))
            .or_default()
            .offer(
                time,
                ProbeRow {
                    frame,
                    probe,
                    reference,
                    label,
                    probe_label,
                    reference_label,
                },
                |a, b| {
                    a.frame != b.frame
                        || a.label != b.label
                        || points_moved(&a.probe, &b.probe)
                        || points_moved(&a.reference, &b.reference)
                },
                &mut out,
            );
        if out.is_empty() {
            return;
        }
        let rows = self
            .batch
            .probes
            .entry(layout::under(layout::PROBE, &[chain_name]))
            .or_default();
        for (time, row) in out {
            rows.times.push(time);
            rows.frame.push(row.frame);
            rows.probe.push(row.probe);
            rows.reference.push(row.reference);
            rows.label.push(row.label);
            rows.probe_label.push(row.probe_label);
            rows.reference_label.push(row.reference_label);
            self.batch.rows += 1;
        }
    }

    /// The latest lookup's hops as a markdown table, written when it changes.
    fn view_summary(&mut self, chain: &ChainRecord, faulty: Option<usize>, time: TimePoint) {
        let n = chain.hops.len();
        let largest = chain
            .hops
            .iter()
            .filter_map(|h| h.residual_m)
            .fold(0.0_f64, f64::max);
        // A list, not a table: it wraps in a narrow view instead of hiding columns.
        let mut body = String::new();
        for (k, hop) in chain.hops.iter().enumerate() {
            let mut checks: Vec<&'static str> = chain
                .findings
                .iter()
                .filter(|f| names_hop(f, hop, k, n))
                .map(|f| f.check.name())
                .collect();
            checks.dedup();
            let residual = hop.residual_m.map_or_else(String::new, |r| {
                let bar = bar(r, largest);
                if bar.is_empty() {
                    format!(" residual {r:.4} m")
                } else {
                    format!(" residual {r:.4} m `{bar}`")
                }
            });
            let findings = if checks.is_empty() {
                String::new()
            } else {
                format!(" - {}", checks.join(", "))
            };
            let line = format!("`{}_from_{}`{residual}{findings}", hop.parent, hop.child);
            if faulty == Some(k) {
                body.push_str(&format!("{}. **{line} <- the faulty hop**\n", k + 1));
            } else {
                body.push_str(&format!("{}. {line}\n", k + 1));
            }
        }
        if chain.hops.iter().all(|h| h.residual_m.is_none()) {
            body.push_str(
                "\nNo reference (nominal tree) was given, so there is no residual per hop; \
                 the edge checks and findings are what is known.\n",
            );
        }
        if body == self.views.summary {
            return;
        }
        let text = format!(
            "**{} {} <- {}**, hop by hop from the source (edges as stored, `parent_from_child`; \
             as of lookup {}):\n\n{body}",
            chain.kind, chain.target, chain.source, chain.lookup_seq
        );
        self.views.summary = body;
        self.batch.summary.times.push(time);
        self.batch.summary.text.push(text);
        self.batch.rows += 1;
    }
}
