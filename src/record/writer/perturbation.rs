//! A perturbation test drawn in the target frame: the Monte Carlo cloud, its 95 %
//! ellipsoid, the point, the dominant edge over the chain (frame origin to frame origin),
//! and the report; each static (a test is one picture, not a time series).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::super::layout::{self, colours};
use super::{Writer, f32s};
use crate::perturb::{Perturbation, RecordedHop};
use crate::tree::{HopDirection, Pose};

fn rgb(c: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

/// The hop as applied: `parent_from_child` going up, its inverse going down.
fn hop_pose(hop: &RecordedHop) -> Pose {
    let pose = Pose {
        rotation_xyzw: hop.value.rotation_xyzw,
        translation_m: hop.value.translation_m,
    };
    match hop.direction {
        HopDirection::Up => pose,
        HopDirection::Down => pose.inverse(),
    }
}

/// The origin of every frame on the path in the target frame, from the source's to the
/// target's.
pub(crate) fn origins_in_target(path: &[RecordedHop]) -> Vec<[f64; 3]> {
    (0..=path.len())
        .map(|j| {
            path[j..]
                .iter()
                .fold([0.0; 3], |p, hop| hop_pose(hop).apply_point(p))
        })
        .collect()
}

/// The quaternion `[x, y, z, w]` of a proper rotation given by its columns.
fn quaternion_of(axes: &[[f64; 3]; 3]) -> Option<[f32; 4]> {
    let m = Matrix3::from_fn(|i, j| axes[i][j]);
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    let q = [q.i as f32, q.j as f32, q.k as f32, q.w as f32];
    // Rerun's glam asserts a unit quaternion in debug builds.
    let norm = q.iter().map(|x| x * x).sum::<f32>().sqrt();
    ((norm - 1.0).abs() < 1e-4).then(|| q.map(|x| x / norm))
}

fn length(m: f64) -> String {
    let a = m.abs();
    if a >= 1.0 {
        format!("{m:.3} m")
    } else if a >= 0.01 {
        format!("{:.1} cm", m * 100.0)
    } else if a >= 1e-4 {
        format!("{:.2} mm", m * 1000.0)
    } else {
        format!("{:.1} um", m * 1e6)
    }
}

/// The report: ranked sensitivities, the Monte Carlo summary, the latency.
pub(crate) fn report(p: &Perturbation) -> String {
    use std::fmt::Write as _;
    let s = &p.sensitivity;
    let m = &p.monte_carlo;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## {}_from_{} at {} ns\n\nThe point [{:.4}, {:.4}, {:.4}] m lands at [{:.4}, {:.4}, {:.4}] m.\n",
        s.target,
        s.source,
        s.at_ns,
        s.point_m[0],
        s.point_m[1],
        s.point_m[2],
        s.landed_m[0],
        s.landed_m[1],
        s.landed_m[2]
    );
    if let Some(d) = s.dominant() {
        let _ = writeln!(
            md,
            "**Dominant edge: {} -> {}**: 1 mrad of its rotation moves the point {}.\n",
            d.parent,
            d.child,
            length(d.rotation_gain_m_per_rad * 1e-3)
        );
    }
    let _ = writeln!(
        md,
        "| rank | edge | m per m | m per rad | share of the variance |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for (rank, &i) in s.ranked.iter().enumerate() {
        let e = &s.edges[i];
        let share = m.variance_share.get(i).map_or(0.0, |v| v.share);
        let _ = writeln!(
            md,
            "| {} | {} -> {} | {:.3} | {:.4} | {:.1} % |",
            rank + 1,
            e.parent,
            e.child,
            e.translation_gain,
            e.rotation_gain_m_per_rad,
            share * 100.0
        );
    }
    let [a, b, c] = m.ellipsoid_95_half_axes_m;
    let _ = writeln!(
        md,
        "\nMonte Carlo: {} samples, seed {}, every edge {} mm and {} deg ({} edges with their own). \
         95 % ellipsoid half-axes {}, {}, {}.",
        m.samples,
        m.seed,
        m.noise.default.translation_m * 1000.0,
        m.noise.default.rotation_rad.to_degrees(),
        m.noise.per_edge.len(),
        length(a),
        length(b),
        length(c)
    );
    if let Some(l) = &p.latency {
        let _ = writeln!(md);
        for e in &l.per_edge {
            let _ = writeln!(
                md,
                "- a {} ms lag on {} -> {} moves the point {} at this time",
                l.latency_ms,
                e.parent,
                e.child,
                length(e.moved_m)
            );
        }
        let _ = writeln!(
            md,
            "- every dynamic edge {} ms late: {}",
            l.latency_ms,
            length(l.moved_m)
        );
    }
    md
}

