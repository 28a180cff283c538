//! Rows that would repeat on every lookup are written only when they change: a static hop's
//! segment once, a plot point when the value moves by more than its resolution. A plotted
//! series also holds its last unwritten sample: it is written before the next jump, so
//! the line stays flat where the value held and steps where it jumped, and now and then
//! (and at the end) so the line reaches the newest lookup.

use super::super::rows::TimePoint;

/// One thinned row stream.
#[derive(Debug, Clone)]
pub(crate) struct Thinned<R> {
    written: Option<R>,
    pending: Option<(TimePoint, R)>,
    /// Whether to hold the last unwritten sample (plots), or drop it (drawings, tables:
    /// the viewer shows the latest row at any time, which is the same value).
    hold: bool,
}

impl<R> Default for Thinned<R> {
    fn default() -> Self {
        Thinned {
            written: None,
            pending: None,
            hold: false,
        }
    }
}

impl<R: Clone> Thinned<R> {
    /// A plotted series: holds its last unwritten sample.
    pub(crate) fn holding() -> Thinned<R> {
        Thinned {
            hold: true,
            ..Thinned::default()
        }
    }

    /// Offers the newest row; pushes to `out` what must be written now.
    pub(crate) fn offer(
        &mut self,
        time: TimePoint,
        row: R,
        differs: impl Fn(&R, &R) -> bool,
        out: &mut Vec<(TimePoint, R)>,
    ) {
        let changed = self.written.as_ref().is_none_or(|w| differs(w, &row));
        if changed {
            // The held sample matters where the value jumped (a step stays a step); where
            // it crept across the resolution (a ramp), the line through the written
            // samples is already right.
            if let Some(held) = self.pending.take().filter(|(_, held)| differs(held, &row)) {
                out.push(held);
            }
            out.push((time, row.clone()));
            self.written = Some(row);
        } else if self.hold {
            self.pending = Some((time, row));
        }
    }

    /// Pushes the last unwritten row, if any.
    pub(crate) fn flush(&mut self, out: &mut Vec<(TimePoint, R)>) {
        if let Some((time, row)) = self.pending.take() {
            out.push((time, row.clone()));
            self.written = Some(row);
        }
    }
}

/// Whether two values differ by more than `resolution` (NaN differs from a number, and two
/// NaNs are the same).
pub(crate) fn moved(a: f64, b: f64, resolution: f64) -> bool {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => false,
        (false, false) => (a - b).abs() > resolution,
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(values: &[f64]) -> Vec<(i64, f64)> {
        offer_all(Thinned::holding(), values)
    }

    /// Offers `values` at steps 0, 1, ... (resolution 0.5) and returns `(step, value)` of
    /// what was written.
    fn offer_all(mut thin: Thinned<f64>, values: &[f64]) -> Vec<(i64, f64)> {
        let mut out = Vec::new();
        for (k, v) in values.iter().enumerate() {
            let t = k as i64;
            thin.offer(
                (t, t, t),
                *v,
                |a: &f64, b: &f64| moved(*a, *b, 0.5),
                &mut out,
            );
        }
        thin.flush(&mut out);
        out.into_iter().map(|((_, _, s), v)| (s, v)).collect()
    }

    #[test]
    fn a_held_value_is_written_at_its_ends_only() {
        assert_eq!(
            run(&[1.0, 1.0, 1.0, 1.0, 5.0, 5.0, 5.0]),
            [(0, 1.0), (3, 1.0), (4, 5.0), (6, 5.0)]
        );
    }

    #[test]
    fn a_ramp_is_written_where_it_crosses_the_resolution() {
        let ramp: Vec<f64> = (0..10).map(|k| 0.2 * k as f64).collect();
        let steps: Vec<i64> = run(&ramp).iter().map(|(t, _)| *t).collect();
        assert_eq!(steps, [0, 3, 6, 9]);
    }

    #[test]
    fn a_value_that_moves_every_time_is_written_every_time() {
        assert_eq!(run(&[0.0, 1.0, 2.0]), [(0, 0.0), (1, 1.0), (2, 2.0)]);
    }

    #[test]
    fn a_drawing_is_written_on_change_only() {
        let written = offer_all(Thinned::default(), &[1.0, 1.0, 1.0, 5.0, 5.0]);
        let steps: Vec<i64> = written.iter().map(|(s, _)| *s).collect();
        assert_eq!(steps, [0, 3]);
    }

    #[test]
    fn nan_counts_as_a_change_once() {
        let out = run(&[1.0, f64::NAN, f64::NAN, f64::NAN, 1.0]);
        let steps: Vec<i64> = out.iter().map(|(t, _)| *t).collect();
        assert_eq!(steps, [0, 1, 3, 4]);
        assert!(out[1].1.is_nan() && out[2].1.is_nan() && out[3].1 == 1.0);
    }
}