impl Writer {
    pub(super) fn add_perturbation(&mut self, p: &Perturbation) {
        let frame = p.sensitivity.target;
        self.note_frame(frame);
        let in_target = rerun::CoordinateFrame::new(frame.as_str());
        let m = &p.monte_carlo;
        let cloud = rerun::Points3D::new(m.points_m.iter().map(|q| f32s(*q)))
            .with_colors([rerun::Color::from_unmultiplied_rgba(
                colours::perturb::CLOUD[0],
                colours::perturb::CLOUD[1],
                colours::perturb::CLOUD[2],
                colours::perturb::CLOUD[3],
            )])
            .with_radii([rerun::Radius::new_ui_points(1.5)]);
        let [a, b, c] = m.ellipsoid_95_half_axes_m;
        let ellipsoid = quaternion_of(&m.ellipsoid_axes).map(|q| {
            rerun::Ellipsoids3D::from_centers_and_half_sizes(
                [f32s(m.mean_m)],
                [[a as f32, b as f32, c as f32]],
            )
            .with_quaternions([rerun::Quaternion::from_xyzw(q)])
            .with_colors([rgb(colours::perturb::ELLIPSOID)])
            // Three cross-sections: the cloud and the point stay visible inside.
            .with_fill_mode(rerun::components::FillMode::MajorWireframe)
            .with_line_radii([rerun::Radius::new_ui_points(1.5)])
        });
        let point = rerun::Points3D::new([f32s(p.sensitivity.landed_m)])
            .with_colors([rgb(colours::perturb::POINT)])
            .with_radii([rerun::Radius::new_ui_points(7.0)])
            // The ellipsoid's size on the point's label: one label, not two over each other.
            .with_labels([format!(
                "the point ({frame}); 95 %: {} x {} x {}",
                length(a),
                length(b),
                length(c)
            )]);
        let dominant = p.sensitivity.dominant().and_then(|d| {
            let k = p
                .path
                .iter()
                .position(|h| h.parent == d.parent && h.child == d.child)?;
            let origins = origins_in_target(&p.path);
            Some(
                rerun::LineStrips3D::new([[f32s(origins[k]), f32s(origins[k + 1])]])
                    .with_colors([rgb(colours::perturb::DOMINANT)])
                    .with_radii([rerun::Radius::new_ui_points(5.0)])
                    .with_labels([format!(
                        "dominant: {} -> {}, {:.3} m/rad",
                        d.parent, d.child, d.rotation_gain_m_per_rad
                    )]),
            )
        });
        let mut logged = vec![
            self.rec.log_static(
                layout::perturb::CLOUD,
                &[&in_target as &dyn rerun::AsComponents, &cloud],
            ),
            self.rec.log_static(
                layout::perturb::POINT,
                &[&in_target as &dyn rerun::AsComponents, &point],
            ),
            self.rec.log_static(
                layout::perturb::REPORT,
                &rerun::TextDocument::from_markdown(report(p)),
            ),
        ];
        if let Some(ellipsoid) = ellipsoid {
            logged.push(self.rec.log_static(
                layout::perturb::ELLIPSOID,
                &[&in_target as &dyn rerun::AsComponents, &ellipsoid],
            ));
        }
        if let Some(dominant) = dominant {
            logged.push(self.rec.log_static(
                layout::perturb::DOMINANT,
                &[&in_target as &dyn rerun::AsComponents, &dominant],
            ));
        }
        if let Some(Err(e)) = logged.into_iter().find(Result::is_err) {
            log::warn!("frame-audit: the perturbation test is not fully drawn ({e})");
        }
        let time = self.last_time;
        self.evidence.add_perturbation(p, time);
    }
}
